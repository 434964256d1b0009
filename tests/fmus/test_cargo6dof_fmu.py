"""CargoSecuring6DOF FMU: validation, the 3-DOF FMU's interface (same names, units, causalities) plus the 6-DOF
variables, outputs = the physics (Cargo6Dof) bit for bit, independence of the communication step, state round trip,
bad parameters -> fmi2Error from initialization, NaN inputs -> fmi2Error from doStep, braking load on the platform
and sliding onset. Simulated times are short (<= 0.4 s)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.validation import validate_fmu

from cargo_cosim.physics import cargo6dof_analysis as an
from cargo_cosim.physics.cargo6dof_model import Cargo6Dof
from cargo_cosim.physics.cargo6dof_params import Cargo6DofParams, make_inputs

from support.fmu_test_harness import Unpacked, free, run_steps

FMI2_ERROR = 3
G_PAPER = 9.8  # the FMU's default g (the paper's, Eq. 11: S_p = 24.5 kN), as the 3-DOF FMU
INPUTS = ("z_platform", "v_platform", "a_platform", "a_longitudinal", "a_lateral", "pitch_platform", "roll_platform")
NEW_OUTPUTS = {"x": "m", "y": "m", "z": "m", "roll": "rad", "pitch": "rad", "yaw": "rad", "normal_force_1": "N",
               "normal_force_2": "N", "normal_force_3": "N", "normal_force_4": "N", "normal_force_total": "N",
               "lift_1": "m", "lift_2": "m", "lift_3": "m", "lift_4": "m", "lift_max": "m", "sliding_distance": "m",
               "slip_path": "m", "kinetic_energy_relative": "J", "F_platform_x": "N", "F_platform_y": "N"}


@pytest.fixture(scope="module")
def cargo6_fmu(built_fmus) -> Path:
    return built_fmus["CargoSecuring6DOF"]  # tests/conftest.py: built once per session


@pytest.fixture(scope="module")
def unpacked(cargo6_fmu):
    u = Unpacked(cargo6_fmu)
    yield u
    u.close()


def _variables(fmu: Path):
    return {v.name: v for v in read_model_description(str(fmu)).modelVariables}


@pytest.mark.slow
def test_validates(cargo6_fmu):
    assert validate_fmu(str(cargo6_fmu)) == []
    assert read_model_description(str(cargo6_fmu)).coSimulation.canGetAndSetFMUstate


def test_every_output_is_readable_in_initialization_mode(unpacked):
    """A master propagates coupled values before fmi2ExitInitializationMode: every output must answer by then."""
    inst = unpacked.instantiate("init", initialize=False)
    names = [v.name for v in unpacked.description.modelVariables if v.causality == "output"]
    values = inst.get(*names)
    assert len(values) == len(names) == 44  # 20 of the 3-DOF interface + 24 of the 6-DOF model
    inst.slave.exitInitializationMode()
    free(inst)


def test_interface_contains_the_3dof_interface(cargo6_fmu, built_fmus):
    """Every input, output and calculated parameter of CargoSecuring that means the same exists with the same
    type, unit and causality (so the 6-DOF FMU can take the 3-DOF FMU's place in SystemStructure.ssd)."""
    six, three = _variables(cargo6_fmu), _variables(built_fmus["CargoSecuring"])
    shared = [v for v in three.values() if v.causality in ("input", "output", "calculatedParameter")]
    assert len(shared) == 2 + 3 + 12 + 5 + 4  # z/v_platform; z/v_cargo, F; tensions, lengths; max..overload; calc.
    for v in shared:
        assert v.name in six, v.name
        assert (six[v.name].type, six[v.name].unit, six[v.name].causality) == (v.type, v.unit, v.causality), v.name
    # the parameters that mean the same carry the same defaults (Table 2/3, Eq. 10-12)
    for name in ("m_cargo", "cargo_length", "cargo_width", "cargo_height", "gap_x", "gap_y", "E_rope", "A_rope",
                 "pretension_strain", "nominal_load", "k_p", "k_r", "mu", "f_mu", "c_x", "c_z", "g"):
        assert (six[name].unit, six[name].start) == (three[name].unit, three[name].start), name
    for name in INPUTS:
        assert six[name].causality == "input" and six[name].unit == ("rad" if "pitch" in name or "roll" in name
                                                                       else three.get(name, six[name]).unit)
    for name, unit in NEW_OUTPUTS.items():
        assert (six[name].causality, six[name].unit) == ("output", unit), name
    for name in ("sliding", "tipping", "lift_off", "slack", "overload"):
        assert (six[name].type, six[name].causality) == ("Boolean", "output")


@pytest.mark.slow
def test_calculated_parameters_equal_the_3dof_fmu(unpacked, built_fmus):
    """Pretension T0 = EA eps0 = 22.31 kN (Eq. 10), S_p = 24.5 kN (Eq. 11), Eq. 12 15.39 kN, K_zz = 4.687e6 N/m:
    the same numbers as the 3-DOF FMU's; the onsets are cargo6dof_analysis's balances with g = 9.8."""
    names = ("pretension", "strength", "required_tension", "k_ropes_vertical")
    six = unpacked.instantiate("six")
    three_unpacked = Unpacked(built_fmus["CargoSecuring"])
    try:
        three = three_unpacked.instantiate("three")
        assert six.get(*names) == three.get(*names)
        free(three)
    finally:
        three_unpacked.close()
    assert six.get(*names) == pytest.approx([22314.6, 24500.0, 15388.2, 4.6868e6], rel=1e-4)
    cargo = Cargo6Dof(Cargo6DofParams(g_m_per_s2=G_PAPER))
    onsets = six.get("a_sliding_longitudinal", "a_sliding_lateral", "a_tipping_lateral")
    assert onsets == pytest.approx([an.sliding_onset_acceleration_m_per_s2(cargo, np.array([-1.0, 0.0, 0.0])),
                                    an.sliding_onset_acceleration_m_per_s2(cargo, np.array([0.0, 1.0, 0.0])),
                                    an.tipping_onset_acceleration_m_per_s2(cargo, 1.0)], rel=1e-12)
    # mu (g + sum T u_z / m): the ropes' ~90 kN pull adds to the weight; EN 12195-1 c_x g = 7.85 < onset
    assert onsets[0] == pytest.approx(11.91, abs=0.01) and onsets[0] > 0.8 * 9.81
    free(six)


def _inputs_at(t: float) -> dict:
    """Braking ramp, a left turn, a vertical wobble and a slight platform tilt together."""
    return {"z_platform": 1e-3 * math.sin(9 * t), "v_platform": 9e-3 * math.cos(9 * t),
            "a_platform": -0.081 * math.sin(9 * t), "a_longitudinal": -20.0 * t, "a_lateral": 10.0 * t,
            "pitch_platform": 0.01, "roll_platform": -0.005}


OUT = ("z_cargo", "v_cargo", "F_platform", "tension_1", "tension_4", "length_2", "x", "y", "roll", "pitch",
       "normal_force_1", "normal_force_3", "lift_max", "sliding_distance", "kinetic_energy", "utilization")


@pytest.mark.slow
def test_outputs_equal_the_physics(unpacked):
    """The FMU is a thin wrapper: its outputs after each 2 ms step are Cargo6Dof's (g = 9.8), to 1e-12."""
    cargo = Cargo6Dof(Cargo6DofParams(g_m_per_s2=G_PAPER))
    x = cargo.initial_state()
    inst = unpacked.instantiate("wrapper")
    h, n = 2e-3, 40
    inputs = [_inputs_at(k * h) for k in range(n)]
    rows = run_steps(inst, 0.0, h, n, inputs, OUT)
    for k in range(n):
        u = make_inputs(*(inputs[k][name] for name in INPUTS))
        x = cargo.step(x, u, h)
        o = cargo.outputs(x, u)
        expected = [o.z_cargo_m, o.v_cargo_m_per_s, o.force_on_platform_dynamic_N, o.rope_tensions_N[0],
                    o.rope_tensions_N[3], o.rope_lengths_m[1], o.displacement_m[0], o.displacement_m[1], o.roll_rad,
                    o.pitch_rad, o.contact_normal_N[3], o.contact_normal_N[0], o.max_corner_lift_m,
                    o.sliding_distance_m, 0.5 * 3000.0 * o.v_cargo_m_per_s**2, o.max_tension_ratio]
        assert rows[k] == pytest.approx(expected, rel=1e-12, abs=1e-15), k
    assert abs(rows[-1][6]) > 1e-7  # the loads really moved the cargo
    free(inst)


def test_corner_outputs_pick_the_corners_of_a_finer_contact_grid(unpacked):
    """With a 3 x 4 grid of contact points, normal_force_1..4 are the points at the corners (front left, rear left,
    rear right, front right = (+x,+y), (-x,+y), (-x,-y), (+x,-y)), located by their coordinates in the physics."""
    grid = {"contact_points_x": 3, "contact_points_y": 4}
    cargo = Cargo6Dof(Cargo6DofParams(g_m_per_s2=G_PAPER, contact_points_x=3, contact_points_y=4))
    inst = unpacked.instantiate("grid", parameters=grid)
    load = {"a_longitudinal": -4.0, "a_lateral": 1.5}
    fmu = run_steps(inst, 0.0, 1e-3, 5, [load] * 5, ("normal_force_1", "normal_force_2", "normal_force_3",
                                                     "normal_force_4", "normal_force_total"))[-1]
    x = cargo.initial_state()
    u = make_inputs(a_longitudinal_m_per_s2=-4.0, a_lateral_m_per_s2=1.5)
    for _ in range(5):
        x = cargo.step(x, u, 1e-3)
    normal = cargo.outputs(x, u).contact_normal_N
    points = cargo.model.contact_points_m
    corners = [int(np.flatnonzero((np.sign(points[:, 0]) == sx) & (np.sign(points[:, 1]) == sy)
                                  & (np.abs(points[:, 0]) == points[:, 0].max())
                                  & (np.abs(points[:, 1]) == points[:, 1].max()))[0])
               for sx, sy in ((1, 1), (-1, 1), (-1, -1), (1, -1))]
    assert fmu[:4] == pytest.approx([normal[j] for j in corners], rel=1e-12)
    assert fmu[4] == pytest.approx(normal.sum(), rel=1e-12) and fmu[4] > sum(fmu[:4])  # inner points bear load
    free(inst)


@pytest.mark.slow
def test_result_does_not_depend_on_the_communication_step(unpacked):
    """Inputs held constant: 1 ms and 4 ms steps run the same 0.1 ms substeps, so the outputs agree to round-off."""
    held = {"a_longitudinal": -7.848, "a_lateral": 2.0, "a_platform": 0.3}
    rows = {}
    for h in (1e-3, 4e-3):
        n = round(0.04 / h)
        inst = unpacked.instantiate(f"h{h}")
        rows[h] = run_steps(inst, 0.0, h, n, [held] * n, OUT)[-1]
        free(inst)
    assert rows[1e-3] == pytest.approx(rows[4e-3], rel=1e-9, abs=1e-13)


def test_state_round_trip(unpacked):
    inst = unpacked.instantiate()
    h = 1e-3
    run_steps(inst, 0.0, h, 20, [_inputs_at(k * h) for k in range(20)])
    state = inst.slave.getFMUstate()
    later = [_inputs_at((20 + k) * h) for k in range(20)]
    first = run_steps(inst, 20 * h, h, 20, later, OUT + ("sliding", "tipping"))
    inst.slave.setFMUstate(state)
    assert run_steps(inst, 20 * h, h, 20, later, OUT + ("sliding", "tipping")) == first  # bit for bit
    inst.slave.setFMUstate(inst.slave.deSerializeFMUstate(inst.slave.serializeFMUstate(state)))
    assert run_steps(inst, 20 * h, h, 20, later, OUT + ("sliding", "tipping")) == first
    inst.slave.freeFMUstate(state)
    free(inst)


@pytest.mark.slow
def test_two_instances_in_one_process_are_independent(unpacked):
    """pythonfmu runs every instance in one interpreter: interleaved instances with different loads each give
    exactly what a lone instance gives."""
    loads = ({"a_longitudinal": -5.0}, {"a_lateral": 3.0, "a_platform": 0.5})
    alone = []
    for k, load in enumerate(loads):
        inst = unpacked.instantiate(f"alone{k}")
        alone.append(run_steps(inst, 0.0, 1e-3, 15, [load] * 15, OUT))
        free(inst)
    a, b = unpacked.instantiate("a"), unpacked.instantiate("b")
    rows = ([], [])
    for k in range(15):
        for i, inst in enumerate((a, b)):
            rows[i].append(run_steps(inst, k * 1e-3, 1e-3, 1, [loads[i]], OUT)[0])
    assert list(rows) == alone
    free(a)
    free(b)


BAD = [
    ({"m_cargo": -1.0}, "m_cargo = -1.0 kg is not allowed: must be in [0.001, 1000000.0]"),
    ({"contact_points_x": 1}, "contact_points_x = 1 is not allowed: must be in [2, 50]"),
    ({"mu": math.nan}, "mu = nan 1 is not allowed: must be finite"),
    ({"platform_vertical": 2}, "platform_vertical = 2 is not allowed: must be in [0, 1]"),
    ({"g": 0.0}, "g = 0.0 m/s2 is not allowed: must be in [0.001, 100.0]"),
    # only the physics knows: vertical ropes (no gaps) give no horizontal lashing force without friction (Eq. 12)
    ({"gap_x": 0.0, "gap_y": 0.0, "mu": 0.0},
     "gamma_1 (from the geometry) = 1.5707963267948966 is not allowed: must be < pi/2 when mu = 0"),
]


@pytest.mark.parametrize("values, message", BAD, ids=[f"{next(iter(v))}{i}" for i, (v, _) in enumerate(BAD)])
def test_bad_parameter_fails_initialization(unpacked, values, message):
    inst = unpacked.instantiate("bad", parameters=values, initialize=False)
    with pytest.raises(FMICallException) as info:
        inst.slave.exitInitializationMode()
    assert info.value.status == FMI2_ERROR
    assert message in inst.log_text()
    free(inst)
    good = unpacked.instantiate("good")  # the host and the FMU survive
    run_steps(good, 0.0, 1e-3, 2)
    free(good)


@pytest.mark.parametrize("name", ["a_platform", "a_longitudinal", "a_lateral", "z_platform", "roll_platform"])
def test_nan_input_fails_do_step(unpacked, name):
    inst = unpacked.instantiate()
    run_steps(inst, 0.0, 1e-3, 2)
    inst.set(**{name: math.nan})
    with pytest.raises(FMICallException) as info:
        inst.slave.doStep(2e-3, 1e-3)
    assert info.value.status == FMI2_ERROR
    assert f"input {name} = nan at t = 0.002 s is not allowed: must be finite" in inst.log_text()
    free(inst)


@pytest.mark.slow
def test_braking_below_the_onset_holds_and_loads_the_platform(unpacked):
    """EN 12195-1 c_x = 0.8 g braking (ramped in over 0.1 s, held 0.2 s) is below the 11.9 m/s^2 sliding onset:
    the cargo stays (no sliding flag, < 0.5 mm), and at rest relative to the platform the force it puts on the
    platform balances its inertia: F_platform_x = -m a_x = 23.5 kN (within 1 %: the rope mode's ring),
    F_platform (vertical, dynamic) ~ 0."""
    inst = unpacked.instantiate()
    h, a = 2e-3, -0.8 * 9.81
    inputs = [{"a_longitudinal": a * min(1.0, (k + 1) * h / 0.1)} for k in range(150)]
    rows = run_steps(inst, 0.0, h, 150, inputs, ("sliding", "sliding_distance", "F_platform_x", "F_platform",
                                                 "tipping", "normal_force_1", "normal_force_2"))
    assert not any(r[0] or r[4] for r in rows)
    assert max(r[1] for r in rows) < 5e-4
    assert rows[-1][2] == pytest.approx(-3000.0 * a, rel=0.01)
    assert abs(rows[-1][3]) < 0.01 * 3000.0 * abs(a)
    assert rows[-1][5] > rows[-1][6]  # braking pitches the load onto the front corners
    free(inst)


@pytest.mark.slow
def test_braking_above_the_onset_slides(unpacked):
    """1.3 x the calculated sliding onset (stepped in): the sliding flag rises and the slip path grows."""
    inst = unpacked.instantiate()
    (onset,) = inst.get("a_sliding_longitudinal")
    rows = run_steps(inst, 0.0, 2e-3, 60, [{"a_longitudinal": -1.3 * onset}] * 60,
                     ("sliding", "slip_path", "x", "tipping"))
    assert any(r[0] for r in rows)
    assert rows[-1][1] > 1e-3 and rows[-1][2] > 1e-3  # slid forward (+x) by more than a millimetre
    assert not any(r[3] for r in rows)
    free(inst)


@pytest.mark.slow
def test_state_round_trip_keeps_the_friction_state(unpacked):
    """Issue 17: the stick anchors and contact states are part of the FMU state. Saved while sliding (1.3 x the
    onset), restored after the run went on and stuck again under a smaller load: the run from the saved state
    repeats bit for bit (flags included), also through serialize/deserialize."""
    inst = unpacked.instantiate()
    (onset,) = inst.get("a_sliding_longitudinal")
    h = 2e-3
    rows = run_steps(inst, 0.0, h, 15, [{"a_longitudinal": -1.3 * onset}] * 15, ("sliding",))
    assert rows[-1][0]
    state = inst.slave.getFMUstate()
    blob = inst.slave.serializeFMUstate(state)
    later = [{"a_longitudinal": -0.5 * onset}] * 100
    names = ("sliding", "slip_path", "x", "tension_1", "F_platform_x")
    first = run_steps(inst, 15 * h, h, 100, later, names)
    assert first[0][0] and not first[-1][0]  # still sliding right after the save, stuck again at the end
    inst.slave.setFMUstate(state)
    assert run_steps(inst, 15 * h, h, 100, later, names) == first
    inst.slave.setFMUstate(inst.slave.deSerializeFMUstate(blob))
    assert run_steps(inst, 15 * h, h, 100, later, names) == first
    inst.slave.freeFMUstate(state)
    free(inst)
