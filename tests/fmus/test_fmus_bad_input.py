"""Bad input: out-of-range parameters give fmi2Error from initialization with a message naming variable, value and
allowed range; NaN/inf inputs give fmi2Error from doStep; the host process survives and can go on."""

from __future__ import annotations

import math

import pytest
from fmpy.fmi1 import FMICallException
from fmu_test_harness import Unpacked, free, run_steps

FMI2_ERROR = 3

BAD_PARAMETERS = [
    ("VehicleSuspension", {"m_tire": -30.0}, "m_tire = -30.0 kg is not allowed: must be in [0.001, 100000.0]"),
    ("VehicleSuspension", {"c_suspension": math.nan}, "c_suspension = nan N.s/m is not allowed: must be finite"),
    ("RoadProfile", {"road_class": 9}, "road_class = 9 is not allowed: must be in [1, 8]"),
    ("RoadProfile", {"profile": 1, "n_min": 3.0, "n_max": 2.0}, "n_min = 3.0 1/m is not allowed: must be < n_max"),
    ("RoadProfile", {"speed": 0.0}, "speed = 0.0 m/s is not allowed: must be in [0.001, 100.0]"),
    ("CargoSecuring", {"m_cargo": -1.0}, "m_cargo = -1.0 kg is not allowed: must be in [0.001, 1000000.0]"),
    ("CargoSecuring", {"stiffness_model": 2}, "stiffness_model = 2 is not allowed: must be in [0, 1]"),
    ("CargoSecuring", {"pretension_strain": 1.5}, "pretension_strain = 1.5 1 is not allowed: must be in [0.0, 1.0]"),
]


@pytest.mark.parametrize("model, parameters, message", BAD_PARAMETERS,
                         ids=[f"{m}-{'-'.join(p)}" for m, p, _ in BAD_PARAMETERS])
def test_out_of_range_parameter(built_fmus, model, parameters, message):
    unpacked = Unpacked(built_fmus[model])
    try:
        inst = unpacked.instantiate(parameters=parameters, initialize=False)
        with pytest.raises(FMICallException) as info:
            inst.slave.exitInitializationMode()
        assert info.value.status == FMI2_ERROR
        assert message in inst.log_text()
        free(inst)
        # the host survives: a fresh instance of the same FMU initializes and steps
        good = unpacked.instantiate("good")
        run_steps(good, 0.0, 1e-3, 3)
        free(good)
    finally:
        unpacked.close()


NON_FINITE = [("VehicleSuspension", "z_road"), ("VehicleSuspension", "F_cargo"), ("CargoSecuring", "z_platform"),
              ("CargoSecuring", "v_platform")]


@pytest.mark.parametrize("value", [math.nan, math.inf], ids=["nan", "inf"])
@pytest.mark.parametrize("model, name", NON_FINITE, ids=[f"{m}-{n}" for m, n in NON_FINITE])
def test_non_finite_input(built_fmus, model, name, value):
    unpacked = Unpacked(built_fmus[model])
    try:
        inst = unpacked.instantiate()
        run_steps(inst, 0.0, 1e-3, 2)
        inst.set(**{name: value})
        with pytest.raises(FMICallException) as info:
            inst.slave.doStep(2e-3, 1e-3)
        assert info.value.status == FMI2_ERROR
        assert f"input {name} = {value!r} at t = 0.002 s is not allowed: must be finite" in inst.log_text()
        free(inst)
    finally:
        unpacked.close()
