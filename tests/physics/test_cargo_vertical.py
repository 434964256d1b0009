"""Tests of the cargo's vertical model (paper Eq. 13 row 3) with the EQUIVALENT and ROPES securing."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from cargo_cosim.physics.cargo_vertical import (
    CargoVertical,
    CargoVerticalParams,
    PlatformMotion,
    StiffnessModel,
    securing_force_on_cargo_N,
)
from cargo_cosim.physics.errors import ParameterError
from cargo_cosim.physics.ropes import RopeParams, vertical_stiffness_N_per_m
from cargo_cosim.physics.securing_geometry import DegenerateRopeError, SecuringGeometry, default_geometry

EQUIVALENT = CargoVerticalParams(stiffness_model=StiffnessModel.EQUIVALENT)
ROPES = CargoVerticalParams(stiffness_model=StiffnessModel.ROPES)
K_ZZ = vertical_stiffness_N_per_m(default_geometry(), RopeParams())


def _damped_free_response(m, k, c, y0, v0, t):
    """Closed form of m y'' + c y' + k y = 0 (underdamped)."""
    wn = math.sqrt(k / m)
    zeta = c / (2.0 * math.sqrt(k * m))
    wd = wn * math.sqrt(1.0 - zeta**2)
    a, b = y0, (v0 + zeta * wn * y0) / wd
    e = math.exp(-zeta * wn * t)
    cos, sin = math.cos(wd * t), math.sin(wd * t)
    y = e * (a * cos + b * sin)
    v = e * (-zeta * wn * (a * cos + b * sin) + wd * (b * cos - a * sin))
    return y, v


def test_equivalent_step_is_exact_with_held_inputs():
    # Held z_p, v_p: m z'' = -k (z - z_p) - c (v - v_p) has rest point z* = z_p + c v_p / k; closed form about it.
    cargo = CargoVertical(CargoVerticalParams(platform_motion=PlatformMotion.HELD))
    m, k, c = 3000.0, 8e4, 1.2e3
    zp, vp = 2e-3, 0.05
    z_star = zp + c * vp / k
    x0 = np.array([1e-3, -0.01])
    t = 0.3
    y, v = _damped_free_response(m, k, c, x0[0] - z_star, x0[1], t)
    one_step = cargo.step(x0, zp, vp, t)
    np.testing.assert_allclose(one_step, [z_star + y, v], rtol=1e-10, atol=1e-15)
    x = x0
    for _ in range(300):
        x = cargo.step(x, zp, vp, 1e-3)
    np.testing.assert_allclose(x, one_step, rtol=1e-10, atol=1e-15)


@pytest.mark.parametrize("stiffness", [StiffnessModel.EQUIVALENT, StiffnessModel.ROPES], ids=["k3", "ropes"])
def test_extrapolated_platform_motion_is_exact_and_step_independent(stiffness):
    # EXTRAPOLATED: z_p(t) = z_p0 + v_p t. In y = z - z_p(t) the equation is m y'' = F(y, y') (z_p'' = 0), so for
    # the linear securing y is the free damped response (closed form) and z = z_p(t) + y. One 0.3 s step must equal
    # 300 steps of 1 ms fed with the platform's own z_p(t_k) (EQUIVALENT: exact, 1e-10; ROPES: RK4, 1e-9).
    assert CargoVerticalParams().platform_motion is PlatformMotion.HELD  # the default: FMI input semantics
    params = CargoVerticalParams(stiffness_model=stiffness, platform_motion=PlatformMotion.EXTRAPOLATED)
    cargo = CargoVertical(params)
    zp0, vp = 2e-3, 0.05
    x0 = np.array([1e-3, -0.01])
    t = 0.3
    one_step = cargo.step(x0, zp0, vp, t)
    x = x0
    for k in range(300):
        x = cargo.step(x, zp0 + vp * k * 1e-3, vp, 1e-3)
    np.testing.assert_allclose(x, one_step, rtol=1e-9, atol=1e-14)
    if stiffness is StiffnessModel.EQUIVALENT:
        y, v = _damped_free_response(3000.0, 8e4, 1.2e3, x0[0] - zp0, x0[1] - vp, t)
        np.testing.assert_allclose(one_step, [zp0 + vp * t + y, vp + v], rtol=1e-10, atol=1e-15)


