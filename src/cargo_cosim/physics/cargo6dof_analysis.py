"""Analysis of the 6-DOF cargo: wrenches about O', stiffness and mass matrices, natural frequencies, energy,
and the EN 12195-1 style force balances that predict sliding and tipping.

Coordinates for the linear analysis are those of ``ropes.spatial_stiffness_matrix``: the position p of O' (the
upper-face centre) and a small rotation ``phi`` of the platform frame applied on the left, ``R -> exp([phi]x) R``.
In them the kinetic energy ``m |p' + omega x r_c|^2 / 2 + omega^T I_w omega / 2`` (``r_c = R c'`` from O' to the
centre of mass, ``I_w = R I R^T``) gives the mass matrix::

    M = [[m I, -m [r_c]x], [m [r_c]x, I_w - m [r_c]x [r_c]x]]

A point force ``f`` at the arm ``r`` from O' that depends on the point's position with stiffness
``K_f = -df/dx`` contributes (same derivation as the rope term of ``ropes``)::

    K = [[K_f, -K_f [r]x], [[r]x K_f, -[r]x K_f [r]x - [f]x [r]x]]

(gravity: ``K_f = 0``, f = m g_P at the centre of mass; a loaded deck contact point: ``K_f = k_j e_z e_z^T``,
``f = N_j e_z``). At an equilibrium the sum is symmetric and ``K v = omega^2 M v`` gives the natural frequencies.
"""

from __future__ import annotations

import math

import numpy as np
import scipy.linalg

from .cargo6dof_body import quaternion_from_rotation_vector, quaternion_multiply, rotation_from_quaternion, skew
from .cargo6dof_forces import body_load_N, evaluate
from .cargo6dof_model import Cargo6Dof
from .cargo6dof_params import N_INPUT, N_STATE, OMEGA, POS, QUAT, VEL
from .ropes import spatial_stiffness_matrix


