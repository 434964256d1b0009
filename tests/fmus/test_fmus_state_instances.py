"""State round trips, two instances of each FMU in one process, and the road, vehicle and cargo FMUs coupled in
one process."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cargo_cosim.physics.cargo_vertical import CargoVertical, CargoVerticalParams
from cargo_cosim.physics.road import SineRoad
from cargo_cosim.physics.suspension import QuarterVehicle, QuarterVehicleParams

from support.fmu_test_harness import Unpacked, free, run_steps

# model, parameters, inputs(t) for each step, outputs compared
CASES = {
    "road-noise": ("RoadProfile", {"profile": 2, "seed": 5}, None, ("z", "dz", "distance")),
    "road-harmonic": ("RoadProfile", {"profile": 1, "seed": 5, "harmonics": 30}, None, ("z", "dz")),
    "vehicle": ("VehicleSuspension", {}, lambda t: {"z_road": 0.01 * math.sin(9 * t), "dz_road": 0.09 * math.cos(9 * t),
                                                    "F_cargo": 300 * math.sin(20 * t)},
                ("z_tire", "z_platform", "v_platform", "a_platform")),
    "cargo-ropes": ("CargoSecuring", {"stiffness_model": 1},
                    lambda t: {"z_platform": 1e-3 * math.sin(12 * t), "v_platform": 12e-3 * math.cos(12 * t)},
                    ("z_cargo", "F_platform", "tension_1", "length_2", "slack")),
    "cargo-equivalent": ("CargoSecuring", {}, lambda t: {"z_platform": 1e-3 * math.sin(12 * t),
                                                         "v_platform": 12e-3 * math.cos(12 * t)},
                         ("z_cargo", "v_cargo", "F_platform", "tension_max", "kinetic_energy")),
}
H = 1e-3


def inputs_for(fn, k0: int, n: int):
    return None if fn is None else [fn((k0 + k) * H) for k in range(n)]


@pytest.mark.parametrize("case", list(CASES))
def test_state_round_trip(built_fmus, case):
    model, params, fn, outputs = CASES[case]
    unpacked = Unpacked(built_fmus[model])
    try:
        inst = unpacked.instantiate(parameters=params)
        run_steps(inst, 0.0, H, 20, inputs_for(fn, 0, 20))
        state = inst.slave.getFMUstate()
        first = run_steps(inst, 20 * H, H, 30, inputs_for(fn, 20, 30), outputs)
        inst.slave.setFMUstate(state)
        second = run_steps(inst, 20 * H, H, 30, inputs_for(fn, 20, 30), outputs)
        assert second == first  # bit for bit: integrator, RNG and internal grid position were all restored
        blob = inst.slave.serializeFMUstate(state)
        inst.slave.setFMUstate(inst.slave.deSerializeFMUstate(blob))
        third = run_steps(inst, 20 * H, H, 30, inputs_for(fn, 20, 30), outputs)
        assert third == first
        assert any(abs(float(v)) > 0 for row in first for v in row)
        inst.slave.freeFMUstate(state)
        free(inst)
    finally:
        unpacked.close()


@pytest.mark.parametrize("case", list(CASES))
def test_two_instances_in_one_process(built_fmus, case):
    # Two instances with different parameters, stepped alternately, each equal to a run of its own.
    model, params, fn, outputs = CASES[case]
    other = dict(params)
    key = {"RoadProfile": "seed", "VehicleSuspension": "m_platform", "CargoSecuring": "m_cargo"}[model]
    other[key] = {"seed": 9, "m_platform": 3000.0, "m_cargo": 2000.0}[key]
    unpacked = Unpacked(built_fmus[model])
    try:
        alone = {}
        for label, p in (("a", params), ("b", other)):
            inst = unpacked.instantiate(label, p)
            alone[label] = run_steps(inst, 0.0, H, 40, inputs_for(fn, 0, 40), outputs)
            free(inst)
        a, b = unpacked.instantiate("a", params), unpacked.instantiate("b", other)
        together = {"a": [], "b": []}
        for k in range(40):
            for label, inst in (("a", a), ("b", b)):
                together[label] += run_steps(inst, k * H, H, 1, inputs_for(fn, k, 1), outputs)
        free(a), free(b)
    finally:
        unpacked.close()
    assert together == alone
    assert together["a"] != together["b"]


def test_all_three_fmus_coupled_in_one_process(built_fmus):
    """road -> vehicle <-> cargo, Jacobi with the exchange order below, equals the same scheme on the physics."""
    h, n = 1e-3, 1000
    road_fmu, vehicle_fmu, cargo_fmu = (Unpacked(built_fmus[m]) for m in
                                        ("RoadProfile", "VehicleSuspension", "CargoSecuring"))
    try:
        road = road_fmu.instantiate("road", {"amplitude": 0.01})
        vehicle = vehicle_fmu.instantiate("vehicle")
        cargo = cargo_fmu.instantiate("cargo")
        got = []
        for k in range(n + 1):
            zp, vp = vehicle.get("z_platform", "v_platform")
            cargo.set(z_platform=zp, v_platform=vp)
            (force,) = cargo.get("F_platform")  # direct feedthrough: uses z_platform(t_k) just set
            z, dz = road.get("z", "dz")
            vehicle.set(z_road=z, dz_road=dz, F_cargo=force)
            got.append((zp, force, cargo.get("z_cargo")[0]))
            if k < n:
                for inst in (road, vehicle, cargo):
                    inst.slave.doStep(k * h, h)
        for inst in (road, vehicle, cargo):
            free(inst)
    finally:
        for u in (road_fmu, vehicle_fmu, cargo_fmu):
            u.close()
    # the same exchange on the physics layer
    sine = SineRoad.from_frequency(0.01, 0.33, 60 / 3.6)
    qv, cv = QuarterVehicle(QuarterVehicleParams()), CargoVertical(CargoVerticalParams())
    xv, xc = np.zeros(4), np.zeros(2)
    expected = []
    for k in range(n + 1):
        t = k * h
        zp, vp = xv[2], xv[3]
        force = cv.outputs(xc, zp, vp).force_on_platform_N
        expected.append((zp, force, xc[0]))
        if k < n:
            xv = qv.step(xv, [sine.z_m(t), sine.dz_m_per_s(t), force], h)
            xc = cv.step(xc, zp, vp, h)
    got, expected = np.array(got), np.array(expected)
    scale = np.max(np.abs(expected), axis=0)
    assert np.all(scale > 0)
    assert np.all(np.max(np.abs(got - expected), axis=0) <= 1e-12 * scale)  # same arithmetic (see vs_physics)
