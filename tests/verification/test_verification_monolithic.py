"""Check 2: run_ssp on the class E road against the monolithic solution on the same road realization."""

from __future__ import annotations

import numpy as np
import pytest

from cargo_cosim.master import Algorithm
from cargo_cosim.physics.cargo_vertical import StiffnessModel
from cargo_cosim.verification.common import load
from cargo_cosim.verification.monolithic import PiecewiseLinearRoad, monolithic_check, noise_road
from cargo_cosim.verification.rows import format_rows


def test_reference_road_is_the_fmu_road(system_ssp):
    # Same seed, same generator, same grid: the FMU's road.z at t_k equals the rebuilt profile at t_k.
    from cargo_cosim.verification.common import run_ours

    system = load(system_ssp, parameter_set="class-E-60kmh")
    result = run_ours(system, algorithm=Algorithm.JACOBI, stop_time_s=1.0, record=("road.z",))
    road = noise_road(system)
    t, z = road.sample_profile(1.0)
    profile = PiecewiseLinearRoad(t, z)
    ours = np.array([profile.z_m(ti) for ti in result.time_s])
    assert np.max(np.abs(result.column("road.z") - ours)) <= 1e-15


@pytest.mark.parametrize("algorithm", [Algorithm.JACOBI, Algorithm.GAUSS_SEIDEL], ids=["jacobi", "gauss-seidel"])
def test_equivalent_securing_matches_monolithic(system_ssp, algorithm):
    # 10 s holds several peaks of the class E response; tolerances in the module docstring (O(h) hold).
    outcome = monolithic_check(system_ssp, model=StiffnessModel.EQUIVALENT, algorithm=algorithm, stop_time_s=10.0)
    print(format_rows(outcome.rows))
    failed = [r for r in outcome.rows if not r.passed]
    assert not failed, format_rows(failed)


def test_rope_securing_matches_monolithic_with_extrapolation(system_ssp):
    # The stiff rope coupling needs linear extrapolation at 1 ms (module docstring); 3 s keeps the slow ROPES
    # reference solve short.
    outcome = monolithic_check(system_ssp, model=StiffnessModel.ROPES, algorithm=Algorithm.GAUSS_SEIDEL,
                               stop_time_s=3.0)
    print(format_rows(outcome.rows))
    failed = [r for r in outcome.rows if not r.passed]
    assert not failed, format_rows(failed)
