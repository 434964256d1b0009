"""Accuracy per cost on the real system: input extrapolation at 10 ms against no extrapolation at 1 ms.

Reference: the monolithic solution of the same linear 3-DOF equations (``simulate_monolithic``, LSODA at
rtol 1e-10), paper-sine set (Table 3, 0.5 mm at 0.33 Hz), 10 s. Issue 5: with extrapolation at a 10 ms step the
max z_cargo error must be at most the 1 ms error without it. With the CargoSecuring FMU holding its inputs over
the step (physics PlatformMotion.HELD, the default) every input takes LINEAR (measured: 1 ms plain 4.3 um, 10 ms
linear 0.45-0.51 um). When the FMU moves z_platform inside the step itself (EXTRAPOLATED: z_p + v_p tau from the
step-start values) that input takes START instead (measured: 1 ms plain 1.68 / 10.1 um, 10 ms 1.35 / 0.49 um
for Jacobi / Gauss-Seidel); LINEAR there would extrapolate it twice.
"""

from __future__ import annotations

import numpy as np
import pytest

from cargo_cosim.master import Algorithm, Extrapolation, SimulationSettings, simulate
from cargo_cosim.physics.cargo_vertical import CargoVerticalParams
from cargo_cosim.physics.reference import simulate_monolithic
from cargo_cosim.physics.suspension import QuarterVehicleParams
from cargo_cosim.ssp import load_system

B0_M = 0.5e-3
W_RAD_S = 2 * np.pi * 16.6667 / 50.50515151515151


@pytest.fixture(scope="module")
def monolithic():
    t = np.arange(0.0, 10.0 + 1e-9, 0.01)
    return simulate_monolithic(QuarterVehicleParams(), CargoVerticalParams(), lambda s: B0_M * np.sin(W_RAD_S * s),
                               lambda s: B0_M * W_RAD_S * np.cos(W_RAD_S * s), t)


def max_error(cargo_ssp, monolithic, algorithm, step_s, extrapolation, overrides=(), per_input=()):
    system = load_system(cargo_ssp, parameter_set="paper-sine", overrides=overrides)
    if extrapolation is Extrapolation.NONE:
        per_input = ()
    r = simulate(system, SimulationSettings(stop_time_s=10.0, step_size_s=step_s, algorithm=algorithm,
                                            extrapolation=extrapolation, extrapolation_per_input=per_input,
                                            output_interval_s=0.01,
                                            record=("cargo.z_cargo",))).raise_if_failed()
    return float(np.max(np.abs(r.column("cargo.z_cargo") - monolithic.z_cargo_m)))


@pytest.mark.slow
@pytest.mark.parametrize("algorithm", list(Algorithm), ids=lambda a: a.value)
def test_start_on_an_input_the_fmu_extrapolates_itself(cargo_ssp, monolithic, algorithm):
    if "platform_motion" not in _cargo_parameters(load_system(cargo_ssp)):
        pytest.skip("this CargoSecuring FMU has no platform_motion parameter")
    kw = dict(overrides=("cargo.platform_motion=1",), per_input=(("cargo.z_platform", Extrapolation.START),))
    plain_1ms = max_error(cargo_ssp, monolithic, algorithm, 1e-3, Extrapolation.NONE, **kw)
    linear_10ms = max_error(cargo_ssp, monolithic, algorithm, 1e-2, Extrapolation.LINEAR, **kw)
    assert linear_10ms <= plain_1ms


def _cargo_parameters(system):
    from cargo_cosim.master import build_components

    cargo = next(c for c in build_components(system) if c.name == "cargo")
    return {name for name, info in cargo.variables.items() if info.causality.value == "parameter"}


@pytest.mark.slow
@pytest.mark.parametrize("algorithm", list(Algorithm), ids=lambda a: a.value)
def test_linear_extrapolation_at_10ms_beats_plain_1ms(cargo_ssp, monolithic, algorithm):
    plain_1ms = max_error(cargo_ssp, monolithic, algorithm, 1e-3, Extrapolation.NONE)
    linear_10ms = max_error(cargo_ssp, monolithic, algorithm, 1e-2, Extrapolation.LINEAR)
    assert linear_10ms <= plain_1ms
    # and second order: a 5x smaller step cuts it by more than 10x (O(h^2): 25x; measured 1.35 -> 0.054 um)
    linear_2ms = max_error(cargo_ssp, monolithic, algorithm, 2e-3, Extrapolation.LINEAR)
    assert linear_2ms < linear_10ms / 10
