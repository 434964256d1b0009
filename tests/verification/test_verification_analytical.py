"""Check 1: run_ssp under the sine road against the 3-DOF frequency response (Eq. 16-22)."""

from __future__ import annotations

import numpy as np
import pytest

from cargo_cosim.master import Algorithm
from cargo_cosim.physics.reference import Coupling, ThreeDofParams, frequency_response
from cargo_cosim.verification.analytical import (
    analytical_check,
    damped_modes,
    estimate_frequency_hz,
    fit_steady_state,
)
from cargo_cosim.verification.rows import format_rows

ALGORITHMS = [Algorithm.JACOBI, Algorithm.GAUSS_SEIDEL]


def test_fit_removes_the_free_response_exactly():
    # Synthetic record: steady sine plus the system's own decaying modes (large, as right after the start).
    params = ThreeDofParams.paper_table3()
    modes = damped_modes(params, Coupling.RECIPROCAL)
    t = np.arange(0.0, 32.0, 1e-3)
    y = 7e-4 * np.sin(2 * np.pi * 0.33 * t - 0.3) + 2e-5
    for s, wd in modes:
        y += 5e-4 * np.exp(-s * t) * np.cos(wd * t + 1.0)
    fit = fit_steady_state(t, y, 0.33, modes)
    assert fit.amplitude == pytest.approx(7e-4, rel=1e-9)
    assert fit.phase_rad == pytest.approx(-0.3, abs=1e-9)
    assert estimate_frequency_hz(t, y, 0.33, modes) == pytest.approx(0.33, rel=1e-7)


def test_modes_are_the_eigenvalues_of_eq14():
    # the least damped mode of Table 3 is the cargo on k3/c3: w ~ sqrt(k3/m3) = 5.16 rad/s (DESIGN.md)
    modes = damped_modes(ThreeDofParams.paper_table3(), Coupling.LITERAL)
    cargo = min(modes, key=lambda m: m[0])
    assert cargo[1] == pytest.approx(np.sqrt(8e4 / 3000.0 - (1.2e3 / 6000.0) ** 2), rel=1e-9)
    assert cargo[0] == pytest.approx(1.2e3 / (2 * 3000.0), rel=1e-9)


@pytest.mark.parametrize("algorithm", ALGORITHMS, ids=["jacobi", "gauss-seidel"])
@pytest.mark.parametrize("variant", [None, "literal-eq13"], ids=["consistent", "literal-eq13"])
def test_steady_state_matches_the_frequency_response(system_ssp, variant, algorithm):
    # 32 s: the fit window is the last 10 periods (30.3 s at 0.33 Hz); the free modes are fitted out.
    outcome = analytical_check(system_ssp, variant=variant, algorithm=algorithm, stop_time_s=32.0)
    print(format_rows(outcome.rows))
    assert len(outcome.rows) == 7
    failed = [r for r in outcome.rows if not r.passed]
    assert not failed, format_rows(failed)
    # DESIGN.md: |z3| = 0.749 mm (consistent) vs 0.428 mm (literal) under 0.5 mm at 0.33 Hz
    expected_mm = {None: 0.749, "literal-eq13": 0.428}[variant]
    cargo = next(r for r in outcome.rows if r.quantity.endswith("amplitude z_cargo"))
    assert cargo.value * 1e3 == pytest.approx(expected_mm, abs=5e-4)
    coupling = Coupling.RECIPROCAL if variant is None else Coupling.LITERAL
    z3 = frequency_response(ThreeDofParams.paper_table3(), 0.33, coupling)[2]
    assert cargo.reference == pytest.approx(abs(z3) * 5e-4, rel=1e-6)
