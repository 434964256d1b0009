"""Unilateral penalty contact of the cargo's bottom face on the deck, with elasto-plastic (stick-spring) friction.

Contact points: a ``n_x x n_y`` grid on the bottom face (the four corners by default), cargo-frame positions
``s_j = (x_j, y_j, -h/2)`` from the centre of mass. The deck is the plane z = 0 of the platform frame; ``p_j``
(3,) is the point's platform-frame position, ``v_j`` its velocity relative to the platform, ``(.)_t`` the deck-plane
(x, y) part.

**Normal force** at point j (penetration ``delta_j = -z_j``, unilateral: lift-off possible, never pulls)::

    N_j = max(0, k_j delta_j - c_j dz_j/dt)   if delta_j > 0,   else 0                                 [N]

with ``k_j = k / n``, ``c_j = c / n`` (``Cargo6DofParams.contact_stiffness_N_per_m`` and the damping from
``contact_damping_ratio``).

**Friction: stick spring with a Coulomb yield** (an elasto-plastic element: Dahl's model in its sharp-yield limit,
the "reset integrator" of Haessig & Friedland 1991, LuGre without Stribeck curve and bristle-rate term). Each point
carries an anchor ``a_j`` (2 floats, deck plane, platform frame): where it sticks. Bristle deflection
``d_j = p_j,t - a_j`` (m). With ``kt_j = k_t / n``, ``ct_j = c_t / n`` (``stick_stiffness_N_per_m``,
``c_t = 2 zeta_t sqrt(k_t m)`` from ``stick_damping_ratio``)::

    f*_j = -(kt_j d_j + ct_j v_j,t)                                  trial force                          [N]
    f_j  = f*_j                        if |f*_j| <= mu N_j           stick
    f_j  = mu N_j f*_j / |f*_j|        otherwise                     at the friction cone (Coulomb magnitude)

Return map of the anchors (:func:`return_map`; once per substep, after the drift, with N_j of the new pose; it
runs BEFORE that evaluation's friction force, which then uses the mapped anchors)::

    N_j = 0:                        a_j <- p_j,t                          state OPEN  (bristle relaxed)
    kt_j |d_j| > mu N_j:            a_j <- p_j,t - (mu N_j / kt_j) d_j/|d_j|    state SLIP (anchor dragged along)
    otherwise:                      a_j unchanged                          state STICK
    slip_j = |a_j,new - a_j,old| for the loaded points (N_j > 0)           true slip of the point over the substep

What it assumes and where it differs from Coulomb: while ``|f*_j| <= mu N_j`` the anchor does not move at all, so
a held cargo has zero slip whatever the duration (Coulomb's stick; no creep, unlike a velocity-regularised law). The
price is a tangential elastic compliance: the point sits ``|f_j| / kt_j`` from its anchor (pre-sliding
displacement; 2.4 um for the whole cargo at 0.8 g braking with k_t = 1e10 N/m, 3.6 um at the sliding onset), which
Coulomb's rigid stick does not have; it is elastic (comes back when the load goes) and is not slip. In sliding the
magnitude is exactly ``mu N_j`` and the direction is that of the trial force: along the slip velocity in steady
sliding (anchor trailing by ``mu N_j / kt_j``), turning with a lag of that distance when the slip direction
turns. The force's magnitude cap also clips the damping term, so a fast-vibrating point can touch the cone without
slipping (then the anchor stays: state STICK). Static and kinetic friction are equal (no Stribeck drop). The
stick springs only resist tangential (x, y) motion of the points; their yaw/pitch/roll effects come from the
lever arms like every point force.

Flags judged by this state (``cargo6dof_model``): the cargo is ``sliding`` when every loaded point is in SLIP
(friction at the cone and the anchor dragged), not when only some are (partial slip: the others still hold the
cargo, which then moves only elastically; under braking the unloaded rear corners reach their cone ~2.5 % before
the whole face does).

**Algorithm, for a port** (``cargo6dof_forces.evaluate`` and ``cargo6dof_model.Cargo6Dof.step``; every comparison
strict as written, all in double precision):

1. State per point: ``a_j`` (2 floats), ``state_j`` (0 OPEN, 1 STICK, 2 SLIP). Initial state (and any state made
   with ``relaxed_friction``): ``a_j = p_j,t`` of the pose, ``state_j = 1`` where ``N_j > 0`` at zero velocity,
   else 0.
2. Each substep: evaluation A at ``(x_n, nu_n)`` with the anchors as stored (no map): N_j, then
   ``f_j = friction(N_j, d_j = p_j,t - a_j, v_j,t)``; half kick; drift; evaluation B at ``(x_{n+1}, nu_{n+1/2})``:
   N_j, then the return map with that N_j and p_j,t (giving ``a_j``, ``state_j``, ``slip_j``), then ``f_j`` with the
   mapped anchors; half kick. ``slip_path += sum_j slip_j / (number of points with N_j > 0)`` (nothing when none
   is loaded).
3. friction(N, d, v): ``f* = -kt d - ct v`` (``d * -kt - v * ct``), ``s = sqrt(f*_x^2 + f*_y^2)``; if ``s > mu N``:
   ``f = f* (mu N / s)``, else ``f = f*``. Implicit-kick weights: ``w1 = -ct`` along e1 = e_x and ``w2 = -ct``
   along e2 = e_y in stick; ``w1 = 0`` along e1 = f*/s and ``w2 = -ct mu N / s`` along e2 = (-e1_y, e1_x) at the
   cone; both 0 where N = 0. They enter ``D`` as ``sum w g g^T`` with the point-velocity row ``g = (t, a x t)``.
4. return map(N, p, a): ``d = p - a``, ``r = N (mu / kt)``; N = 0: ``a = p``, OPEN, slip 0; N > 0 and |d| > r:
   ``a = p - d (r / |d|)``, SLIP, slip ``|d| - r``; else a unchanged, STICK, slip 0.
5. Flags from a state (``Cargo6Dof.outputs``: one evaluation at the state's x, nu and anchors, no map):
   ``sliding`` = some ``state_j`` is SLIP and none is STICK (OPEN points do not count); a corner has left the deck
   when its N_j of that evaluation is 0 and its height is above ``lift_threshold_m``; ``lift_off`` = some corner
   has, ``tipping`` = some corner has and some point has N_j > 0.

The law is written twice: per point on floats (:func:`friction_point`, :func:`return_map_point`: the reference
for a port, and the fast path for the few points of the default grid, where numpy's per-call cost dominates) and
vectorised over the points (:func:`friction_forces`, :func:`return_map`: for fine grids); both do the same floating-
point operations in the same order (a test holds them equal bit for bit).

Velocity derivative for the implicit kicks (:func:`friction_forces`): in STICK ``d f / d v_t = -ct_j I`` (exact);
at the cone ``-ct_j (mu N_j / |f*_j|) (I - e e^T)``, e = f*/|f*| (exact for the tangential part; the dependence
of the magnitude on N_j is left out). Both are returned as two principal directions and weights.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

OPEN, STICK, SLIP = 0.0, 1.0, 2.0  # contact states (floats: they live in the flat state vector)
SCALAR_POINTS = 8  # up to this many contact points the per-point float functions are faster than numpy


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

    k_point_N_per_m: float  # normal k_j
    c_point_Ns_per_m: float  # normal c_j
    mu: float
    k_stick_point_N_per_m: float  # kt_j
    c_stick_point_Ns_per_m: float  # ct_j


def normal_forces(law: ContactLaw, z_m: np.ndarray, vz_m_per_s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(N (n,), loaded (n,) bool): unilateral normal forces of the deck at heights ``z_m`` moving up at ``vz``."""
    normal = law.k_point_N_per_m * -z_m - law.c_point_Ns_per_m * vz_m_per_s
    loaded = (z_m < 0.0) & (normal > 0.0)
    return normal * loaded, loaded


