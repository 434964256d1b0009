"""The real system (built FMUs, ssp/ with the paper-sine set) against the 3-DOF frequency response.

Reference: ``cargo_cosim.physics.reference.frequency_response`` solves Eq. 16 for the Table 3 parameters; under the
Eq. 15 road z = B0 sin(w t) the steady state is z_j = |Z_j| B0 sin(w t + arg Z_j) (Eq. 22). B0 = 0.5 mm, f = v/lambda
= 0.33 Hz. The slowest mode (cargo on k3 = 8e4 N/m, c3 = 1.2e3 N s/m: zeta = 0.039, decay time 1/(zeta w) = 5 s) has
decayed to < 0.3 % after 30 s, so the sine is fitted over the last 9 whole periods of a 60 s run.
"""

from __future__ import annotations

import pytest

from cargo_cosim.master import Algorithm, Extrapolation, SimulationSettings, simulate
from cargo_cosim.physics.reference import Coupling, ThreeDofParams, fit_sine, frequency_response
from cargo_cosim.ssp import load_system

B0_M = 0.5e-3
F_HZ = 16.6667 / 50.50515151515151  # paper-sine.ssv: speed / wavelength = 0.33 Hz


@pytest.mark.slow
@pytest.mark.parametrize("algorithm, step_s, extrapolation", [
    (Algorithm.GAUSS_SEIDEL, 1e-3, Extrapolation.NONE),
    (Algorithm.JACOBI, 1e-3, Extrapolation.NONE),
    (Algorithm.JACOBI, 1e-2, Extrapolation.LINEAR),
], ids=["gauss-seidel-1ms", "jacobi-1ms", "jacobi-10ms-linear"])
def test_paper_sine_reaches_the_frequency_response_amplitude(cargo_ssp, algorithm, step_s, extrapolation):
    system = load_system(cargo_ssp, parameter_set="paper-sine")
    settings = SimulationSettings(stop_time_s=60.0, step_size_s=step_s, algorithm=algorithm,
                                  extrapolation=extrapolation, output_interval_s=1e-2,
                                  record=("road.z", "vehicle.z_platform", "cargo.z_cargo"))
    r = simulate(system, settings).raise_if_failed()
    z = frequency_response(ThreeDofParams(), F_HZ, Coupling.RECIPROCAL)
    for name, j in (("vehicle.z_platform", 1), ("cargo.z_cargo", 2)):
        fit = fit_sine(r.time_s, r.column(name), F_HZ, n_periods=9)
        assert fit.amplitude == pytest.approx(abs(z[j]) * B0_M, rel=0.01), name
    # the road itself is exact: B0 (paper Eq. 15)
    assert fit_sine(r.time_s, r.column("road.z"), F_HZ, n_periods=9).amplitude == pytest.approx(B0_M, rel=1e-6)
    # DESIGN.md: |z3| = 0.749 mm for the consistent coupling
    amplitude_m = fit_sine(r.time_s, r.column("cargo.z_cargo"), F_HZ, n_periods=9).amplitude
    assert amplitude_m == pytest.approx(0.749e-3, abs=0.0075e-3)


@pytest.mark.slow
def test_literal_variant_reaches_the_literal_response(cargo_ssp):
    # variant literal-eq13: cargo force not fed back, k3/c3 to ground under the platform (Eq. 13 as printed);
    # DESIGN.md: |z3| = 0.428 mm
    system = load_system(cargo_ssp, variant="literal-eq13", parameter_set="paper-sine")
    r = simulate(system, SimulationSettings(stop_time_s=60.0, step_size_s=1e-3, output_interval_s=1e-2,
                                            record=("cargo.z_cargo",))).raise_if_failed()
    z = frequency_response(ThreeDofParams(), F_HZ, Coupling.LITERAL)
    amplitude = fit_sine(r.time_s, r.column("cargo.z_cargo"), F_HZ, n_periods=9).amplitude
    assert amplitude == pytest.approx(abs(z[2]) * B0_M, rel=0.01)
    assert amplitude == pytest.approx(0.428e-3, rel=0.01)