def test_platform_motion_is_validated():
    with pytest.raises(ParameterError, match="platform_motion"):
        CargoVerticalParams(platform_motion=7)


def test_ropes_small_signal_equals_linear_model_with_k_zz():
    # For |z_rel| << L the rope force is -K_zz z_rel - c3 v_rel (linearisation); nonlinearity ~ z/L = 1e-6.
    linear = CargoVertical(CargoVerticalParams(stiffness_model=StiffnessModel.EQUIVALENT, k_securing_N_per_m=K_ZZ))
    ropes = CargoVertical(ROPES)
    x_lin = x_rope = np.array([1e-6, 0.0])
    for _ in range(200):
        x_lin = linear.step(x_lin, 0.0, 0.0, 1e-3)
        x_rope = ropes.step(x_rope, 0.0, 0.0, 1e-3)
    np.testing.assert_allclose(x_rope, x_lin, rtol=0, atol=1e-4 * np.abs(x_lin).max())


@pytest.mark.parametrize("max_substep_s, atol_m", [(1e-4, 1e-12), (5e-4, 1e-10)], ids=["0.1ms", "0.5ms-default"])
def test_ropes_step_does_not_depend_on_callers_step(max_substep_s, atol_m):
    # Fixed internal RK4 substeps <= max_substep_s: 0.2 s in steps of 0.1 ms, 1 ms or 2.5 ms agree to the RK4 error.
    # Its bound: local error ~ (omega h)^5 / 120 relative at omega = 39.5 rad/s (6.3 Hz), i.e. 1.6e-14 for h = 0.1 ms
    # and 2.7e-11 for h = 0.5 ms, times 2000 / 400 substeps and the 5 mm amplitude: ~2e-13 m and ~5e-11 m.
    ropes = CargoVertical(dataclasses.replace(ROPES, max_substep_s=max_substep_s))
    results = []
    for dt, n in [(1e-4, 2000), (1e-3, 200), (2.5e-3, 80)]:
        x = np.array([5e-3, 0.0])  # 5 mm: well into the nonlinear range (tensions change by ~5 kN)
        for _ in range(n):
            x = ropes.step(x, 1e-3, 0.0, dt)
        results.append(x)
    per_step = round(1e-3 / max_substep_s)
    assert ropes.substeps(2.5e-3) == 2.5 * per_step and ropes.substeps(1e-3) == per_step
    assert ropes.substeps(5e-5) == 1
    for x in results[1:]:
        np.testing.assert_allclose(x, results[0], rtol=1e-9, atol=atol_m)


def test_ropes_default_substep_is_0_5_ms():
    assert CargoVerticalParams().max_substep_s == 5e-4


def test_ropes_force_slope_is_minus_k_zz():
    # d F / d z_rel at the static pose = -K_zz (ropes.vertical_stiffness_N_per_m, elastic + geometric).
    h = 1e-7
    slope = (securing_force_on_cargo_N(ROPES, h, 0.0) - securing_force_on_cargo_N(ROPES, -h, 0.0)) / (2 * h)
    assert slope == pytest.approx(-K_ZZ, rel=1e-6)
    assert securing_force_on_cargo_N(ROPES, 0.0, 0.0) == 0.0  # perturbation about the static pose
    assert securing_force_on_cargo_N(ROPES, 0.0, 0.1) == pytest.approx(-1.2e3 * 0.1, rel=1e-12)
    assert securing_force_on_cargo_N(EQUIVALENT, 1e-3, 0.1) == pytest.approx(-(80.0 + 120.0), rel=1e-12)