def return_map(
    law: ContactLaw, normal_N: np.ndarray, p_t_m: np.ndarray, anchors_m: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(new anchors (n, 2), states (n,) OPEN/STICK/SLIP, slip (n,) m): the anchors' return map (module docstring).

    ``p_t_m`` (n, 2) the points' deck-plane positions, ``anchors_m`` (n, 2) the anchors before the map.
    """
    d = p_t_m - anchors_m
    dist = np.sqrt(d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1])
    reach = normal_N * (law.mu / law.k_stick_point_N_per_m)  # largest elastic deflection, m
    loaded = normal_N > 0.0
    slipping = dist > reach  # with N_j = 0 (reach 0) every displaced open point "slips": reset below
    states = loaded * (STICK + slipping)
    if not slipping.any():
        return anchors_m, states, np.zeros_like(dist)
    slipping &= loaded
    # loaded and slipping: a = p - reach d/|d|; open: a = p; else a unchanged
    keep = np.where(slipping, reach / np.where(slipping, dist, 1.0), 1.0) * loaded
    new = np.where((loaded & ~slipping)[:, None], anchors_m, p_t_m - d * keep[:, None])
    return new, states, (dist - reach) * slipping  # the anchor moves along d by |d| - reach


def return_map_point(
    law: ContactLaw, normal_N: float, px_m: float, py_m: float, ax_m: float, ay_m: float
) -> tuple[float, float, float, float]:
    """(anchor x, anchor y, state, slip) of one point: :func:`return_map` on floats."""
    dx, dy = px_m - ax_m, py_m - ay_m
    dist = math.sqrt(dx * dx + dy * dy)
    reach = normal_N * (law.mu / law.k_stick_point_N_per_m)
    if not normal_N > 0.0:
        return px_m, py_m, OPEN, 0.0
    if dist > reach:
        keep = reach / dist
        return px_m - dx * keep, py_m - dy * keep, SLIP, dist - reach
    return ax_m, ay_m, STICK, 0.0


def friction_point(
    law: ContactLaw, normal_N: float, dx_m: float, dy_m: float, vx_m_per_s: float, vy_m_per_s: float
) -> tuple[float, float, float, float, float, float, bool]:
    """(f_x, f_y, e1_x, e1_y, weight_1, weight_2, at_cone) of one point: :func:`friction_forces` on floats."""
    fx = dx_m * -law.k_stick_point_N_per_m - vx_m_per_s * law.c_stick_point_Ns_per_m
    fy = dy_m * -law.k_stick_point_N_per_m - vy_m_per_s * law.c_stick_point_Ns_per_m
    size = math.sqrt(fx * fx + fy * fy)
    cap = normal_N * law.mu
    c = -law.c_stick_point_Ns_per_m if normal_N > 0.0 else 0.0
    if size > cap:
        ratio = cap / size
        return fx * ratio, fy * ratio, fx / size, fy / size, 0.0, c * ratio, True
    return fx, fy, 1.0, 0.0, c, c, False


def friction_forces(
    law: ContactLaw, normal_N: np.ndarray, deflection_m: np.ndarray, v_t_m_per_s: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Stick-spring friction (module docstring) from the bristle deflections ``d = p_t - a`` (n, 2) and the
    deck-plane point velocities (n, 2).

    Returns ``(forces (n, 2) N, direction_1 (n, 2) unit, weight_1 (n,), weight_2 (n,) N s/m, at_cone (n,) bool)``:
    ``d f / d v_t = weight_1 e1 e1^T + weight_2 e2 e2^T`` with e2 = e1 turned by +90 degrees; e1 = x in stick, the
    force direction at the cone (weight 0 there: the magnitude is capped).
    """
    trial = deflection_m * -law.k_stick_point_N_per_m - v_t_m_per_s * law.c_stick_point_Ns_per_m
    size = np.sqrt(trial[:, 0] * trial[:, 0] + trial[:, 1] * trial[:, 1])
    cap = normal_N * law.mu
    at_cone = size > cap
    c = (normal_N > 0.0) * -law.c_stick_point_Ns_per_m  # an open point has no friction at all
    e1 = np.zeros_like(trial)
    e1[:, 0] = 1.0
    if not at_cone.any():
        return trial, e1, c, c, at_cone
    ratio = np.where(at_cone, cap / np.where(at_cone, size, 1.0), 1.0)
    e1 = np.where(at_cone[:, None], trial / np.where(at_cone, size, 1.0)[:, None], e1)
    return trial * ratio[:, None], e1, c * ~at_cone, c * ratio, at_cone


__all__ = [
    "OPEN",
    "STICK",
    "SLIP",
    "bottom_face_points_m",
    "bottom_corners_m",
    "ContactLaw",
    "normal_forces",
    "SCALAR_POINTS",
    "return_map",
    "return_map_point",
    "friction_forces",
    "friction_point",
]
