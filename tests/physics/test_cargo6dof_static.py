"""6-DOF cargo (issue 7): parameters, state layout, static equilibrium and stiffness against the physics core."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cargo_cosim.physics import cargo6dof_analysis as an
from cargo_cosim.physics.cargo6dof_body import (
    euler_from_rotation,
    integrate_quaternion,
    quaternion_from_euler,
    rotation_from_quaternion,
)
from cargo_cosim.physics.cargo6dof_model import Cargo6Dof
from cargo_cosim.physics.cargo6dof_params import (
    INPUT_NAMES,
    N_STATE,
    STATE_NAMES,
    Cargo6DofParams,
    PlatformVertical,
    box_inertia_kg_m2,
    make_inputs,
    state_names,
    state_size,
)
from cargo_cosim.physics.errors import ParameterError
from cargo_cosim.physics.ropes import rope_tensions_N, rope_wrench_on_cargo, spatial_stiffness_matrix
from cargo_cosim.physics.securing_geometry import homogeneous_transform, rotation_matrix


@pytest.fixture(scope="module")
def cargo() -> Cargo6Dof:
    return Cargo6Dof(Cargo6DofParams())


@pytest.fixture(scope="module")
def ropes_only() -> Cargo6Dof:
    return Cargo6Dof(Cargo6DofParams(contact_enabled=False, g_m_per_s2=0.0))


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("m_cargo_kg", 0.0),
        ("contact_stiffness_N_per_m", -1.0),
        ("friction_coefficient", -0.1),
        ("stick_stiffness_N_per_m", 0.0),
        ("stick_damping_ratio", -0.5),
        ("contact_points_x", 1),
        ("contact_points_y", 2.5),
        ("max_substep_s", float("nan")),
        ("inertia_kg_m2", (1.0, 1.0, 5.0)),
        ("platform_vertical", 7),
    ],
    ids=lambda v: str(v),
)
def test_bad_parameters_raise_naming_the_parameter(field: str, value: object) -> None:
    with pytest.raises(ParameterError, match=field):
        Cargo6DofParams(**{field: value})


def test_state_and_input_layout_and_bad_vectors(cargo: Cargo6Dof) -> None:
    assert len(STATE_NAMES) == N_STATE == 15
    # 15 rigid-body floats + per contact point 2 anchor coordinates and 1 contact state
    assert state_size(4) == len(state_names(4)) == cargo.n_state == 27
    assert state_names(4)[15:17] == ("anchor_x_1", "anchor_y_1") and state_names(4)[-1] == "contact_state_4"
    assert INPUT_NAMES[:3] == ("z_platform", "v_platform", "a_platform")
    x = cargo.initial_state()
    # at rest the stick springs are relaxed (anchors at the corners) and every corner sticks
    assert cargo.anchors_m(x) == pytest.approx(cargo.evaluate(x, make_inputs()).contact_positions_m[:, :2], abs=0)
    assert list(cargo.contact_states(x)) == [1.0] * 4
    with pytest.raises(ParameterError, match="shape"):
        cargo.step(x[:-1], make_inputs(), 1e-3)
    bad = make_inputs()
    bad[3] = float("inf")
    with pytest.raises(ParameterError, match="a_longitudinal"):
        cargo.step(x, bad, 1e-3)
    with pytest.raises(ParameterError, match="dt_s"):
        cargo.step(x, make_inputs(), 0.0)


def test_homogeneous_box_inertia_and_override() -> None:
    # I = m/12 (d^2 + h^2, l^2 + h^2, l^2 + d^2) for the default 3.4 x 0.95 x 0.595 m, 3 t box
    ix, iy, iz = box_inertia_kg_m2(3000.0, 3.4, 0.95, 0.595)
    assert (ix, iy, iz) == pytest.approx((314.131, 2978.506, 3115.625), abs=1e-3)
    p = Cargo6DofParams(inertia_kg_m2=(400.0, 3000.0, 3200.0))
    assert np.array_equal(p.principal_inertia_kg_m2, [400.0, 3000.0, 3200.0])


def test_quaternion_kinematics_match_the_geometry_convention() -> None:
    # R(q) for the Z-Y'-X'' angles equals securing_geometry.rotation_matrix (Eq. 2), and round-trips
    q = quaternion_from_euler(0.1, -0.2, 0.3)
    assert np.allclose(rotation_from_quaternion(q), rotation_matrix(0.1, -0.2, 0.3), atol=1e-15)
    assert euler_from_rotation(rotation_from_quaternion(q)) == pytest.approx((0.1, -0.2, 0.3), abs=1e-14)
    # a body-frame rate held for 1 s about z turns yaw by exactly that angle (exact exponential update)
    q1 = integrate_quaternion(np.array([1.0, 0.0, 0.0, 0.0]), np.array([0.0, 0.0, 0.7]), 1.0)
    assert euler_from_rotation(rotation_from_quaternion(q1))[2] == pytest.approx(0.7, abs=1e-14)


@pytest.mark.slow
@pytest.mark.parametrize("grid", [(2, 2), (3, 4)], ids=["corners", "grid3x4"])
def test_static_equilibrium_equals_the_analytic_force_balance(grid: tuple[int, int]) -> None:
    """Gravity + pretension: the deck carries m g + sum T_i u_iz, shared equally by the contact points (symmetry:
    the face sinks uniformly, so the total stiffness k, not the grid, sets the penetration).

    Analytic: the face sinks by delta where k delta = m g + sum_i T_i(delta) u_iz(delta), with the ropes of
    securing_geometry/ropes at the nominal pose lowered by delta (solved here by fixed-point iteration). Tolerance
    1e-6 relative on forces (Newton residual 1e-6 N on ~1e5 N) and 1e-12 m on lengths.
    """
    cargo = Cargo6Dof(Cargo6DofParams(contact_points_x=grid[0], contact_points_y=grid[1]))
    n_points = grid[0] * grid[1]
    p = cargo.params
    geometry, rope = p.geometry, p.rope
    weight = p.m_cargo_kg * p.g_m_per_s2
    delta = 0.0
    for _ in range(50):
        t = homogeneous_transform(0.0, 0.0, geometry.cargo_height_m - delta, 0.0, 0.0, 0.0)
        wrench = rope_wrench_on_cargo(geometry, t, rope)
        delta = (weight - wrench[2]) / p.contact_stiffness_N_per_m
    lengths = np.linalg.norm(
        geometry.anchors_cargo_m + t[:3, 3] - geometry.anchors_platform_m, axis=1
    )
    tensions = rope_tensions_N(lengths, np.linalg.norm(
        geometry.anchors_cargo_m + geometry.nominal_position_m - geometry.anchors_platform_m, axis=1), rope)
    normal_total = weight - wrench[2]

    x = cargo.initial_state()
    out = cargo.outputs(x, make_inputs())
    assert out.normal_force_total_N == pytest.approx(normal_total, rel=1e-9)
    assert out.contact_normal_N == pytest.approx(np.full(n_points, normal_total / n_points), rel=1e-9)
    assert out.rope_lengths_m == pytest.approx(lengths, abs=1e-12)
    assert out.rope_tensions_N == pytest.approx(tensions, rel=1e-9)
    assert out.displacement_m == pytest.approx([0.0, 0.0, -delta], abs=1e-12)
    assert (out.roll_rad, out.pitch_rad, out.yaw_rad) == pytest.approx((0.0, 0.0, 0.0), abs=1e-12)
    # Numbers: 119.15 kN on the deck = 29.43 kN weight + 89.72 kN rope pull; 0.079 mm < 0.1 mm penetration
    assert normal_total == pytest.approx(119.15e3, rel=1e-4)
    assert delta == pytest.approx(7.943e-5, rel=1e-3) and delta < 1e-4
    # the platform carries exactly the weight (ropes pull it up, contact pushes it down)
    assert out.force_on_platform_N == pytest.approx([0.0, 0.0, -weight], abs=1e-6)
    assert out.force_on_platform_dynamic_N == pytest.approx(0.0, abs=1e-6)
    assert not (out.sliding or out.tipping or out.lift_off or out.slack or out.overload)
    # at rest it stays at rest (to round-off): 0.1 s
    x1 = cargo.step(x, make_inputs(), 0.1)
    assert np.max(np.abs(x1[:3] - x[:3])) < 1e-12
    # and the dynamics settle there from the nominal pose (bottom face at deck height, contact unloaded): the bounce
    # mode (113 Hz, zeta = 0.1) decays by exp(-0.1 * 2 pi 113 * 0.3 s) = 6e-10 in 0.3 s
    settled = cargo.outputs(cargo.step(cargo.nominal_state(), make_inputs(), 0.3), make_inputs())
    assert settled.normal_force_total_N == pytest.approx(normal_total, rel=1e-6)
    assert settled.displacement_m[2] == pytest.approx(-delta, abs=1e-12)


def test_rope_forces_equal_the_physics_core(ropes_only: Cargo6Dof) -> None:
    """The inlined tension law and the rope wrench equal ropes.rope_tensions_N / rope_wrench_on_cargo (round-off)."""
    geometry, rope = ropes_only.params.geometry, ropes_only.params.rope
    for pose in [(0.0, 0.0, 0.595, 0.0, 0.0, 0.0), (0.003, -0.002, 0.59, 0.004, -0.003, 0.01), (0, 0, 0.58, 0, 0, 0)]:
        t = homogeneous_transform(*pose)
        x = an.state_from_origin_pose(ropes_only, t[:3, 3], quaternion_from_euler(*pose[3:]))
        ours = an.wrench_about_origin(ropes_only, x, ropes=True, others=False)
        core = rope_wrench_on_cargo(geometry, t, rope)
        assert ours == pytest.approx(core, abs=1e-7 * np.max(np.abs(core)))
        ev = ropes_only.evaluate(x, make_inputs())
        rest = ropes_only.model.rest_lengths_m
        assert ev.rope_tensions_N == pytest.approx(rope_tensions_N(ev.rope_lengths_m, rest, rope), rel=1e-12)
    # the 15 mm lowering of the last pose slackens nothing yet; 25 mm down does (tension-only, 1.5 % pretension)
    x = an.state_from_origin_pose(ropes_only, np.array([0.0, 0.0, 0.570]), np.array([1.0, 0, 0, 0]))
    assert ropes_only.outputs(x, make_inputs()).slack


@pytest.mark.parametrize(
    "pose",
    [(0.0, 0.0, 0.595, 0.0, 0.0, 0.0), (0.004, -0.003, 0.592, 0.003, 0.002, -0.004)],
    ids=["nominal", "displaced"],
)
def test_rope_stiffness_equals_the_spatial_stiffness_of_the_core(ropes_only: Cargo6Dof, pose: tuple) -> None:
    """Finite-difference Jacobian of our rope wrench about O' = ropes.spatial_stiffness_matrix (elastic + geometric).

    Central differences with a 1e-7 m / rad step: truncation ~ K'' h^2 ~ 1e-8 relative, round-off ~ 1e-16 * 1e5 N /
    1e-7 = 1e-4 N/m on entries of ~1e6: tolerance 1e-6 of the largest entry. Displaced pose: the non-symmetric
    geometric terms away from equilibrium must match too.
    """
    t = homogeneous_transform(*pose)
    x = an.state_from_origin_pose(ropes_only, t[:3, 3], quaternion_from_euler(*pose[3:]))
    k_fd = an.stiffness_fd(ropes_only, x, ropes=True, others=False)
    k_core = spatial_stiffness_matrix(ropes_only.params.geometry, t, ropes_only.params.rope)
    assert np.max(np.abs(k_fd - k_core)) < 1e-6 * np.max(np.abs(k_core))
    if pose[2] == 0.595:
        # K_zz = 4.687e6 N/m (ropes.vertical_stiffness_N_per_m: elastic 4.605e6 + geometric 8.2e4)
        assert k_fd[2, 2] == pytest.approx(4.687e6, rel=1e-3)


def test_total_stiffness_at_equilibrium_is_symmetric_and_matches_fd(cargo: Cargo6Dof) -> None:
    """Ropes (core) + analytic contact and gravity terms = FD of the whole static wrench; symmetric at equilibrium.

    Contact springs of 1e9 N/m per corner need a 1e-8 step (still within the linear, all-loaded range); tolerance
    1e-6 of the largest entry (FD round-off ~ 1e-16 * 1e5 / 1e-8 = 1e-3 N/m of ~1e10).
    """
    x = cargo.initial_state()
    k = an.rope_stiffness(cargo, x) + an.contact_and_gravity_stiffness(cargo, x)
    k_fd = an.stiffness_fd(cargo, x, step_m=1e-8)
    scale = np.max(np.abs(k))
    assert np.max(np.abs(k - k_fd)) < 1e-6 * scale
    assert np.max(np.abs(k - k.T)) < 1e-9 * scale


def test_step_is_independent_of_the_communication_step_and_state_is_complete(cargo: Cargo6Dof) -> None:
    """Same internal grid (0.1 ms) whatever the caller's step: 10 x 1 ms == 1 x 10 ms up to the input hold.

    With constant inputs the results agree to round-off (1e-12 m); restarting from a copied state (FMI
    get/set state) reproduces the run bit for bit.
    """
    u = make_inputs(a_longitudinal_m_per_s2=-3.0, a_lateral_m_per_s2=2.0, a_platform_m_per_s2=1.0)
    x0 = cargo.initial_state()
    x_fine = x0.copy()
    for _ in range(10):
        x_fine = cargo.step(x_fine, u, 1e-3)
    x_coarse = cargo.step(x0, u, 1e-2)
    assert np.max(np.abs(x_fine[:13] - x_coarse[:13])) < 1e-12
    assert np.max(np.abs(cargo.anchors_m(x_fine) - cargo.anchors_m(x_coarse))) < 1e-12
    saved = x_fine.copy()
    a = cargo.step(x_fine, u, 5e-3)
    b = cargo.step(saved.copy(), u, 5e-3)
    assert np.array_equal(a, b)
    assert cargo.substeps(1e-3) == 10 and cargo.substeps(1e-4) == 1 and cargo.substeps(1.5e-4) == 2


def test_velocity_difference_mode_applies_the_platform_velocity_change() -> None:
    """VELOCITY_DIFFERENCE: a = (v_platform - v_platform_prev) / dt over the step, so a platform velocity step of
    1 mm/s applied over one 1 ms step acts like a_platform = 1 m/s^2 for that step (identical states, round-off)."""
    p = Cargo6DofParams(platform_vertical=PlatformVertical.VELOCITY_DIFFERENCE)
    c_vd, c_acc = Cargo6Dof(p), Cargo6Dof(Cargo6DofParams())
    x0 = c_vd.initial_state()
    x_vd = c_vd.step(x0, make_inputs(v_platform_m_per_s=1e-3), 1e-3)
    x_acc = c_acc.step(x0, make_inputs(v_platform_m_per_s=1e-3, a_platform_m_per_s2=1.0), 1e-3)
    assert np.max(np.abs(x_vd - x_acc)) < 1e-15
    assert x_vd[14] == 1e-3
    assert c_vd.vertical_acceleration_m_per_s2(x_vd, make_inputs(v_platform_m_per_s=1e-3), 1e-3) == 0.0


def test_platform_tilt_tilts_gravity() -> None:
    """Platform pitched nose-down by theta: g_P = R_P^T (0, 0, -g) = g (sin theta, 0, -cos theta) (+X downhill)."""
    from cargo_cosim.physics.cargo6dof_forces import body_load_N

    c = Cargo6Dof(Cargo6DofParams())
    load = body_load_N(c.model, make_inputs(pitch_platform_rad=0.1), 0.0)
    g = c.params.g_m_per_s2 * c.params.m_cargo_kg
    assert load == pytest.approx([g * math.sin(0.1), 0.0, -g * math.cos(0.1)], rel=1e-14)
    load = body_load_N(c.model, make_inputs(a_longitudinal_m_per_s2=-2.0, roll_platform_rad=0.05), 0.0)
    assert load == pytest.approx([6000.0, -g * math.sin(0.05), -g * math.cos(0.05)], rel=1e-14)


@pytest.mark.slow
def test_whole_cargo_lifts_off_when_the_platform_drops_faster_than_the_rope_pull_holds_it() -> None:
    """The deck pushes only (unilateral): with the platform accelerating down at 60 m/s^2 > g + sum T u_z / m =
    39.7 m/s^2, the ropes alone hold the cargo and it leaves the deck: all normal forces 0, lift_off set, tipping
    not (no corner bears load); it comes back and settles when the input is removed (ropes pull it down)."""
    cargo = Cargo6Dof(Cargo6DofParams())
    x = cargo.initial_state()
    down = make_inputs(a_platform_m_per_s2=-60.0)
    x = cargo.step(x, down, 0.02)
    out = cargo.outputs(x, down)
    assert np.all(out.contact_normal_N == 0.0) and out.lift_off and not out.tipping
    # relative rise of the centre of mass: the net upward 60 - 39.7 m/s^2 acting on the rope stiffness K_zz
    # (6.3 Hz mode) gives at most 2 x 20.3 * 3000 / 4.69e6 = 26 mm; after 20 ms it is ~ a t^2 / 2 = 4 mm
    assert 1e-3 < out.max_corner_lift_m < 26e-3
    x = cargo.step(x, make_inputs(), 0.5)
    back = cargo.outputs(x, make_inputs())
    assert back.normal_force_total_N > 0.0 and not back.lift_off


@pytest.mark.slow
def test_reaction_on_the_platform_balances_the_load_in_quasi_static_cornering() -> None:
    """Newton's third law + equilibrium: once the cargo is at rest relative to the platform under a constant
    lateral acceleration (a_y = 3 m/s^2, friction holds: utilisation 0.25), ropes and deck load the platform with
    exactly the cargo's load m (g_P - a_P) at its centre of mass: force and moment about O (tolerance 1e-4 of m g:
    the residual is the cargo's creep acceleration, ~1e-6 m/s^2)."""
    cargo = Cargo6Dof(Cargo6DofParams())
    u = make_inputs(a_lateral_m_per_s2=3.0)
    x = cargo.step(cargo.initial_state(), u, 0.3)
    out = cargo.outputs(x, u)
    from cargo_cosim.physics.cargo6dof_forces import body_load_N

    load = body_load_N(cargo.model, u, 0.0)
    weight = cargo.params.m_cargo_kg * cargo.params.g_m_per_s2
    assert out.force_on_platform_N == pytest.approx(load, abs=1e-4 * weight)
    assert out.moment_on_platform_Nm == pytest.approx(np.cross(x[:3], load), abs=1e-4 * weight)
    # the overturning moment about X: m a_y z_c = 3000 * 3 * 0.2975 = 2677 N m (the cargo leans on its -y edge)
    assert out.moment_on_platform_Nm[0] == pytest.approx(3000.0 * 3.0 * x[2], rel=1e-3)
    assert not out.sliding and out.contact_normal_N[0] > out.contact_normal_N[1]