def test_outputs_at_the_static_pose():
    out = CargoVertical(ROPES).outputs(np.array([0.0, 0.2]), 0.0, 0.0)
    np.testing.assert_allclose(out.tensions_N, RopeParams().pretension_N, rtol=1e-12)  # Eq. 10 at the nominal pose
    table1_mm = [916.254, 826.480, 916.254, 916.254, 826.480, 916.254]
    np.testing.assert_allclose(out.lengths_m * 1e3, table1_mm, rtol=0, atol=1e-3)  # Table 1
    assert out.kinetic_energy_J == pytest.approx(0.5 * 3000.0 * 0.2**2, rel=1e-12)  # Eq. 27 cargo term
    assert out.force_on_platform_N == pytest.approx(1.2e3 * 0.2, rel=1e-12)  # reaction of -c3 v_rel
    assert not out.slack and not out.overload
    assert out.max_tension_ratio == pytest.approx(22314.6 / 24500.0, rel=1e-9)


def test_slack_and_overload_flags():
    cargo = CargoVertical(ROPES)
    # 20 mm down: rope 2 shortens by u_z * 20 mm = 14.4 mm > its 1.5 % pretension stretch (12.4 mm) -> slack;
    # corner ropes shorten by 13.0 mm < 13.7 mm and stay taut.
    down = cargo.outputs(np.array([-0.02, 0.0]), 0.0, 0.0)
    assert down.slack and not down.overload
    assert down.tensions_N[1] == 0.0 and down.tensions_N[4] == 0.0 and np.all(down.tensions_N[[0, 2, 3, 5]] > 0)
    # 2 mm up: rope 2 gains EA/L u_z * 2 mm = 2.59 kN -> 24.9 kN > S_p = 24.5 kN
    up = cargo.outputs(np.array([0.002, 0.0]), 0.0, 0.0)
    assert up.overload and not up.slack and up.max_tension_ratio > 1.0
    # the same flags for the EQUIVALENT model: tensions always come from the rope kinematics
    assert CargoVertical(EQUIVALENT).outputs(np.array([0.002, 0.0]), 0.0, 0.0).overload
    # force on the platform is the reaction of the force on the cargo
    assert down.force_on_platform_N == pytest.approx(-securing_force_on_cargo_N(ROPES, -0.02, 0.0), rel=1e-12)


@pytest.mark.parametrize(
    "kwargs, name",
    [
        (dict(m_cargo_kg=0.0), "m_cargo_kg"),
        (dict(m_cargo_kg=-3000.0), "m_cargo_kg"),
        (dict(k_securing_N_per_m=0.0), "k_securing_N_per_m"),
        (dict(c_securing_Ns_per_m=-1.0), "c_securing_Ns_per_m"),
        (dict(stiffness_model=2), "stiffness_model"),
        (dict(max_substep_s=0.0), "max_substep_s"),
    ],
    ids=["zero mass", "negative mass", "zero stiffness", "negative damping", "unknown model", "zero substep"],
)
def test_bad_parameters_are_rejected(kwargs, name):
    with pytest.raises(ParameterError, match=name):
        CargoVerticalParams(**kwargs)


def test_integer_stiffness_model_is_accepted():
    # FMU parameters arrive as integers
    assert CargoVerticalParams(stiffness_model=1).stiffness_model is StiffnessModel.ROPES


def test_bad_step_inputs_are_rejected():
    cargo = CargoVertical(EQUIVALENT)
    with pytest.raises(ParameterError, match="dt_s"):
        cargo.step(np.zeros(2), 0.0, 0.0, 0.0)
    with pytest.raises(ParameterError, match="z_platform_m"):
        cargo.step(np.zeros(2), float("nan"), 0.0, 1e-3)
    with pytest.raises(ParameterError, match="x"):
        cargo.step(np.zeros(3), 0.0, 0.0, 1e-3)


def test_pose_that_makes_a_rope_zero_names_rope_and_pose():
    # Without gaps the ropes are vertical; lowering the cargo by its height puts b_1 onto B_1.
    no_gaps = SecuringGeometry(3.4, 0.95, 0.595, 0.0, 0.0)
    params = CargoVerticalParams(stiffness_model=StiffnessModel.ROPES, geometry=no_gaps)
    with pytest.raises(DegenerateRopeError, match=r"rope 1 at pose \(x_m=0, y_m=0, z_m=0,"):
        securing_force_on_cargo_N(params, -0.595, 0.0)
