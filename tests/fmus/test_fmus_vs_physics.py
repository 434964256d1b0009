"""Each FMU alone in fmpy.simulate_fmu, with input signals where it has inputs, equals the physics layer.

Tolerance: the FMUs call the same physics functions with the same numbers in the same order, so the results
agree to rounding; 1e-12 relative to the signal's scale leaves room for summation order only (a wrong input
hold, time base or matrix would show up at the 1e-3 level or worse).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from fmpy import simulate_fmu

from cargo_cosim.physics.cargo_vertical import CargoVertical, CargoVerticalParams, StiffnessModel
from cargo_cosim.physics.en12195 import en12195_required_tension_N
from cargo_cosim.physics.road import FilteredWhiteNoiseRoad, HarmonicRoad, Iso8608Spectrum, SineRoad
from cargo_cosim.physics.suspension import QuarterVehicle, QuarterVehicleParams

RTOL = 1e-12
V = 60.0 / 3.6


def grid(h: float, n: int) -> np.ndarray:
    """FMPy's communication points t_k = t_start + k h (simulateCS), t_start = 0."""
    return np.array([k * h for k in range(n + 1)])


def close(actual, expected, scale=None) -> None:
    actual, expected = np.asarray(actual, float), np.asarray(expected, float)
    scale = float(np.max(np.abs(expected))) if scale is None else scale
    assert np.max(np.abs(actual - expected)) <= RTOL * max(scale, 1e-300)


def test_sine_road(built_fmus):
    r = simulate_fmu(str(built_fmus["RoadProfile"]), stop_time=3.0, output_interval=1e-3)
    road = SineRoad.from_frequency(0.5e-3, 0.33, V)  # Eq. 15 with the paper's 0.5 mm at 0.33 Hz
    close(r["z"], road.z_m(r["time"]), 0.5e-3)
    close(r["dz"], road.dz_m_per_s(r["time"]), 0.5e-3 * 2 * math.pi * 0.33)
    close(r["distance"], V * r["time"])


@pytest.mark.parametrize("fade_in_m", [20.0, 0.0], ids=["default-fade-in", "no-fade-in"])
def test_harmonic_road(built_fmus, fade_in_m):
    params = {"profile": 1, "road_class": 3, "seed": 11, "harmonics": 50}
    if fade_in_m != 20.0:
        params["fade_in"] = fade_in_m
    r = simulate_fmu(str(built_fmus["RoadProfile"]), stop_time=2.0, output_interval=1e-3, start_values=params)
    road = HarmonicRoad(Iso8608Spectrum.from_class(3), 0.011, 2.83, 50, 11, fade_in_m=fade_in_m)
    z, slope = road.evaluate(V * r["time"])
    close(r["z"], z)
    close(r["dz"], V * slope)


def test_filtered_noise_road(built_fmus):
    params = {"profile": 2, "road_class": 5, "seed": 4, "roughness": 0.0}
    r = simulate_fmu(str(built_fmus["RoadProfile"]), stop_time=2.0, output_interval=1e-3, start_values=params)
    road = FilteredWhiteNoiseRoad(Iso8608Spectrum.from_class(5), V, 0.011, 4)
    expected = np.array([road.value_at(t) for t in r["time"]])
    close(r["z"], expected[:, 0])
    close(r["dz"], expected[:, 1])


@pytest.mark.parametrize("profile", [0, 1, 2], ids=["sine", "harmonic", "noise"])
def test_road_does_not_depend_on_the_communication_step(built_fmus, profile):
    # sine and harmonic roads are functions of t; the noise road lives on its own 1 ms grid (physics.road_noise)
    params = {"profile": profile, "seed": 2}
    fine = simulate_fmu(str(built_fmus["RoadProfile"]), stop_time=1.0, output_interval=1e-3, start_values=params)
    coarse = simulate_fmu(str(built_fmus["RoadProfile"]), stop_time=1.0, output_interval=1e-2, start_values=params)
    close(coarse["z"], fine["z"][::10])
    close(coarse["dz"], fine["dz"][::10])


