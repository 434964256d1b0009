"""The master on real (tiny, pythonfmu) FMUs: start values, typed connections, factor/offset, failure and cleanup."""

from __future__ import annotations

import numpy as np
import pytest

from cargo_cosim.errors import SspError
from cargo_cosim.master import Algorithm, Extrapolation, SimulationSettings, simulate
from cargo_cosim.ssp.flat import DefaultExperiment, FlatComponent, FlatConnection, FlatSystem

from support.mini_systems import gain_system, ref


def test_start_values_factor_offset_and_two_instances_of_one_fmu(mini_fmus):
    r = simulate(gain_system(mini_fmus, gain=3.0, factor=1000.0, offset=1.0),
                 SimulationSettings(extrapolation=Extrapolation.NONE, algorithm=Algorithm.GAUSS_SEIDEL))
    assert r.error is None and r.step_order == ("road", "g1", "g2")
    z = 2.0 * np.sin(2 * np.pi * 0.25 * r.time_s)  # MiniRoad: z = amplitude sin(2 pi f t), start values applied
    np.testing.assert_allclose(r.column("road.z"), z, atol=1e-12)
    # g1.y(t_k+1) = gain (1000 z(t_k+1) + 1) under Gauss-Seidel; g2 (same FMU file, second instance) copies it
    np.testing.assert_allclose(r.column("g1.y")[1:], 3.0 * (1000.0 * z[1:] + 1.0), rtol=1e-12)
    np.testing.assert_allclose(r.column("g2.y")[1:], r.column("g1.y")[1:], rtol=1e-12)
    # Integer: g1.n_out = 0 + 1 = 1, mapped 1 -> 7, so g2.n_out = 8; Boolean: g1.b_out = True, g2.b_out = False
    assert r.column("g1.n_out")[1:].tolist() == [1] * 10 and r.column("g2.n_out")[1:].tolist() == [8] * 10
    assert r.column("g1.b_out")[1:].tolist() == [1] * 10 and r.column("g2.b_out")[1:].tolist() == [0] * 10


def test_fmu_error_midway_keeps_rows_and_the_process_can_run_again(mini_fmus):
    r = simulate(gain_system(mini_fmus, fail_at=0.5), SimulationSettings(extrapolation=Extrapolation.NONE))
    assert r.error is not None
    # plain pythonfmu 0.7 reports an exception in do_step as fmi2Fatal (our fmi runtime shims it to fmi2Error)
    assert "'g1'" in r.error and "fmi2DoStep" in r.error and "t = 0.5" in r.error and "fatal" in r.error
    np.testing.assert_allclose(r.time_s, np.arange(6) * 0.1, atol=1e-15)
    # the others were terminated and freed (the fatal one left alone) without crashing; a second run works
    r2 = simulate(gain_system(mini_fmus),
                  SimulationSettings(extrapolation=Extrapolation.NONE, algorithm=Algorithm.JACOBI))
    assert r2.error is None and len(r2.time_s) == 11


def test_jacobi_on_fmus_delays_one_step(mini_fmus):
    r = simulate(gain_system(mini_fmus, gain=2.0),
                 SimulationSettings(extrapolation=Extrapolation.NONE, algorithm=Algorithm.JACOBI))
    z = r.column("road.z")
    np.testing.assert_allclose(r.column("g1.y")[1:], 2.0 * z[:-1], rtol=1e-12, atol=1e-15)


def test_unknown_start_value_variable_is_reported(mini_fmus):
    system = gain_system(mini_fmus)
    bad = FlatSystem("mini", (FlatComponent("road", mini_fmus["MiniRoad"], {"nope": 1.0}),), (),
                     system.default_experiment)
    with pytest.raises(SspError, match="road.nope"):
        simulate(bad, SimulationSettings(extrapolation=Extrapolation.NONE))


@pytest.mark.parametrize("algorithm", list(Algorithm))
def test_mass_chain_runs_and_is_deterministic(mini_fmus, algorithm):
    comps = (FlatComponent("road", mini_fmus["MiniRoad"]),
             FlatComponent("vehicle", mini_fmus["MiniMass"], {"m": 400.0}),
             FlatComponent("cargo", mini_fmus["MiniMass"], {"m": 3000.0, "k": 8e4, "c": 2e3}))
    conns = (FlatConnection(ref("road.z"), ref("vehicle.z_base")),
             FlatConnection(ref("road.dz"), ref("vehicle.v_base")),
             FlatConnection(ref("vehicle.x"), ref("cargo.z_base")),
             FlatConnection(ref("vehicle.v"), ref("cargo.v_base")),
             FlatConnection(ref("cargo.F_base"), ref("vehicle.F_ext"), factor=-1.0))
    system = FlatSystem("chain", comps, conns, DefaultExperiment(0.0, 2.0, 1e-3))
    settings = SimulationSettings(extrapolation=Extrapolation.NONE, algorithm=algorithm, output_interval_s=0.01)
    a = simulate(system, settings)
    b = simulate(system, settings)
    assert a.error is None and len(a.time_s) == 201
    np.testing.assert_array_equal(a.values, b.values)
    if algorithm is Algorithm.GAUSS_SEIDEL:
        assert a.step_order == ("road", "vehicle", "cargo")  # vehicle <-> cargo: one delayed input (F_ext)
