"""Unilateral penalty contact of the cargo's bottom face on the deck, with regularised Coulomb friction.

Contact points: a ``n_x x n_y`` grid on the bottom face (the four corners by default), cargo-frame positions
``s_j = (x_j, y_j, -h/2)`` from the centre of mass. The deck is the plane z = 0 of the platform frame.

Normal force at point j (penetration ``delta_j = -z_j``, unilateral: lift-off possible, never pulls)::

    N_j = max(0, k_j delta_j - c_j dz_j/dt)   if delta_j > 0,   else 0                                 [N]

with ``k_j = k / n``, ``c_j = c / n`` (``Cargo6DofParams.contact_stiffness_N_per_m`` and the damping from
``contact_damping_ratio``).

Friction: regularised Coulomb law on the tangential (deck-plane) slip velocity ``v_t`` of the point::

    f_t,j = -mu N_j v_t / sqrt(|v_t|^2 + v_eps^2)                                                    [N]

Choice and its error: regularised, not an event-based stick/slip state machine, so the state stays the pose and
velocities (FMI get/set state), there are no events inside the fixed step, and the slip direction in the plane is
handled by the same formula. Its stiffness (``mu N / v_eps`` = 3.6e8 N s/m for the defaults) is taken implicitly by
the integrator (``dfriction_dv``), so v_eps does not limit the step. Its error: at a utilisation
``r = |f_t| / (mu N) < 1`` the "stuck" cargo creeps at ``v = v_eps r / sqrt(1 - r^2)`` (0.58 v_eps at r = 0.5,
7 v_eps at r = 0.99) instead of standing still; the ropes then take over the load with the time constant
``mu N / (v_eps K_h)`` (K_h the ropes' horizontal stiffness, ~ 1e6 N/m: ~ 300 s), so in a braking or cornering
manoeuvre of a few seconds the creep is < 1 mm and the friction limit (sliding onset) is exact to ~0.5 %: the
``sliding`` flag uses 10 v_eps, where |f_t| = 0.995 mu N.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def bottom_face_points_m(length_m: float, width_m: float, height_m: float, n_x: int, n_y: int) -> np.ndarray:
    """Grid of ``n_x * n_y`` points (n, 3) on the bottom face, cargo frame relative to the centre of mass, m."""
    xs = np.linspace(-0.5 * length_m, 0.5 * length_m, n_x)
    ys = np.linspace(-0.5 * width_m, 0.5 * width_m, n_y)
    gx, gy = np.meshgrid(xs, ys, indexing="ij")
    return np.column_stack([gx.ravel(), gy.ravel(), np.full(gx.size, -0.5 * height_m)])


def bottom_corners_m(length_m: float, width_m: float, height_m: float) -> np.ndarray:
    """The four bottom corners (4, 3), order (+x,+y), (-x,+y), (-x,-y), (+x,-y), relative to the centre of mass, m."""
    hl, hw, hh = 0.5 * length_m, 0.5 * width_m, 0.5 * height_m
    return np.array([[hl, hw, -hh], [-hl, hw, -hh], [-hl, -hw, -hh], [hl, -hw, -hh]])


@dataclass(frozen=True)
class ContactLaw:
    """Per-point constants of the contact law (see module docstring)."""

    k_point_N_per_m: float
    c_point_Ns_per_m: float
    mu: float
    v_eps_m_per_s: float


@dataclass(frozen=True)
class ContactForces:
    """Contact forces at the points (platform frame)."""

    normal_N: np.ndarray  # (n,) N_j >= 0
    forces_N: np.ndarray  # (n, 3) normal + friction force on the cargo at each point
    damping_horizontal_Ns_per_m: np.ndarray  # (n,) -mu N_j / s_j: isotropic part of d f_t / d v_t (<= 0)
    damping_vertical_Ns_per_m: np.ndarray  # (n,) -c_j on loaded points: d N_j / d v_z (<= 0)
    slip_speed_m_per_s: np.ndarray  # (n,) |v_t|


def contact_forces(law: ContactLaw, z_m: np.ndarray, v_m_per_s: np.ndarray) -> ContactForces:
    """Forces of the deck on the points at heights ``z_m`` (n,) moving with ``v_m_per_s`` (n, 3), platform frame.

    Also returns the velocity derivatives the implicit integrator needs: ``d f_t / d v_t = -mu N (I / s -
    v_t v_t^T / s^3)`` (``s = sqrt(|v_t|^2 + v_eps^2)``), of which the isotropic part ``-mu N / s`` is returned (exact
    in stick, |v_t| << v_eps), and ``d N / d v_z = -c`` on loaded points.
    """
    normal = law.k_point_N_per_m * -z_m - law.c_point_Ns_per_m * v_m_per_s[:, 2]
    active = (z_m < 0.0) & (normal > 0.0)
    normal = np.where(active, normal, 0.0)
    vx, vy = v_m_per_s[:, 0], v_m_per_s[:, 1]
    speed_sq = vx * vx + vy * vy
    s = np.sqrt(speed_sq + law.v_eps_m_per_s**2)
    scale = law.mu * normal / s
    forces = np.empty((z_m.shape[0], 3))
    forces[:, 0] = -scale * vx
    forces[:, 1] = -scale * vy
    forces[:, 2] = normal
    return ContactForces(
        normal_N=normal,
        forces_N=forces,
        damping_horizontal_Ns_per_m=-scale,
        damping_vertical_Ns_per_m=np.where(active, -law.c_point_Ns_per_m, 0.0),
        slip_speed_m_per_s=np.sqrt(speed_sq),
    )


__all__ = ["bottom_face_points_m", "bottom_corners_m", "ContactLaw", "ContactForces", "contact_forces"]
