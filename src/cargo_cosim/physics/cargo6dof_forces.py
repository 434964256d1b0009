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

Contact forces ``F_j`` at the bottom-face points: ``cargo6dof_contact``.

:func:`evaluate` also returns ``D = dQ/dnu`` (rope and contact damping, friction), which the integrator uses to
take the velocity-dependent forces implicitly.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .cargo6dof_body import rotation_from_quaternion, skew
from .cargo6dof_contact import ContactLaw, bottom_corners_m, bottom_face_points_m, contact_forces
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
    contact_law: ContactLaw | None  # None: contact disabled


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
            v_eps_m_per_s=params.friction_velocity_scale_m_per_s,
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
        contact_law=law,
    )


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
    contact_slip_m_per_s: np.ndarray  # (n,)


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise cross product of (n, 3) arrays (or a (3,) with an (n, 3)); np.cross is ~10x slower on tiny arrays."""
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], axis=-1)


def _diagonal_point_damping(
    rotation: np.ndarray, arms_m: np.ndarray, alpha: np.ndarray, beta: np.ndarray
) -> np.ndarray:
    """``sum_j J_j^T A_j J_j`` (6, 6) for ``A_j = diag(alpha_j, alpha_j, beta_j)`` (horizontal, vertical damping).

    With ``J_j = [I, -[a_j]x R]`` (``cargo6dof_body``), assembled in (v_c, omega_world) and rotated by
    ``T = diag(I, R)``: ``A = alpha I + (beta - alpha) e_z e_z^T`` gives
    ``D_w = [[S I, -[S_a]x], [[S_a]x, S_aa]] + sum_j (beta_j - alpha_j) g_j g_j^T`` with ``S = sum alpha``,
    ``S_a = sum alpha a``, ``S_aa = sum alpha (|a|^2 I - a a^T)``, ``g_j = (0, 0, 1, a_jy, -a_jx, 0)``.
    """
    s = alpha.sum()
    s_a = alpha @ arms_m
    wa = arms_m * alpha[:, None]
    s_aa = np.eye(3) * float((wa * arms_m).sum()) - wa.T @ arms_m
    d = np.zeros((6, 6))
    d[0, 0] = d[1, 1] = d[2, 2] = s
    sx = skew(s_a)
    d[:3, 3:] = -sx @ rotation
    d[3:, :3] = rotation.T @ sx
    g = np.zeros((arms_m.shape[0], 6))
    g[:, 2] = 1.0
    g[:, 3] = arms_m[:, 1]
    g[:, 4] = -arms_m[:, 0]
    g[:, 3:] = g[:, 3:] @ rotation
    d[3:, 3:] = rotation.T @ s_aa @ rotation
    d += g.T @ (g * (beta - alpha)[:, None])
    return d


def _axial_point_damping(rotation: np.ndarray, arms_m: np.ndarray, c_axial: np.ndarray, u: np.ndarray) -> np.ndarray:
    """``sum_j J_j^T (-c_j u_j u_j^T) J_j`` (6, 6): dampers along the unit vectors ``u_j`` (ropes)."""
    g = np.empty((arms_m.shape[0], 6))
    g[:, :3] = u
    g[:, 3:] = _cross(arms_m, u) @ rotation  # u . (omega_w x a) = omega_w . (a x u)
    return -(g.T @ (g * c_axial[:, None]))


def evaluate(
    model: ForceModel,
    position_m: np.ndarray,
    quaternion: np.ndarray,
    velocity_m_per_s: np.ndarray,
    omega_rad_per_s: np.ndarray,
    body_load: np.ndarray,
    ropes: bool = True,
    contact: bool = True,
) -> Evaluation:
    """Generalized force Q and its velocity Jacobian D at one state (see module docstring).

    ``ropes=False`` / ``contact=False`` drop the rope / contact forces (stiffness decomposition in
    ``cargo6dof_analysis``).
    The tension law is ``ropes.rope_tensions_N``'s, written out here because that function's input validation
    costs more than the whole evaluation (a test checks that both agree). The friction part of D keeps only the
    isotropic term ``-mu N / s`` of ``d f_t / d v_t`` (exact in stick, where it matters; an over-estimate of the
    implicit damping along a fast slip, where the force itself is evaluated exactly): see ``cargo6dof_contact``.
    """
    r = rotation_from_quaternion(quaternion)
    omega_w = r @ omega_rad_per_s
    total_force = np.array(body_load, dtype=float)
    rope = model.params.rope

    arms = model.rope_points_m @ r.T
    vectors = position_m + arms - model.rope_anchors_platform_m
    lengths = np.sqrt((vectors * vectors).sum(axis=1))
    if lengths.min() <= MIN_ROPE_LENGTH_M:
        i = int(np.argmin(lengths))
        raise DegenerateRopeError(i, float(lengths[i]), tuple(float(v) for v in position_m) + (0.0, 0.0, 0.0))
    u = vectors / lengths[:, None]
    if ropes:
        tensions = rope.pretension_N + model.axial_stiffness_N_per_m * (lengths - model.rest_lengths_m)
        if rope.damping_Ns_per_m > 0.0:
            v_anchor = velocity_m_per_s + _cross(omega_w, arms)
            tensions = tensions + rope.damping_Ns_per_m * (u * v_anchor).sum(axis=1)
        tensions = np.maximum(tensions, 0.0)
        f_rope = u * -tensions[:, None]
    else:
        tensions = np.zeros(lengths.shape)
        f_rope = np.zeros(vectors.shape)
    total_force += f_rope.sum(axis=0)
    moment_w = _cross(arms, f_rope).sum(axis=0)
    if ropes and rope.damping_Ns_per_m > 0.0:
        d_gen = _axial_point_damping(r, arms, rope.damping_Ns_per_m * (tensions > 0.0), u)
    else:
        d_gen = np.zeros((6, 6))

    n_c = model.contact_points_m.shape[0]
    arms_c = model.contact_points_m @ r.T
    heights = position_m[2] + arms_c[:, 2]
    law = model.contact_law if contact else None
    if law is not None:
        v_points = velocity_m_per_s + _cross(omega_w, arms_c)
        cf = contact_forces(law, heights, v_points)
        total_force += cf.forces_N.sum(axis=0)
        moment_w += _cross(arms_c, cf.forces_N).sum(axis=0)
        d_gen += _diagonal_point_damping(r, arms_c, cf.damping_horizontal_Ns_per_m, cf.damping_vertical_Ns_per_m)
        normal, forces_c, slip = cf.normal_N, cf.forces_N, cf.slip_speed_m_per_s
    else:
        normal, forces_c, slip = np.zeros(n_c), np.zeros((n_c, 3)), np.zeros(n_c)

    inertia = model.inertia_kg_m2
    q_gen = np.empty(6)
    q_gen[:3] = total_force
    w = omega_rad_per_s
    iw = inertia * w
    q_gen[3:] = r.T @ moment_w - (w[1] * iw[2] - w[2] * iw[1], w[2] * iw[0] - w[0] * iw[2], w[0] * iw[1] - w[1] * iw[0])
    return Evaluation(
        q_generalized=q_gen,
        d_generalized=d_gen,
        rotation=r,
        rope_lengths_m=lengths,
        rope_tensions_N=tensions,
        rope_forces_N=f_rope,
        contact_heights_m=heights,
        contact_normal_N=normal,
        contact_forces_N=forces_c,
        contact_slip_m_per_s=slip,
    )


__all__ = ["ForceModel", "force_model", "body_load_N", "Evaluation", "evaluate"]
