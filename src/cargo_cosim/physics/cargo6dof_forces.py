"""Forces on the 6-DOF cargo: six tension-only ropes, deck contact with friction, gravity and inertial force.

Generalized velocity ``nu = [v_c; omega]`` (centre-of-mass velocity, platform components; angular velocity, cargo
components), constant mass matrix ``M = diag(m, m, m, I_1, I_2, I_3)``. Equations of motion in the platform
frame (see ``cargo6dof_params`` for the inertial force)::

    m dv_c/dt        = sum_i f_i + sum_j F_j + m (g_P - a_P)
    I domega/dt      = sum_i s_i x (R^T f_i) + sum_j s_j x (R^T F_j) - omega x (I omega)

Ropes (Eq. 5-7 recomputed from the pose at every evaluation; anchors ``b_i`` of ``securing_geometry`` at
``s_i = b_i + (0, 0, h/2)`` from the centre of mass)::

    l_i = c + R s_i - B_i,  L_i = |l_i|,  u_i = l_i / L_i,  dL_i/dt = u_i . (v_c + R (omega x s_i))
    T_i = max(0, T_0 + EA/L_i0 (L_i - L_i0) + c_rope dL_i/dt)         (ropes.rope_tensions_N)
    f_i = -T_i u_i  on the cargo at b_i,  +T_i u_i on the platform at B_i

Contact forces ``F_j`` at the bottom-face points: ``cargo6dof_contact`` (normal penalty force; friction from the
stick anchors ``a_j`` of the flat state, after their return map when ``map_anchors`` is set).

:func:`evaluate` also returns ``D = dQ/dnu`` (rope and contact damping, friction), which the integrator uses to
take the velocity-dependent forces implicitly.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from .cargo6dof_body import rotation_from_quaternion
from .cargo6dof_contact import (
    SCALAR_POINTS,
    STICK,
    ContactLaw,
    bottom_corners_m,
    bottom_face_points_m,
    friction_forces,
    friction_point,
    normal_forces,
    return_map,
    return_map_point,
)
from .cargo6dof_params import I_A_X, I_A_Y, I_PITCH, I_ROLL, Cargo6DofParams
from .ropes import nominal_rest_lengths_m
from .securing_geometry import MIN_ROPE_LENGTH_M, DegenerateRopeError


@dataclass(frozen=True)
class ForceModel:
    """Constants of the force evaluation, precomputed once per parameter set (see :func:`force_model`)."""

    params: Cargo6DofParams
    mass_kg: float
    inertia_kg_m2: np.ndarray  # (3,) principal moments about the centre of mass
    com_in_cargo_frame_m: np.ndarray  # (3,) centre of mass in O' = (0, 0, -h/2)
    rope_points_m: np.ndarray  # (6, 3) s_i, rope anchors on the cargo relative to the centre of mass
    rope_anchors_platform_m: np.ndarray  # (6, 3) B_i
    rest_lengths_m: np.ndarray  # (6,) L_i0
    axial_stiffness_N_per_m: np.ndarray  # (6,) EA / L_i0
    contact_points_m: np.ndarray  # (n, 3) s_j, contact points relative to the centre of mass
    corners_m: np.ndarray  # (4, 3) bottom corners relative to the centre of mass
    corner_indices: np.ndarray  # (4,) the corners' indices in the contact grid (order of corners_m)
    contact_law: ContactLaw | None  # None: contact disabled
    all_points_m: np.ndarray  # (6 + n, 3) rope then contact points, for one rotation per evaluation
    contact_rows_template: np.ndarray  # (3 n, 6) point-velocity rows with the x, y, z unit-vector parts filled


def force_model(params: Cargo6DofParams) -> ForceModel:
    """Precompute the anchors, rest lengths and contact constants of ``params``."""
    g = params.geometry
    com = np.array([0.0, 0.0, -0.5 * g.cargo_height_m])
    points = bottom_face_points_m(
        g.cargo_length_m, g.cargo_width_m, g.cargo_height_m, params.contact_points_x, params.contact_points_y
    )
    rest = nominal_rest_lengths_m(g)
    law = None
    if params.contact_enabled:
        n = points.shape[0]
        law = ContactLaw(
            k_point_N_per_m=params.contact_stiffness_N_per_m / n,
            c_point_Ns_per_m=params.contact_damping_Ns_per_m / n,
            mu=params.friction_coefficient,
            k_stick_point_N_per_m=params.stick_stiffness_N_per_m / n,
            c_stick_point_Ns_per_m=params.stick_damping_Ns_per_m / n,
        )
    return ForceModel(
        params=params,
        mass_kg=params.m_cargo_kg,
        inertia_kg_m2=params.principal_inertia_kg_m2,
        com_in_cargo_frame_m=com,
        rope_points_m=g.anchors_cargo_m - com,
        rope_anchors_platform_m=g.anchors_platform_m,
        rest_lengths_m=rest,
        axial_stiffness_N_per_m=params.rope.EA_N / rest,
        contact_points_m=points,
        corners_m=bottom_corners_m(g.cargo_length_m, g.cargo_width_m, g.cargo_height_m),
        corner_indices=corner_indices(params.contact_points_x, params.contact_points_y),
        contact_law=law,
        all_points_m=np.vstack([g.anchors_cargo_m - com, points]),
        contact_rows_template=np.tile(np.hstack([np.eye(3), np.zeros((3, 3))]), (points.shape[0], 1)),
    )


def corner_indices(n_x: int, n_y: int) -> np.ndarray:
    """Indices (4,) of the bottom corners (order of ``bottom_corners_m``) in the ``n_x x n_y`` contact grid."""
    return np.array([(n_x - 1) * n_y + n_y - 1, n_y - 1, 0, (n_x - 1) * n_y])


def body_load_N(model: ForceModel, inputs: np.ndarray, a_vertical_m_per_s2: float) -> np.ndarray:
    """Gravity plus inertial force ``m (g_P - a_P)`` (3,), platform frame, N.

    ``g_P = R_P^T (0, 0, -g)``, ``R_P = Ry(pitch) Rx(roll)``; ``a_P = (a_longitudinal, a_lateral, a_vertical)``.
    """
    g = model.params.g_m_per_s2
    pitch, roll = float(inputs[I_PITCH]), float(inputs[I_ROLL])
    # third row of R_P = Ry(pitch) Rx(roll), i.e. R_P^T e_z, times -g
    g_p = -g * np.array([-math.sin(pitch), math.cos(pitch) * math.sin(roll), math.cos(pitch) * math.cos(roll)])
    a_p = np.array([float(inputs[I_A_X]), float(inputs[I_A_Y]), float(a_vertical_m_per_s2)])
    return model.mass_kg * (g_p - a_p)


@dataclass(frozen=True)
class Evaluation:
    """Everything one force evaluation produces (platform frame unless stated)."""

    q_generalized: np.ndarray  # (6,) [force on the centre of mass; moment about it, cargo frame] incl. gyroscopic
    d_generalized: np.ndarray  # (6, 6) dQ/dnu of the velocity-dependent forces
    rotation: np.ndarray  # (3, 3) R
    rope_lengths_m: np.ndarray  # (6,)
    rope_tensions_N: np.ndarray  # (6,)
    rope_forces_N: np.ndarray  # (6, 3) on the cargo
    contact_heights_m: np.ndarray  # (n,) z of the contact points (deck at 0)
    contact_normal_N: np.ndarray  # (n,)
    contact_forces_N: np.ndarray  # (n, 3) on the cargo
    contact_slip_m_per_s: np.ndarray  # (n,) |v_t| of the points
    contact_positions_m: np.ndarray  # (n, 3) p_j
    anchors_m: np.ndarray  # (n, 2) the stick anchors used (after the return map if map_anchors)
    contact_states: np.ndarray  # (n,) OPEN/STICK/SLIP of the return map (map_anchors), else STICK where loaded
    slip_m: float  # return map: mean slip of the loaded points over the substep (0 without map_anchors)
    friction_at_cone: np.ndarray  # (n,) bool: the friction force is capped at mu N_j


def _skew3(v: np.ndarray) -> np.ndarray:
    """[v]x (3, 3) of one vector."""
    x, y, z = float(v[0]), float(v[1]), float(v[2])
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def _friction_by_point(law: ContactLaw, normal: np.ndarray, p_t: np.ndarray, anchors: np.ndarray,
                       v_points: np.ndarray, map_anchors: bool) -> tuple[Any, ...]:
    """The return map (if ``map_anchors``) and the friction of each point with the float functions of
    ``cargo6dof_contact`` (same results as the vectorised ones, cheaper for a few points). Returns
    (anchors (n, 2), states (n,), mean slip, f_t (n, 2), e1 (n, 2), w1 (n,), w2 (n,), at_cone (n,))."""
    n_l, p_l, a_l, v_l = normal.tolist(), p_t.tolist(), anchors.tolist(), v_points.tolist()
    states = [STICK if n > 0.0 else 0.0 for n in n_l]
    slip_sum, n_loaded = 0.0, 0
    if map_anchors:
        mapped = [return_map_point(law, n, p[0], p[1], a[0], a[1]) for n, p, a in zip(n_l, p_l, a_l)]
        a_l = [(m[0], m[1]) for m in mapped]
        states = [m[2] for m in mapped]
        for n, m in zip(n_l, mapped):
            if n > 0.0:
                slip_sum += m[3]
                n_loaded += 1
        anchors = np.array(a_l)
    f = [friction_point(law, n, p[0] - a[0], p[1] - a[1], v[0], v[1]) for n, p, a, v in zip(n_l, p_l, a_l, v_l)]
    cols = np.array(f, dtype=float)
    return (anchors, np.array(states), slip_sum / n_loaded if n_loaded else 0.0, cols[:, 0:2], cols[:, 2:4],
            cols[:, 4], cols[:, 5], cols[:, 6] > 0.5)


def _moment_sum(arms_m: np.ndarray, forces_N: np.ndarray) -> np.ndarray:
    """``sum_i a_i x f_i`` (3,) from ``P = A^T F``: ``(P_12 - P_21, P_20 - P_02, P_01 - P_10)``."""
    pm = arms_m.T @ forces_N
    return np.array([pm[1, 2] - pm[2, 1], pm[2, 0] - pm[0, 2], pm[0, 1] - pm[1, 0]])


def _damping_matrix(rotation: np.ndarray, rows: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """``sum_k w_k g_k g_k^T`` (6, 6) for point-velocity rows ``g_k = (e_k, a_k x e_k)`` in (v_c, omega_world),
    rotated to (v_c, omega_cargo): ``g -> (e, R^T (a x e))`` (``cargo6dof_body``: J = [I, -[a]x R])."""
    g = rows.copy()
    g[:, 3:] = rows[:, 3:] @ rotation
    return g.T @ (g * weights[:, None])


def evaluate(
    model: ForceModel,
    position_m: np.ndarray,
    quaternion: np.ndarray,
    velocity_m_per_s: np.ndarray,
    omega_rad_per_s: np.ndarray,
    body_load: np.ndarray,
    ropes: bool = True,
    contact: bool = True,
    anchors_m: np.ndarray | None = None,
    map_anchors: bool = False,
) -> Evaluation:
    """Generalized force Q and its velocity Jacobian D at one state (see module docstring).

    ``ropes=False`` / ``contact=False`` drop the rope / contact forces (stiffness decomposition in
    ``cargo6dof_analysis``). The tension law is ``ropes.rope_tensions_N``'s, written out here because that
    function's input validation costs more than the whole evaluation (a test checks that both agree).
    ``anchors_m`` (n, 2): the stick anchors of the contact points (None: relaxed, at the points themselves, i.e. no
    stick-spring force); ``map_anchors``: apply the anchors' return map (``cargo6dof_contact.return_map``) with the
    normal forces of this pose before the friction force is computed (the integrator does so once per substep).
    D holds the rope damping along each rope, the contact damping along z and the friction's velocity derivative
    (``cargo6dof_contact.friction_forces``: two principal directions per point).
    """
    r = rotation_from_quaternion(quaternion)
    omega_x = _skew3(r @ omega_rad_per_s)
    n_r = model.rope_points_m.shape[0]
    arms_all = model.all_points_m @ r.T
    arms, arms_c = arms_all[:n_r], arms_all[n_r:]
    forces_all = np.zeros(arms_all.shape)
    rope = model.params.rope

    vectors = position_m + arms - model.rope_anchors_platform_m
    lengths = np.sqrt(np.einsum("ij,ij->i", vectors, vectors))
    if lengths.min() <= MIN_ROPE_LENGTH_M:
        i = int(np.argmin(lengths))
        raise DegenerateRopeError(i, float(lengths[i]), tuple(float(v) for v in position_m) + (0.0, 0.0, 0.0))
    u = vectors / lengths[:, None]
    damped_ropes = ropes and rope.damping_Ns_per_m > 0.0
    if ropes:
        tensions = rope.pretension_N + model.axial_stiffness_N_per_m * (lengths - model.rest_lengths_m)
        if damped_ropes:
            v_anchor = velocity_m_per_s + arms @ omega_x.T
            tensions += rope.damping_Ns_per_m * np.einsum("ij,ij->i", u, v_anchor)
        tensions = np.maximum(tensions, 0.0)
        forces_all[:n_r] = u * -tensions[:, None]
    else:
        tensions = np.zeros(n_r)
    d_gen = None
    if damped_ropes:
        rows = np.empty((n_r, 6))
        rows[:, :3] = u
        rows[:, 3:] = np.cross(arms, u)  # u . (omega x a) = omega . (a x u)
        d_gen = _damping_matrix(r, rows, -rope.damping_Ns_per_m * (tensions > 0.0))

    heights = position_m[2] + arms_c[:, 2]
    law = model.contact_law if contact else None
    n_c = arms_c.shape[0]
    p_t = position_m[:2] + arms_c[:, :2]
    anchors = p_t if anchors_m is None else anchors_m
    slip_mean = 0.0
    if law is not None:
        v_points = velocity_m_per_s + arms_c @ omega_x.T
        normal, loaded = normal_forces(law, heights, v_points[:, 2])
        if n_c <= SCALAR_POINTS:
            anchors, states, slip_mean, f_t, e1, w1, w2, at_cone = _friction_by_point(
                law, normal, p_t, anchors, v_points, map_anchors)
        else:
            if map_anchors:
                anchors, states, slip = return_map(law, normal, p_t, anchors)
                n_loaded = int(np.count_nonzero(loaded))
                slip_mean = float(slip.sum()) / n_loaded if n_loaded else 0.0
            else:
                states = loaded * STICK
            f_t, e1, w1, w2, at_cone = friction_forces(law, normal, p_t - anchors, v_points[:, :2])
        forces_all[n_r:, :2] = f_t
        forces_all[n_r:, 2] = normal
        # point-velocity rows (t, a x t) along the two friction directions t = (t_x, t_y, 0) and along z:
        # a x t = (-a_z t_y, a_z t_x, a_x t_y - a_y t_x), a x e_z = (a_y, -a_x, 0)
        ax, ay, az = arms_c[:, 0], arms_c[:, 1], arms_c[:, 2]
        rows = model.contact_rows_template.copy()
        if at_cone.any():
            e1x, e1y = e1[:, 0], e1[:, 1]
            rows[0::3, 0], rows[0::3, 1], rows[1::3, 0], rows[1::3, 1] = e1x, e1y, -e1y, e1x
            rows[0::3, 3], rows[0::3, 4], rows[0::3, 5] = -az * e1y, az * e1x, ax * e1y - ay * e1x
            rows[1::3, 3], rows[1::3, 4], rows[1::3, 5] = -az * e1x, -az * e1y, ax * e1x + ay * e1y
        else:  # e1 = e_x, e2 = e_y
            rows[0::3, 4], rows[0::3, 5] = az, -ay
            rows[1::3, 3], rows[1::3, 5] = -az, ax
        rows[2::3, 3], rows[2::3, 4] = ay, -ax
        weights = np.empty(3 * n_c)
        weights[0::3] = w1
        weights[1::3] = w2
        weights[2::3] = loaded * -law.c_point_Ns_per_m
        d_contact = _damping_matrix(r, rows, weights)
        d_gen = d_contact if d_gen is None else d_gen + d_contact
        slip_speed = np.sqrt(v_points[:, 0] * v_points[:, 0] + v_points[:, 1] * v_points[:, 1])
    else:
        normal, slip_speed = np.zeros(n_c), np.zeros(n_c)
        states, at_cone = np.zeros(n_c), np.zeros(n_c, dtype=bool)

    w = omega_rad_per_s
    iw = model.inertia_kg_m2 * w
    q_gen = np.empty(6)
    q_gen[:3] = body_load + forces_all.sum(axis=0)
    q_gen[3:] = r.T @ _moment_sum(arms_all, forces_all) - (
        w[1] * iw[2] - w[2] * iw[1], w[2] * iw[0] - w[0] * iw[2], w[0] * iw[1] - w[1] * iw[0]
    )
    return Evaluation(
        q_generalized=q_gen,
        d_generalized=np.zeros((6, 6)) if d_gen is None else d_gen,
        rotation=r,
        rope_lengths_m=lengths,
        rope_tensions_N=tensions,
        rope_forces_N=forces_all[:n_r],
        contact_heights_m=heights,
        contact_normal_N=normal,
        contact_forces_N=forces_all[n_r:],
        contact_slip_m_per_s=slip_speed,
        contact_positions_m=np.column_stack([p_t, heights]),
        anchors_m=anchors,
        contact_states=states,
        slip_m=slip_mean,
        friction_at_cone=at_cone,
    )


__all__ = ["ForceModel", "force_model", "corner_indices", "body_load_N", "Evaluation", "evaluate"]
