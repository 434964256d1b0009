"""Quarter vehicle (Eq. 13 rows 1-2 with the cargo force as input): state space, exact ZOH step, static gains."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.signal import cont2discrete

from cargo_cosim.physics.errors import ParameterError
from cargo_cosim.physics.suspension import (
    INPUT_NAMES,
    OUTPUT_NAMES,
    STATE_NAMES,
    QuarterVehicle,
    QuarterVehicleParams,
)

TABLE3 = QuarterVehicleParams()  # paper Table 3: m1 30 kg, k1 400 kN/m, m2 4 t, k2 265 kN/m, c2 4.2 kN s/m
# Every term switched on, so that no matrix entry is tested only against zero.
FULL = QuarterVehicleParams(
    m_tire_kg=45.0,
    k_tire_N_per_m=350e3,
    c_tire_Ns_per_m=300.0,
    m_platform_kg=3500.0,
    k_suspension_N_per_m=200e3,
    c_suspension_Ns_per_m=5e3,
    k_ground_N_per_m=8e4,
    c_ground_Ns_per_m=1.2e3,
)
PARAMS = [TABLE3, FULL]
IDS = ["table3", "all_terms"]


def test_table3_defaults() -> None:
    # physics_api.md / paper Table 3; c1 is not given in the paper (0), k_ground = c_ground = 0 for a real vehicle.
    p = QuarterVehicleParams()
    assert (p.m_tire_kg, p.k_tire_N_per_m, p.c_tire_Ns_per_m) == (30.0, 400e3, 0.0)
    assert (p.m_platform_kg, p.k_suspension_N_per_m, p.c_suspension_Ns_per_m) == (4000.0, 265e3, 4.2e3)
    assert (p.k_ground_N_per_m, p.c_ground_Ns_per_m) == (0.0, 0.0)
    assert len(STATE_NAMES) == 4 and len(INPUT_NAMES) == 3 and len(OUTPUT_NAMES) == 6


def test_state_space_entries_from_newton() -> None:
    # Module docstring equations written out for FULL: m1 a1 = -k1(z1-zr) - c1(v1-dzr) - k2(z1-z2) - c2(v1-v2),
    # m2 a2 = -k2(z2-z1) - c2(v2-v1) - kg z2 - cg v2 + F.
    p = FULL
    A, B, C, D = QuarterVehicle(p).state_space()
    x = np.array([1e-3, -2e-3, 3e-3, 4e-3])
    u = np.array([-5e-4, 6e-3, 700.0])
    z1, v1, z2, v2 = x
    zr, dzr, F = u
    a1 = (-p.k_tire_N_per_m * (z1 - zr) - p.c_tire_Ns_per_m * (v1 - dzr) - p.k_suspension_N_per_m * (z1 - z2)
          - p.c_suspension_Ns_per_m * (v1 - v2)) / p.m_tire_kg
    a2 = (-p.k_suspension_N_per_m * (z2 - z1) - p.c_suspension_Ns_per_m * (v2 - v1) - p.k_ground_N_per_m * z2
          - p.c_ground_Ns_per_m * v2 + F) / p.m_platform_kg
    np.testing.assert_allclose(A @ x + B @ u, [v1, a1, v2, a2], rtol=1e-13)
    np.testing.assert_allclose(C @ x + D @ u, [z1, v1, z2, v2, a1, a2], rtol=1e-13)
    assert QuarterVehicle(p).accelerations(x, u) == pytest.approx((a1, a2), rel=1e-13)


@pytest.mark.parametrize("params", PARAMS, ids=IDS)
@pytest.mark.parametrize("dt_s", [1e-4, 1e-3, 0.01, 0.1])
def test_discretisation_matches_scipy_cont2discrete(params: QuarterVehicleParams, dt_s: float) -> None:
    # scipy.signal.cont2discrete(method="zoh") is an independent implementation of the same exact ZOH map.
    vehicle = QuarterVehicle(params)
    A, B, C, D = vehicle.state_space()
    Ad_ref, Bd_ref, *_ = cont2discrete((A, B, C, D), dt_s, method="zoh")
    Ad, Bd = vehicle.discrete_matrices(dt_s)
    np.testing.assert_allclose(Ad, Ad_ref, rtol=1e-10, atol=1e-12 * np.abs(Ad_ref).max())
    np.testing.assert_allclose(Bd, Bd_ref, rtol=1e-10, atol=1e-12 * np.abs(Bd_ref).max())


def test_step_matches_tight_ode_integration_with_held_input() -> None:
    # The ZOH step is exact for a held input: compare with solve_ivp at rtol 1e-12 over one 50 ms step.
    vehicle = QuarterVehicle(FULL)
    A, B, _, _ = vehicle.state_space()
    x0 = np.array([2e-3, -0.01, -1e-3, 0.02])
    u = np.array([5e-4, 0.03, -1500.0])
    ref = solve_ivp(lambda t, x: A @ x + B @ u, (0.0, 0.05), x0, method="DOP853", rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(vehicle.step(x0, u, 0.05), ref.y[:, -1], rtol=1e-9, atol=1e-13)


def test_step_composes_and_is_cached() -> None:
    # Exactness under a constant input means the semigroup property: two steps of dt == one step of 2 dt.
    vehicle = QuarterVehicle(FULL)
    x0 = np.array([1e-3, 0.0, -2e-3, 0.01])
    u = np.array([3e-4, 0.0, 250.0])
    two = vehicle.step(vehicle.step(x0, u, 0.02), u, 0.02)
    np.testing.assert_allclose(two, vehicle.step(x0, u, 0.04), rtol=1e-12, atol=1e-16)
    assert vehicle.discrete_matrices(0.02) is vehicle.discrete_matrices(0.02)
    Ad, _ = vehicle.discrete_matrices(0.02)
    with pytest.raises(ValueError):
        Ad[0, 0] = 1.0  # cached matrices are read-only, a caller cannot corrupt the cache


def _settle(vehicle: QuarterVehicle, u: np.ndarray) -> np.ndarray:
    # Slowest time constant of Table 3 is < 1 s; 20 steps of 10 s leave e^-200 of any transient.
    x = np.zeros(4)
    for _ in range(20):
        x = vehicle.step(x, u, 10.0)
    return x


@pytest.mark.parametrize("z_road_m", [1e-3, -0.02])
def test_static_road_lift_moves_everything_with_the_road(z_road_m: float) -> None:
    # With k_ground = 0 the springs only see differences: a static lift z_r gives z_tire = z_platform = z_r.
    x = _settle(QuarterVehicle(TABLE3), np.array([z_road_m, 0.0, 0.0]))
    np.testing.assert_allclose(x, [z_road_m, 0.0, z_road_m, 0.0], rtol=1e-12, atol=1e-12 * abs(z_road_m))


def test_static_platform_force_gives_series_spring_deflections() -> None:
    # Static force F (up) on the platform: tire spring stretches F/k1, suspension F/k2 (springs in series).
    p = TABLE3
    F = 3000.0 * 9.8
    x = _settle(QuarterVehicle(p), np.array([0.0, 0.0, F]))
    z_tire = F / p.k_tire_N_per_m
    z_platform = z_tire + F / p.k_suspension_N_per_m
    # atol: round-off of velocities (m/s) relative to a 0.18 m deflection.
    np.testing.assert_allclose(x, [z_tire, 0.0, z_platform, 0.0], rtol=1e-12, atol=1e-12 * z_platform)
    np.testing.assert_allclose(QuarterVehicle(p).static_state(0.0, F), x, rtol=1e-12, atol=1e-12 * z_platform)


def test_static_gains_with_ground_tie() -> None:
    # Springs k1 (road-tire), k2 (tire-platform), kg (platform-ground); statics of the docstring equations:
    # z2 / z_r = k1 k2 / (k1 k2 + k1 kg + k2 kg), z1 = z2 (k2 + kg) / k2; for F alone
    # z2 = F (k1 + k2) / (k1 k2 + k1 kg + k2 kg), z1 = z2 k2 / (k1 + k2).
    p = FULL
    k1, k2, kg = p.k_tire_N_per_m, p.k_suspension_N_per_m, p.k_ground_N_per_m
    det = k1 * k2 + k1 * kg + k2 * kg
    z_r, F = 4e-3, 2000.0
    z2 = z_r * k1 * k2 / det + F * (k1 + k2) / det
    z1 = (k1 * z_r + k2 * z2) / (k1 + k2)
    x = _settle(QuarterVehicle(p), np.array([z_r, 0.0, F]))
    np.testing.assert_allclose(x, [z1, 0.0, z2, 0.0], rtol=1e-12, atol=1e-12 * abs(z2))


def test_undamped_tire_on_fixed_platform_oscillates_at_its_natural_frequency() -> None:
    # m1 on k1 + k2 with the platform held by a huge mass: period 2 pi sqrt(m1 / (k1 + k2)); c = 0 everywhere.
    p = QuarterVehicleParams(c_suspension_Ns_per_m=0.0, m_platform_kg=1e12)
    omega = math.sqrt((p.k_tire_N_per_m + p.k_suspension_N_per_m) / p.m_tire_kg)
    dt = 1e-4
    vehicle = QuarterVehicle(p)
    x = np.array([1e-3, 0.0, 0.0, 0.0])
    n = 400
    zs = []
    for _ in range(n):
        x = vehicle.step(x, np.zeros(3), dt)
        zs.append(x[0])
    t = dt * np.arange(1, n + 1)
    np.testing.assert_allclose(zs, 1e-3 * np.cos(omega * t), atol=1e-3 * 1e-9)


FIELDS_POSITIVE = ["m_tire_kg", "k_tire_N_per_m", "m_platform_kg", "k_suspension_N_per_m"]
FIELDS_NON_NEGATIVE = ["c_tire_Ns_per_m", "c_suspension_Ns_per_m", "k_ground_N_per_m", "c_ground_Ns_per_m"]


@pytest.mark.parametrize("name", FIELDS_POSITIVE)
@pytest.mark.parametrize("value", [0.0, -1.0, math.nan, math.inf])
def test_rejects_non_positive_mass_and_stiffness(name: str, value: float) -> None:
    with pytest.raises(ParameterError, match=rf"{name} = .* must be > 0") as info:
        QuarterVehicleParams(**{name: value})
    assert isinstance(info.value, ValueError) and info.value.name == name


@pytest.mark.parametrize("name", FIELDS_NON_NEGATIVE)
@pytest.mark.parametrize("value", [-1e-9, -5.0, math.nan])
def test_rejects_negative_damping_and_ground_stiffness(name: str, value: float) -> None:
    with pytest.raises(ParameterError, match=rf"{name} = .* must be >= 0"):
        QuarterVehicleParams(**{name: value})


@pytest.mark.parametrize("value", ["400e3", None, True])
def test_rejects_non_numbers(value: object) -> None:
    with pytest.raises(ParameterError, match="k_tire_N_per_m = .* real number"):
        QuarterVehicleParams(k_tire_N_per_m=value)  # type: ignore[arg-type]


def test_zero_damping_and_ground_are_allowed() -> None:
    p = QuarterVehicleParams(c_suspension_Ns_per_m=0.0, k_ground_N_per_m=0.0, c_ground_Ns_per_m=0.0)
    assert p.c_suspension_Ns_per_m == 0.0


@pytest.mark.parametrize("dt_s", [0.0, -1e-3, math.nan, math.inf])
def test_step_rejects_bad_step_size(dt_s: float) -> None:
    with pytest.raises(ParameterError, match="dt_s = .* s is not allowed: must be > 0"):
        QuarterVehicle().step(np.zeros(4), np.zeros(3), dt_s)


def test_step_rejects_bad_vectors() -> None:
    vehicle = QuarterVehicle()
    with pytest.raises(ParameterError, match="x = .* vector of 4"):
        vehicle.step(np.zeros(3), np.zeros(3), 1e-3)
    with pytest.raises(ParameterError, match="u = .* vector of 3"):
        vehicle.step(np.zeros(4), np.zeros(2), 1e-3)
    with pytest.raises(ParameterError, match="u = .* finite"):
        vehicle.step(np.zeros(4), [0.0, math.nan, 0.0], 1e-3)
    with pytest.raises(ParameterError, match="params = .* QuarterVehicleParams"):
        QuarterVehicle({"m_tire_kg": 30.0})  # type: ignore[arg-type]