def origin_pose(cargo: Cargo6Dof, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(p, R): position of O' (m) and rotation matrix at the state ``x``."""
    r = rotation_from_quaternion(x[QUAT])
    return x[POS] - r @ cargo.model.com_in_cargo_frame_m, r


def state_from_origin_pose(cargo: Cargo6Dof, p_m: np.ndarray, quaternion: np.ndarray) -> np.ndarray:
    """State at rest with O' at ``p_m`` and attitude ``quaternion`` (slip path and v_platform_prev zero, stick
    springs relaxed: every anchor at its contact point)."""
    x = np.zeros(N_STATE)
    q = np.asarray(quaternion, dtype=float)
    x[QUAT] = q / math.sqrt(float(q @ q))
    x[POS] = np.asarray(p_m, dtype=float) + rotation_from_quaternion(x[QUAT]) @ cargo.model.com_in_cargo_frame_m
    return cargo.relaxed_friction(x)


def perturb_origin_pose(cargo: Cargo6Dof, x: np.ndarray, delta: np.ndarray) -> np.ndarray:
    """``x`` with O' moved by ``delta[:3]`` (m) and rotated by ``delta[3:]`` (rad, platform frame, left); the stick
    springs relaxed at the new pose."""
    p, _ = origin_pose(cargo, x)
    q = quaternion_multiply(quaternion_from_rotation_vector(np.asarray(delta[3:], dtype=float)), x[QUAT])
    out = state_from_origin_pose(cargo, p + np.asarray(delta[:3], dtype=float), q)
    out[VEL], out[OMEGA] = x[VEL], x[OMEGA]
    return out


def wrench_about_origin(
    cargo: Cargo6Dof, x: np.ndarray, u: np.ndarray | None = None, ropes: bool = True, others: bool = True
) -> np.ndarray:
    """Wrench (6,) on the cargo: force (N) and moment about O' (N m), platform frame, at the state ``x``.

    ``ropes``/``others`` select the rope forces and the rest (contact, gravity, inertial force). Gyroscopic terms are
    not included (quasi-static wrench at the given velocities).
    """
    u = np.zeros(N_INPUT) if u is None else np.asarray(u, dtype=float)
    model = cargo.model
    load = body_load_N(model, u, float(u[2])) if others else np.zeros(3)
    ev = evaluate(model, x[POS], x[QUAT], x[VEL], np.zeros(3), load, ropes=ropes, contact=others)
    force = ev.q_generalized[:3]
    p, r = origin_pose(cargo, x)
    moment = r @ ev.q_generalized[3:] + np.cross(x[POS] - p, force)
    return np.concatenate([force, moment])


def stiffness_fd(
    cargo: Cargo6Dof,
    x: np.ndarray,
    u: np.ndarray | None = None,
    ropes: bool = True,
    others: bool = True,
    step_m: float = 1e-7,
) -> np.ndarray:
    """``K = -dW/d(p, phi)`` (6, 6) by central differences of :func:`wrench_about_origin` (step in m and rad)."""
    k = np.empty((6, 6))
    for j in range(6):
        d = np.zeros(6)
        d[j] = step_m
        plus = wrench_about_origin(cargo, perturb_origin_pose(cargo, x, d), u, ropes, others)
        minus = wrench_about_origin(cargo, perturb_origin_pose(cargo, x, -d), u, ropes, others)
        k[:, j] = -(plus - minus) / (2.0 * step_m)
    return k


def point_force_stiffness(arm_m: np.ndarray, force_N: np.ndarray, k_f: np.ndarray) -> np.ndarray:
    """6x6 stiffness of a position-dependent point force about O' (module docstring)."""
    rx, fx = skew(arm_m), skew(force_N)
    out = np.zeros((6, 6))
    out[:3, :3] = k_f
    out[:3, 3:] = -k_f @ rx
    out[3:, :3] = rx @ k_f
    out[3:, 3:] = -rx @ k_f @ rx - fx @ rx
    return out


def rope_stiffness(cargo: Cargo6Dof, x: np.ndarray) -> np.ndarray:
    """The physics core's 6x6 rope stiffness (``ropes.spatial_stiffness_matrix``) at the pose of ``x``."""
    p, r = origin_pose(cargo, x)
    t = np.eye(4)
    t[:3, :3], t[:3, 3] = r, p
    return spatial_stiffness_matrix(cargo.params.geometry, t, cargo.params.rope)


def contact_and_gravity_stiffness(cargo: Cargo6Dof, x: np.ndarray, u: np.ndarray | None = None) -> np.ndarray:
    """Analytic 6x6 stiffness of the loaded contact points (normal springs) and of gravity/inertial load about O'."""
    u = np.zeros(N_INPUT) if u is None else np.asarray(u, dtype=float)
    model = cargo.model
    p, r = origin_pose(cargo, x)
    k = point_force_stiffness(x[POS] - p, body_load_N(model, u, float(u[2])), np.zeros((3, 3)))
    if model.contact_law is not None:
        ev = cargo.evaluate(x, u)
        ez = np.outer([0.0, 0.0, 1.0], [0.0, 0.0, 1.0])
        for s, normal, force in zip(model.contact_points_m, ev.contact_normal_N, ev.contact_forces_N):
            if normal > 0.0:
                arm = x[POS] + r @ s - p
                k += point_force_stiffness(arm, force, model.contact_law.k_point_N_per_m * ez)
    return k


def mass_matrix_about_origin(cargo: Cargo6Dof, x: np.ndarray) -> np.ndarray:
    """6x6 mass matrix in (p, phi) coordinates (module docstring), kg, kg m, kg m^2."""
    p, r = origin_pose(cargo, x)
    rc = skew(x[POS] - p)
    m = cargo.params.m_cargo_kg
    out = np.zeros((6, 6))
    out[:3, :3] = m * np.eye(3)
    out[:3, 3:] = -m * rc
    out[3:, :3] = m * rc
    out[3:, 3:] = r @ np.diag(cargo.model.inertia_kg_m2) @ r.T - m * rc @ rc
    return out


def natural_frequencies_hz(stiffness: np.ndarray, mass: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Frequencies (6,) in Hz (ascending) and mass-normalised modes (6, 6) of ``K v = omega^2 M v``.

    ``K`` is symmetrised (it is symmetric at an equilibrium up to round-off).
    """
    k_sym = 0.5 * (stiffness + stiffness.T)
    eigenvalues, modes = scipy.linalg.eigh(k_sym, mass)
    return np.sqrt(np.maximum(eigenvalues, 0.0)) / (2.0 * math.pi), modes


def mechanical_energy_J(cargo: Cargo6Dof, x: np.ndarray, u: np.ndarray | None = None) -> float:
    """Kinetic + rope + contact-spring + load potential energy, J (conserved without damping and friction).

    Rope i: ``V = T_0 e + EA/(2 L_0) e^2`` for ``e = L - L_0 > -T_0 L_0 / EA`` (taut), else its value at slack;
    contact point j: ``k_j delta_j^2 / 2``; load: ``-m (g_P - a_P) . c`` (constant inputs).
    """
    u = np.zeros(N_INPUT) if u is None else np.asarray(u, dtype=float)
    model, rope = cargo.model, cargo.params.rope
    ev = cargo.evaluate(x, u)
    ea_over_l0 = model.axial_stiffness_N_per_m
    e = np.maximum(ev.rope_lengths_m - model.rest_lengths_m, -rope.pretension_N / ea_over_l0)
    v_ropes = float(np.sum(rope.pretension_N * e + 0.5 * ea_over_l0 * e * e))
    v_contact = 0.0
    if model.contact_law is not None:
        pen = np.maximum(-ev.contact_heights_m, 0.0)
        v_contact = 0.5 * model.contact_law.k_point_N_per_m * float(pen @ pen)
    v_load = -float(body_load_N(model, u, float(u[2])) @ x[POS])
    kinetic = 0.5 * cargo.params.m_cargo_kg * float(x[VEL] @ x[VEL])
    kinetic += 0.5 * float(x[OMEGA] @ (model.inertia_kg_m2 * x[OMEGA]))
    return kinetic + v_ropes + v_contact + v_load


def sliding_onset_acceleration_m_per_s2(cargo: Cargo6Dof, direction: np.ndarray, x: np.ndarray | None = None) -> float:
    """Vehicle acceleration magnitude at which the cargo starts to slide along ``-direction`` (friction balance).

    A vehicle acceleration ``a d`` (d a horizontal unit vector) loads the cargo with ``-m a d``. At the static
    equilibrium ``x`` the deck carries ``N = m g + sum_i T_i u_iz`` (the ropes pull the cargo down) and the ropes'
    horizontal force is ``H = -sum_i T_i u_i,h``; sliding starts when ``m a = mu N - H . d`` (the ropes' pretension
    resultant along the load, zero for the symmetric layout), i.e. the EN 12195-1 friction balance with the lashing's
    vertical components ``T_i sin gamma_i`` adding to the weight.
    """
    x = cargo.initial_state() if x is None else x
    d = np.asarray(direction, dtype=float)
    d = d / np.linalg.norm(d)
    rope_force = wrench_about_origin(cargo, x, ropes=True, others=False)[:3]
    m, g, mu = cargo.params.m_cargo_kg, cargo.params.g_m_per_s2, cargo.params.friction_coefficient
    normal = m * g - rope_force[2]
    return (mu * normal - float(rope_force[:2] @ d[:2])) / m


def tipping_onset_acceleration_m_per_s2(
    cargo: Cargo6Dof, lateral_sign: float = 1.0, compliant: bool = False, x: np.ndarray | None = None
) -> float:
    """Lateral vehicle acceleration magnitude at which the far bottom edge lifts off (moment balance about an edge).

    A left turn (``a_lateral = +a``, ``lateral_sign = +1``) loads the cargo with ``-m a e_y`` at its centre of mass
    and tips it over the near bottom edge E at ``y = -d/2`` (``lateral_sign = -1``: mirrored). About that edge
    (axis X) the weight, the rope forces and the deck forces give the moment ``M_0 = sum (P - E) x F`` (x component)
    and the inertial force ``sign m a (z_c - z_E)``; lift-off of the far edge starts at
    ``a = -sign M_0 / (m (z_c - z_E))``.

    ``compliant=False``: rigid deck, at the static equilibrium pose ``x`` (default the model's): the classic
    EN 12195-1 tipping balance with the rope forces of the equilibrium (deck moment about E zero).
    ``compliant=True``: at the pose where the penalty contact actually reaches far-edge lift-off: rolled about the
    near edge by ``theta = delta_E / d`` with the near edge pressed in by ``delta_E`` (so the far edge is at deck
    height), ``delta_E`` from the vertical force balance ``sum N_j = m g - sum f_iz`` (fixed-point iteration).
    With the 2 x 2 corner grid all load is then on the near edge; finer grids have interior points that carry load
    (elastic-foundation profile) and lift the far edge earlier than the rigid balance.
    """
    model, p = cargo.model, cargo.params
    sign = 1.0 if lateral_sign >= 0.0 else -1.0
    m, w = p.m_cargo_kg, p.geometry.cargo_width_m
    weight = body_load_N(model, np.zeros(N_INPUT), 0.0)
    if compliant:
        if model.contact_law is None:
            raise ValueError("compliant tipping onset needs the deck contact (contact_enabled=True)")
        s_near = np.array([0.0, -sign * 0.5 * w, model.com_in_cargo_frame_m[2]])
        delta = float(np.max(-cargo.initial_state()[2] - (model.corners_m[:, 2])))
        for _ in range(50):
            theta = math.asin(min(1.0, delta / w))
            q = quaternion_from_rotation_vector(np.array([sign * theta, 0.0, 0.0]))
            r = rotation_from_quaternion(q)
            x = np.zeros(N_STATE)
            x[QUAT] = q
            x[POS] = np.array([0.0, -sign * 0.5 * w, -delta]) - r @ s_near
            ev = evaluate(model, x[POS], x[QUAT], np.zeros(3), np.zeros(3), np.zeros(3))
            vertical_load = m * p.g_m_per_s2 - float(ev.rope_forces_N[:, 2].sum())
            heights = x[POS][2] + (model.contact_points_m @ r.T)[:, 2]
            lever = np.maximum(-heights, 0.0) / max(delta, 1e-300)  # penetration per unit delta
            new_delta = vertical_load / (model.contact_law.k_point_N_per_m * float(lever.sum()))
            if abs(new_delta - delta) < 1e-15:
                break
            delta = new_delta
    else:
        x = cargo.initial_state() if x is None else x
        ev = evaluate(model, x[POS], x[QUAT], np.zeros(3), np.zeros(3), np.zeros(3), contact=False)
    assert x is not None  # both branches set the state (the loop above runs at least once)
    r = rotation_from_quaternion(x[QUAT])
    corners = x[POS] + model.corners_m @ r.T
    edge = corners[np.argmin(sign * corners[:, 1])].copy()
    edge[0] = 0.0
    anchors = x[POS] + model.rope_points_m @ r.T
    moment = float(np.sum(np.cross(anchors - edge, ev.rope_forces_N)[:, 0]))
    moment += float(np.cross(x[POS] - edge, weight)[0])
    if compliant:
        assert model.contact_law is not None  # checked above
        contact_points = x[POS] + model.contact_points_m @ r.T
        normal = model.contact_law.k_point_N_per_m * np.maximum(-contact_points[:, 2], 0.0)
        forces = np.zeros_like(contact_points)
        forces[:, 2] = normal
        moment += float(np.sum(np.cross(contact_points - edge, forces)[:, 0]))
    return -sign * moment / (m * float(x[POS][2] - edge[2]))


__all__ = [
    "origin_pose",
    "state_from_origin_pose",
    "perturb_origin_pose",
    "wrench_about_origin",
    "stiffness_fd",
    "point_force_stiffness",
    "rope_stiffness",
    "contact_and_gravity_stiffness",
    "mass_matrix_about_origin",
    "natural_frequencies_hz",
    "mechanical_energy_J",
    "sliding_onset_acceleration_m_per_s2",
    "tipping_onset_acceleration_m_per_s2",
]