def test_vehicle_with_input_signals(built_fmus):
    h, n = 1e-3, 2000
    t = grid(h, n)
    u = np.zeros(n + 1, dtype=[("time", float), ("z_road", float), ("dz_road", float), ("F_cargo", float)])
    u["time"] = t
    u["z_road"] = 0.01 * np.sin(2 * np.pi * 1.3 * t)
    u["dz_road"] = 0.01 * 2 * np.pi * 1.3 * np.cos(2 * np.pi * 1.3 * t)
    u["F_cargo"] = 800.0 * np.sin(2 * np.pi * 3.0 * t)
    params = {"c_tire": 50.0, "k_ground": 1e3}
    r = simulate_fmu(str(built_fmus["VehicleSuspension"]), stop_time=t[-1], output_interval=h, input=u,
                     start_values=params)
    vehicle = QuarterVehicle(QuarterVehicleParams(c_tire_Ns_per_m=50.0, k_ground_N_per_m=1e3))
    x = np.zeros(4)
    u0 = [u["z_road"][0], u["dz_road"][0], u["F_cargo"][0]]
    rows = [np.r_[x, vehicle.accelerations(x, u0)[1]]]  # FMPy sets u(t_0) before initialization
    for k in range(n):
        uk = [u["z_road"][k], u["dz_road"][k], u["F_cargo"][k]]
        x = vehicle.step(x, uk, t[k + 1] - t[k])
        # a_platform at t_(k+1) with the inputs still held (what the FMU reports before the next input update)
        rows.append(np.r_[x, vehicle.accelerations(x, uk)[1]])
    rows = np.array(rows)
    assert np.allclose(r["time"], t, rtol=0, atol=1e-12)
    close(r["z_tire"], rows[:, 0])
    close(r["z_platform"], rows[:, 2])
    close(r["v_platform"], rows[:, 3])
    close(r["a_platform"], rows[:, 4])


@pytest.mark.parametrize("model", [StiffnessModel.EQUIVALENT, StiffnessModel.ROPES], ids=["equivalent", "ropes"])
def test_cargo_with_input_signals(built_fmus, model):
    h, n = 1e-3, 300 if model is StiffnessModel.ROPES else 2000
    t = grid(h, n)
    u = np.zeros(n + 1, dtype=[("time", float), ("z_platform", float), ("v_platform", float)])
    u["time"] = t
    u["z_platform"] = 2e-3 * np.sin(2 * np.pi * 2.0 * t)
    u["v_platform"] = 2e-3 * 2 * np.pi * 2.0 * np.cos(2 * np.pi * 2.0 * t)
    names = ["z_cargo", "v_cargo", "F_platform", "tension_1", "tension_2", "length_1", "length_5", "tension_max",
             "utilization", "kinetic_energy"]
    r = simulate_fmu(str(built_fmus["CargoSecuring"]), stop_time=t[-1], output_interval=h, input=u,
                     start_values={"stiffness_model": int(model)}, output=names)
    cargo = CargoVertical(CargoVerticalParams(stiffness_model=model))
    x = np.zeros(2)
    expected = {name: [] for name in names}
    for k in range(n + 1):
        if k > 0:
            x = cargo.step(x, u["z_platform"][k - 1], u["v_platform"][k - 1], t[k] - t[k - 1])
        # outputs at t_k from the state at t_k and the inputs in force when FMPy reads them: u(t_(k-1)), held
        # over the last step, and u(t_0) at t_0 (FMPy sets the inputs before initialization)
        zp, vp = u["z_platform"][max(k - 1, 0)], u["v_platform"][max(k - 1, 0)]
        out = cargo.outputs(x, zp, vp)
        for name, value in zip(names, [x[0], x[1], out.force_on_platform_N, out.tensions_N[0], out.tensions_N[1],
                                       out.lengths_m[0], out.lengths_m[4], out.max_tension_N,
                                       out.max_tension_ratio, out.kinetic_energy_J]):
            expected[name].append(value)
    for name in names:
        close(r[name], expected[name])
    assert np.max(np.abs(r["z_cargo"])) > 1e-4  # the cargo did move: the comparison is not 0 == 0


def test_cargo_calculated_parameters(built_fmus):
    from support.fmu_test_harness import Unpacked, free
    unpacked = Unpacked(built_fmus["CargoSecuring"])
    try:
        inst = unpacked.instantiate()
        pretension, strength, required, k_zz = inst.get("pretension", "strength", "required_tension",
                                                        "k_ropes_vertical")
        free(inst)
    finally:
        unpacked.close()
    assert pretension == pytest.approx(14876.4e6 * 1e-4 * 0.015, rel=1e-12)  # Eq. 10: E A eps0 = 22.31 kN
    assert strength == pytest.approx(5000 * 9.8 / 2, rel=1e-12)  # Eq. 11: 24.5 kN
    # Eq. 12 at gamma_1 = arcsin(h / l') of the default geometry (40.495 deg): the paper's 15.39 kN
    gamma_1 = math.asin(0.595 / math.sqrt(0.3955404**2 + 0.5736237**2 + 0.595**2))
    assert required == pytest.approx(en12195_required_tension_N(3000.0, gamma_1), rel=1e-12)
    assert required == pytest.approx(15.39e3, rel=1e-3)
    assert k_zz == pytest.approx(4.687e6, rel=1e-3)  # ropes.vertical_stiffness_N_per_m docstring


def test_road_honours_the_start_time(built_fmus):
    # The road is a function of the absolute simulation time (fmi2SetupExperiment's startTime included).
    r = simulate_fmu(str(built_fmus["RoadProfile"]), start_time=1.0, stop_time=1.5, output_interval=1e-3)
    road = SineRoad.from_frequency(0.5e-3, 0.33, V)
    assert r["time"][0] == 1.0
    close(r["z"], road.z_m(r["time"]), 0.5e-3)
    close(r["distance"], V * r["time"])
