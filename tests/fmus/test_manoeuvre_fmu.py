"""DrivingManoeuvre FMU: validation, units, outputs = the physics profiles at every communication point whatever the
step, state round trip, bad parameters -> fmi2Error from initialization, bad step size -> fmi2Error from doStep."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
from fmpy import read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.validation import validate_fmu

from cargo_cosim.physics.manoeuvre import ManoeuvreKind, ManoeuvreParams, sample

from support.fmu_test_harness import Unpacked, free, run_steps

FMI2_ERROR = 3
OUTPUTS = ("a_longitudinal", "a_lateral", "speed", "distance", "lateral_offset")
FIELDS = ("a_longitudinal_m_per_s2", "a_lateral_m_per_s2", "speed_m_per_s", "distance_m", "lateral_offset_m")


@pytest.fixture(scope="module")
def manoeuvre_fmu(built_fmus) -> Path:
    return built_fmus["DrivingManoeuvre"]  # tests/conftest.py: built once per session


@pytest.fixture()
def unpacked(manoeuvre_fmu):
    u = Unpacked(manoeuvre_fmu)
    yield u
    u.close()


def test_validates_with_units_and_causalities(manoeuvre_fmu):
    assert validate_fmu(str(manoeuvre_fmu)) == []
    md = read_model_description(str(manoeuvre_fmu))
    assert md.coSimulation.modelIdentifier == "DrivingManoeuvre"
    v = {x.name: x for x in md.modelVariables}
    for name, unit in (("a_longitudinal", "m/s2"), ("a_lateral", "m/s2"), ("speed", "m/s"), ("distance", "m"),
                       ("lateral_offset", "m")):
        assert (v[name].causality, v[name].unit) == ("output", unit)
    for name, unit in (("initial_speed", "m/s"), ("manoeuvre_start", "s"), ("deceleration", "m/s2"),
                       ("lateral_acceleration", "m/s2"), ("ramp_time", "s"), ("lane_offset", "m"),
                       ("hold_time", "s")):
        assert (v[name].causality, v[name].variability, v[name].unit) == ("parameter", "fixed", unit)
    assert (v["manoeuvre"].type, v["manoeuvre"].min, v["manoeuvre"].max) == ("Integer", "0", "4")
    # defaults: EN 12195-1 c_x = 0.8 g and c_y = 0.5 g (g = 9.81), 60 km/h
    assert float(v["deceleration"].start) == pytest.approx(0.8 * 9.81, rel=1e-15)
    assert float(v["lateral_acceleration"].start) == pytest.approx(0.5 * 9.81, rel=1e-15)
    assert float(v["initial_speed"].start) == pytest.approx(60 / 3.6, rel=1e-4)
    assert not any(x.causality == "input" for x in md.modelVariables)


CASES = {
    "braking": {"manoeuvre": 1, "initial_speed": 16.6667, "manoeuvre_start": 0.1, "deceleration": 7.848,
                "ramp_time": 0.2},
    "cornering": {"manoeuvre": 2, "manoeuvre_start": 0.05, "lateral_acceleration": -4.905, "ramp_time": 0.3},
    "double-lane-change": {"manoeuvre": 4, "manoeuvre_start": 0.0, "lateral_acceleration": 20.0,
                           "lane_offset": 0.5, "hold_time": 0.1},
}


def _params(values) -> ManoeuvreParams:
    d = ManoeuvreParams()
    return ManoeuvreParams(ManoeuvreKind(values.get("manoeuvre", 0)), values.get("initial_speed",
                           d.initial_speed_m_per_s), values.get("manoeuvre_start", d.start_time_s),
                           values.get("deceleration", d.deceleration_m_per_s2),
                           values.get("lateral_acceleration", d.lateral_acceleration_m_per_s2),
                           values.get("ramp_time", d.ramp_time_s), values.get("lane_offset", d.lane_offset_m),
                           values.get("hold_time", d.hold_time_s))


@pytest.mark.parametrize("case", list(CASES))
def test_outputs_are_the_physics_profile_at_every_step_size(unpacked, case):
    """The profile is a function of the absolute time: steps of 1 ms and 7 ms give exactly the physics' values."""
    values = CASES[case]
    params = _params(values)
    for h, n in ((1e-3, 700), (7e-3, 100)):
        inst = unpacked.instantiate(f"h{h}", parameters=values)
        assert inst.get(*OUTPUTS) == [getattr(sample(params, 0.0), f) for f in FIELDS]
        rows = run_steps(inst, 0.0, h, n, outputs=OUTPUTS)
        for k in (0, n // 3, n - 1):
            expected = sample(params, (k + 1) * h)
            assert rows[k] == pytest.approx([getattr(expected, f) for f in FIELDS], rel=1e-12, abs=1e-12)
        free(inst)
    # the profiles really move: braking decelerates, cornering turns right, the double lane change swerves
    if case == "braking":
        assert min(r[0] for r in rows) == pytest.approx(-7.848, rel=1e-12)
    elif case == "cornering":
        assert rows[-1][1] == pytest.approx(-4.905, rel=1e-12)
    else:
        assert max(r[4] for r in rows) > 0.49


def test_state_round_trip(unpacked):
    inst = unpacked.instantiate(parameters=CASES["braking"])
    run_steps(inst, 0.0, 1e-2, 10)
    state = inst.slave.getFMUstate()
    first = run_steps(inst, 0.1, 1e-2, 20, outputs=OUTPUTS)
    inst.slave.setFMUstate(state)
    assert run_steps(inst, 0.1, 1e-2, 20, outputs=OUTPUTS) == first
    inst.slave.setFMUstate(inst.slave.deSerializeFMUstate(inst.slave.serializeFMUstate(state)))
    assert run_steps(inst, 0.1, 1e-2, 20, outputs=OUTPUTS) == first
    assert first[-1][0] == pytest.approx(-7.848, rel=1e-12)
    inst.slave.freeFMUstate(state)
    free(inst)


BAD = [
    ({"manoeuvre": 5}, "manoeuvre = 5 is not allowed: must be in [0, 4]"),
    ({"initial_speed": -1.0}, "initial_speed = -1.0 m/s is not allowed: must be in [0.0, 100.0]"),
    ({"deceleration": 0.0}, "deceleration = 0.0 m/s2 is not allowed: must be in [1e-06, 50.0]"),
    ({"ramp_time": math.nan}, "ramp_time = nan s is not allowed: must be finite"),
    # only the physics knows: the names in its message are the FMU's
    ({"manoeuvre": 2, "lateral_acceleration": 0.0},
     "lateral_acceleration = 0.0 m/s^2 is not allowed: must be nonzero for CORNERING"),
    ({"manoeuvre": 3, "lateral_acceleration": 2.0, "lane_offset": -3.5},
     "lane_offset = -3.5 m is not allowed: must be nonzero, with the sign of the lateral acceleration 2.0 m/s^2"),
]


@pytest.mark.parametrize("values, message", BAD, ids=[f"{next(iter(v))}{i}" for i, (v, _) in enumerate(BAD)])
def test_bad_parameter_fails_initialization(unpacked, values, message):
    inst = unpacked.instantiate(parameters=values, initialize=False)
    with pytest.raises(FMICallException) as info:
        inst.slave.exitInitializationMode()
    assert info.value.status == FMI2_ERROR
    assert message in inst.log_text()
    free(inst)


def test_bad_step_size_fails_do_step(unpacked):
    """No inputs to poison: a NaN communication step is the bad input doStep must refuse with fmi2Error."""
    inst = unpacked.instantiate()
    run_steps(inst, 0.0, 1e-3, 2)
    with pytest.raises(FMICallException) as info:
        inst.slave.doStep(2e-3, math.nan)
    assert info.value.status == FMI2_ERROR
    assert "communication step size = nan s is not allowed" in inst.log_text()
    free(inst)
