"""The 6-DOF cargo model: fixed-substep integrator, static equilibrium, outputs (the FMU wraps :class:`Cargo6Dof`).

Integrator (``Cargo6Dof.step``): ``n = ceil(dt / max_substep_s)`` equal substeps h (0.1 ms by default) whatever
the caller's step; inputs held over the call. Each substep is a velocity-Verlet (Stormer) step whose two half kicks
take the velocity-dependent forces (contact and rope damping, friction) implicitly, linearised at the kick's start
(two force evaluations per substep; nothing but the flat state carries over between substeps, so the result does
not depend on how the caller splits time)::

    (M - h/2 D(x_n, nu_n)) (nu_{n+1/2} - nu_n) = h/2 Q(x_n, nu_n)                  (half kick)
    c_{n+1} = c_n + h v_{n+1/2},   q_{n+1} = q_n (x) exp(h omega_{n+1/2} / 2)        (drift, exact rotation)
    a_{n+1} = return map of a_n at x_{n+1} (N_j of x_{n+1}, nu_{n+1/2})                     (friction anchors)
    (M - h/2 D(x_{n+1}, nu_{n+1/2}, a_{n+1})) (nu_{n+1} - nu_{n+1/2}) = h/2 Q(x_{n+1}, nu_{n+1/2}, a_{n+1})  (half kick)

The first kick's force uses the anchors a_n of the previous substep's map, unmapped (``cargo6dof_forces.evaluate``
with ``map_anchors=False``; only the friction cap sees the new N_j there). The contact states of the map (open /
stick / slip per point) and the slip path (``+= slip_m`` of the map) are stored in the state. With conservative
forces only (D = 0) this is the symplectic, second-order velocity Verlet (bounded energy error ~ (omega h)^2 / 8,
no drift); the implicit kicks are L-stable for the stiff damping of the contact and of the stick springs
(c_t = 5.5e6 N s/m), so those do not limit h. The explicit limit is the stiffest conservative mode, the yaw stick
mode on the corners' stick springs: omega h = 0.32 at 0.1 ms (stable below 2); the pitch mode on the deck contact
has 0.12.

The flat state (``cargo6dof_params.state_names``: rigid body, slip path, previous platform velocity, anchors and
contact states) is the whole state, so FMI get/set state is a copy of it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .cargo6dof_body import (
    euler_from_rotation,
    integrate_quaternion,
    quaternion_from_rotation_vector,
    quaternion_multiply,
)
from .cargo6dof_contact import SLIP, STICK
from .cargo6dof_forces import Evaluation, body_load_N, evaluate, force_model
from .cargo6dof_params import (
    I_ANCHORS,
    I_SLIP_PATH,
    I_V_P,
    I_V_PLATFORM_PREV,
    I_Z_P,
    INPUT_NAMES,
    N_INPUT,
    N_STATE,
    OMEGA,
    POS,
    QUAT,
    VEL,
    Cargo6DofParams,
    PlatformVertical,
    state_names,
    state_size,
)
from .errors import ParameterError, require_positive

_EQUILIBRIUM_TOL_N = 1e-6  # residual force of the static solve, N (N m for moments)


@dataclass(frozen=True)
class Cargo6DofOutputs:
    """What the cargo reports at one instant (SI; platform frame unless stated)."""

    displacement_m: np.ndarray  # (3,) of O' (upper-face centre) from its nominal position (0, 0, h)
    roll_rad: float
    pitch_rad: float
    yaw_rad: float
    z_cargo_m: float  # vertical displacement of the centre of mass about the static equilibrium, absolute (+ up)
    v_cargo_m_per_s: float  # its absolute vertical velocity (platform velocity + relative)
    rope_tensions_N: np.ndarray  # (6,)
    rope_lengths_m: np.ndarray  # (6,)
    max_tension_N: float
    max_tension_ratio: float  # max tension / S_p
    slack: bool  # some rope has T = 0
    overload: bool  # some rope has T > S_p
    contact_normal_N: np.ndarray  # (n,) at the contact points
    normal_force_total_N: float
    corner_lift_m: np.ndarray  # (4,) clearance of the bottom corners above the deck (0 when touching)
    max_corner_lift_m: float
    sliding_distance_m: float  # horizontal displacement of the bottom-face centre from its nominal position
    slip_path_m: float  # accumulated slip of the bottom face (mean over the loaded points) while in contact
    sliding: bool  # every loaded contact point slips (friction at its cone, anchor dragged), at least one loaded
    tipping: bool  # a corner has left the deck (unloaded, clearance > lift_threshold_m), another point bears load
    lift_off: bool  # a corner has left the deck (tipping or the whole cargo off the deck)
    contact_states: np.ndarray  # (n,) OPEN/STICK/SLIP of each contact point (last substep's return map)
    kinetic_energy_J: float  # relative to the platform, m v^2 / 2 + omega^T I omega / 2
    force_on_platform_N: np.ndarray  # (3,) total force of ropes and contact on the platform
    force_on_platform_dynamic_N: float  # its z component minus the static value (-m g): + up, perturbation
    moment_on_platform_Nm: np.ndarray  # (3,) moment of those forces about the platform origin O


class Cargo6Dof:
    """Rigid cargo with six degrees of freedom on six tension-only ropes and the deck (see the module docstrings)."""

    def __init__(self, params: Cargo6DofParams) -> None:
        if not isinstance(params, Cargo6DofParams):
            raise ParameterError("params", params, "a Cargo6DofParams")
        self.params = params
        self.model = force_model(params)
        inertia = self.model.inertia_kg_m2
        self.mass_matrix = np.diag([params.m_cargo_kg] * 3 + list(inertia))
        self.n_points = params.n_contact_points
        self.n_state = state_size(self.n_points)
        self.state_names = state_names(self.n_points)
        self._anchors = slice(I_ANCHORS, I_ANCHORS + 2 * self.n_points)
        self._states = slice(I_ANCHORS + 2 * self.n_points, self.n_state)
        self._equilibrium = self.relaxed_friction(self._solve_equilibrium())

    # ----------------------------------------------------------------------------------------------- state
    def nominal_state(self) -> np.ndarray:
        """The nominal pose at rest: O' at (0, 0, h), R = I (the bottom face exactly at deck height)."""
        x = np.zeros(self.n_state)
        x[POS] = self.params.geometry.nominal_position_m + self.model.com_in_cargo_frame_m
        x[QUAT] = (1.0, 0.0, 0.0, 0.0)
        return self.relaxed_friction(x)

    def anchors_m(self, x: np.ndarray) -> np.ndarray:
        """The stick anchors (n, 2) of the state ``x`` (a view), m."""
        return x[self._anchors].reshape(self.n_points, 2)

    def contact_states(self, x: np.ndarray) -> np.ndarray:
        """The contact states (n,) of ``x`` (OPEN 0, STICK 1, SLIP 2; ``cargo6dof_contact``)."""
        return x[self._states]

    def relaxed_friction(self, x: np.ndarray) -> np.ndarray:
        """``x`` (the whole state, or its rigid-body part of 15 floats) with every stick anchor at its contact
        point (no stick-spring force) and the contact states of that pose (STICK where loaded, else OPEN)."""
        x = np.asarray(x, dtype=float)
        out = np.zeros(self.n_state)
        out[:N_STATE] = x[:N_STATE]
        ev = evaluate(self.model, out[POS], out[QUAT], out[VEL], out[OMEGA], np.zeros(3))
        out[self._anchors] = ev.contact_positions_m[:, :2].ravel()
        out[self._states] = np.where(ev.contact_normal_N > 0.0, STICK, 0.0)
        return out

    def initial_state(self) -> np.ndarray:
        """The static equilibrium at rest under gravity and pretension (zero inputs); see :meth:`static_equilibrium`."""
        return self._equilibrium.copy()

    def static_equilibrium(self) -> np.ndarray:
        """State at rest where ropes, contact and gravity balance (residual < 1e-6 N), zero inputs.

        With contact the bottom face sinks by ~ (m g + sum T_0 u_iz) / k into the deck (0.079 mm by default); without
        contact and without gravity the nominal pose is returned if the ropes alone have no equilibrium nearby.
        """
        return self._equilibrium.copy()

    def _solve_equilibrium(self) -> np.ndarray:
        x = np.zeros(N_STATE)
        x[POS] = self.params.geometry.nominal_position_m + self.model.com_in_cargo_frame_m
        x[QUAT] = (1.0, 0.0, 0.0, 0.0)
        load = body_load_N(self.model, np.zeros(N_INPUT), 0.0)
        if self.model.contact_law is not None:
            rope_down = -evaluate(self.model, x[POS], x[QUAT], np.zeros(3), np.zeros(3), np.zeros(3)).q_generalized[2]
            x[2] -= (rope_down - load[2]) / self.params.contact_stiffness_N_per_m
        best = x.copy()
        for _ in range(30):
            residual = self._static_residual(x, load)
            if np.max(np.abs(residual)) < _EQUILIBRIUM_TOL_N:
                return x
            jac = np.empty((6, 6))
            for k in range(6):  # forward differences, 1e-9 m / rad (contact springs ~4e8 N/m: 0.4 N per step)
                jac[:, k] = (self._static_residual(_perturbed(x, k, 1e-9), load) - residual) / 1e-9
            try:
                delta = np.linalg.solve(jac, -residual)
            except np.linalg.LinAlgError:
                return best
            scale = min(1.0, 1e-3 / max(1e-300, float(np.max(np.abs(delta)))))
            x = _perturbed_vector(x, scale * delta)
            best = x
        if self.model.contact_law is None:
            return self.nominal_state()[:N_STATE]
        return best

    def _static_residual(self, x: np.ndarray, load: np.ndarray) -> np.ndarray:
        ev = evaluate(self.model, x[POS], x[QUAT], np.zeros(3), np.zeros(3), load)
        out = ev.q_generalized.copy()
        out[3:] = ev.rotation @ out[3:]  # platform-frame moment, to pair with platform-frame rotations
        return out

    # ------------------------------------------------------------------------------------------------ step
    def substeps(self, dt_s: float) -> int:
        """Number of equal internal substeps for a step of ``dt_s``."""
        return max(1, math.ceil(dt_s / self.params.max_substep_s * (1.0 - 1e-12)))

    def vertical_acceleration_m_per_s2(self, x: np.ndarray, u: np.ndarray, dt_s: float) -> float:
        """The platform's vertical acceleration used over the step (``PlatformVertical``)."""
        if self.params.platform_vertical is PlatformVertical.VELOCITY_DIFFERENCE:
            return (float(u[I_V_P]) - float(x[I_V_PLATFORM_PREV])) / dt_s
        return float(u[2])

    def step(self, x: np.ndarray, u: np.ndarray, dt_s: float) -> np.ndarray:
        """Advance the flat state ``x`` by ``dt_s`` with the flat inputs ``u`` held; returns the new state."""
        x = _check_vector("x", x, self.n_state, self.state_names)
        u = _check_vector("u", u, N_INPUT, INPUT_NAMES)
        dt = require_positive("dt_s", dt_s, "s")
        n = self.substeps(dt)
        h = dt / n
        load = body_load_N(self.model, u, self.vertical_acceleration_m_per_s2(x, u, dt))
        pos, quat = x[POS].copy(), x[QUAT].copy()
        nu = np.concatenate([x[VEL], x[OMEGA]])
        anchors = self.anchors_m(x).copy()
        states = self.contact_states(x).copy()
        mass = self.mass_matrix
        slip_path = float(x[I_SLIP_PATH])
        model = self.model
        for _ in range(n):
            ev = evaluate(model, pos, quat, nu[:3], nu[3:], load, anchors_m=anchors)
            nu = nu + np.linalg.solve(mass - 0.5 * h * ev.d_generalized, 0.5 * h * ev.q_generalized)
            pos = pos + h * nu[:3]
            quat = integrate_quaternion(quat, nu[3:], h)
            ev = evaluate(model, pos, quat, nu[:3], nu[3:], load, anchors_m=anchors, map_anchors=True)
            anchors, states = ev.anchors_m, ev.contact_states
            slip_path += ev.slip_m
            nu = nu + np.linalg.solve(mass - 0.5 * h * ev.d_generalized, 0.5 * h * ev.q_generalized)
        out = np.empty(self.n_state)
        out[POS], out[QUAT], out[VEL], out[OMEGA] = pos, quat, nu[:3], nu[3:]
        out[I_SLIP_PATH] = slip_path
        out[I_V_PLATFORM_PREV] = u[I_V_P]
        out[self._anchors] = anchors.ravel()
        out[self._states] = states
        return out

    # --------------------------------------------------------------------------------------------- outputs
    def evaluate(self, x: np.ndarray, u: np.ndarray, a_vertical_m_per_s2: float | None = None) -> Evaluation:
        """One force evaluation at state ``x`` and inputs ``u`` (vertical acceleration from ``u`` unless given)."""
        a_z = float(u[2]) if a_vertical_m_per_s2 is None else float(a_vertical_m_per_s2)
        anchors = self.anchors_m(x) if x.shape[0] == self.n_state else None
        return evaluate(self.model, x[POS], x[QUAT], x[VEL], x[OMEGA], body_load_N(self.model, u, a_z),
                        anchors_m=anchors)

    def outputs(self, x: np.ndarray, u: np.ndarray) -> Cargo6DofOutputs:
        """Pose, ropes, contact, flags, energy and the force on the platform at state ``x``, inputs ``u``."""
        x = _check_vector("x", x, self.n_state, self.state_names)
        u = _check_vector("u", u, N_INPUT, INPUT_NAMES)
        p, model = self.params, self.model
        ev = self.evaluate(x, u)
        r = ev.rotation
        origin = x[POS] - r @ model.com_in_cargo_frame_m
        roll, pitch, yaw = euler_from_rotation(r)
        corners_z = x[POS][2] + (model.corners_m @ r.T)[:, 2]
        lift = np.maximum(corners_z, 0.0)
        corner_normal = ev.contact_normal_N[model.corner_indices]
        lifted = bool(np.any((corner_normal == 0.0) & (corners_z > p.lift_threshold_m)))
        loaded = ev.contact_normal_N > 0.0
        states = self.contact_states(x)
        bottom = x[POS] + r @ np.array([0.0, 0.0, model.com_in_cargo_frame_m[2]])
        tensions = ev.rope_tensions_N
        max_tension = float(np.max(tensions))
        omega = x[OMEGA]
        force_platform = -(ev.rope_forces_N.sum(axis=0) + ev.contact_forces_N.sum(axis=0))
        # reactions: rope i pulls the platform at B_i with -f_i, the deck gets -F_j at the contact point j
        contact_points = x[POS] + model.contact_points_m @ r.T
        moment_platform = -(
            np.cross(model.rope_anchors_platform_m, ev.rope_forces_N).sum(axis=0)
            + np.cross(contact_points, ev.contact_forces_N).sum(axis=0)
        )
        return Cargo6DofOutputs(
            displacement_m=origin - p.geometry.nominal_position_m,
            roll_rad=roll,
            pitch_rad=pitch,
            yaw_rad=yaw,
            z_cargo_m=float(u[I_Z_P]) + float(x[2] - self._equilibrium[2]),
            v_cargo_m_per_s=float(u[I_V_P]) + float(x[VEL][2]),
            rope_tensions_N=tensions,
            rope_lengths_m=ev.rope_lengths_m,
            max_tension_N=max_tension,
            max_tension_ratio=max_tension / p.rope_strength_N,
            slack=bool(np.any(tensions <= 0.0)),
            overload=bool(np.any(tensions > p.rope_strength_N)),
            contact_normal_N=ev.contact_normal_N,
            normal_force_total_N=float(np.sum(ev.contact_normal_N)),
            corner_lift_m=lift,
            max_corner_lift_m=float(np.max(lift)),
            sliding_distance_m=math.hypot(float(bottom[0]), float(bottom[1])),
            slip_path_m=float(x[I_SLIP_PATH]),
            sliding=bool(np.any(states == SLIP) and not np.any(states == STICK)),
            tipping=lifted and bool(np.any(loaded)),
            lift_off=lifted,
            kinetic_energy_J=0.5 * p.m_cargo_kg * float(x[VEL] @ x[VEL])
            + 0.5 * float(omega @ (model.inertia_kg_m2 * omega)),
            force_on_platform_N=force_platform,
            force_on_platform_dynamic_N=float(force_platform[2]) + p.m_cargo_kg * p.g_m_per_s2,
            moment_on_platform_Nm=moment_platform,
            contact_states=states.copy(),
        )


def _perturbed(x: np.ndarray, k: int, step: float) -> np.ndarray:
    delta = np.zeros(6)
    delta[k] = step
    return _perturbed_vector(x, delta)


def _perturbed_vector(x: np.ndarray, delta: np.ndarray) -> np.ndarray:
    """State with the centre of mass moved by delta[:3] (m) and rotated by delta[3:] (rad, platform frame, left)."""
    out = x.copy()
    out[POS] = x[POS] + delta[:3]
    q = quaternion_multiply(quaternion_from_rotation_vector(delta[3:]), x[QUAT])
    out[QUAT] = q / math.sqrt(float(q @ q))
    return out


def _check_vector(name: str, value: np.ndarray, size: int, names: tuple[str, ...]) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    if arr.shape != (size,):
        raise ParameterError(name, f"array of shape {arr.shape}", f"shape ({size},): {', '.join(names)}")
    bad = np.flatnonzero(~np.isfinite(arr))
    if bad.size:
        raise ParameterError(f"{name}[{names[bad[0]]}]", float(arr[bad[0]]), "finite")
    if name == "x" and not 0.5 < float(arr[QUAT] @ arr[QUAT]) < 2.0:
        raise ParameterError("x[q_w..q_z]", arr[QUAT].tolist(), "a unit quaternion (|q|^2 in (0.5, 2))")
    return arr


__all__ = ["Cargo6DofOutputs", "Cargo6Dof"]
