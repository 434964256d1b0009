"""The 6-DOF cargo rebuilt in MuJoCo (an independent multibody engine), from the same parameter table.

What is built (:func:`mjcf`), all from a :class:`~cargo_cosim.physics.cargo6dof_params.Cargo6DofParams`:

* the cargo: a free body at the centre of mass with the box geom ``l x d x h``, mass m and the principal inertia of
  the parameter set (``<inertial>``, not MuJoCo's own geom inertia);
* the deck: a plane at z = 0 of the world (= the platform frame: the platform does not rotate; its acceleration
  ``a_P`` and tilt enter as the tilted gravity ``g_P - a_P``, exactly as the d'Alembert load of the FMU);
* six ropes: spatial tendons from the anchor b_i on the cargo to B_i on the deck, ``stiffness = EA / L_i0``,
  a dead band ``springlength = (0, L_i,slack)`` with ``L_i,slack = L_i0 (1 - T_0 / EA)`` (so the tendon pulls
  ``T_0 + EA/L_i0 (L_i - L_i0)`` above L_slack and nothing below: tension-only), ``damping = c_rope`` (MuJoCo's
  tendon damping also acts on a slack rope; the runs compared keep every rope taut);
* the contact: MuJoCo's box-plane collision (the four bottom corners, as the FMU's 2 x 2 grid), ``condim 3``,
  elliptic friction cone with ``mu`` of the parameter set. MuJoCo's contact is a soft constraint: at rest the force
  of a row is ``f = (a_ref - J a) / R`` with the reference ``a_ref = -b v - k imp r`` and the regulariser
  ``R = (1 - d) / d A_ii``. Chosen here: a small constant impedance ``d = 0.01`` (``solimp d0 = dmax``), so the
  normal rows behave as the FMU's penalty springs, statically and dynamically (the constraint adds 1 / (1 - d) = 1 %
  of inertia along the normal; with MuJoCo's usual d ~ 0.9 the corners' penetrations follow the unconstrained
  acceleration instead of the force, and the bounce rings at a tenth of its frequency); direct stiffness and
  damping (negative ``solref``) scaled so that each corner carries ``k_j`` N per m of penetration and ``c_j`` N per
  m/s, the FMU's deck (:func:`calibrate_contact`); and the hard stick from the friction-to-normal impedance ratio
  ``impratio = 1e7``: the friction rows' regulariser is ``R_n / 1e7`` (MuJoCo's friction constraints act on the
  slip velocity only, so a soft one creeps at ``v = R_t f_t / b``; here < 1e-9 m/s at 0.8 g braking, no creep
  measurable over the runs). Not the noslip post-processor: with four hard-stuck corners the friction
  distribution is indeterminate and MuJoCo's noslip iteration (PGS) drifts into internal forces that saturate the
  cones (onset 1 % early in a trial), and it leaves the main solver's normal forces, which assumed the soft
  friction, unchanged. There is no stick spring: MuJoCo's stick is rigid, the FMU's has the elastic pre-sliding
  displacement of its stick springs.
Contact state (:meth:`MujocoCargo.contact_state`): per contact, the normal force N and the tangential force f_t
of ``mj_contactForce``; a contact is at its friction cone when ``|f_t| >= (1 - 1e-6) mu N``. The cargo slides when
every contact is at its cone, the criterion of the FMU (every loaded corner slipping), without a speed threshold.

Time: MuJoCo's semi-implicit Euler at ``timestep = max_substep_s`` of the parameter set (0.1 ms), ``implicitfast``
for the velocity-dependent forces, the Newton solver to 1e-12.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional

import numpy as np

from ..physics.cargo6dof_forces import force_model
from ..physics.cargo6dof_params import Cargo6DofParams

IMPEDANCE = 0.01  # solimp dmin = dmax: constant impedance d (module docstring)
IMPRATIO = 1e7  # friction-to-normal impedance ratio: the friction rows' regulariser R_t = R_n / IMPRATIO
CONE_FRACTION = 1.0 - 1e-6  # |f_t| at or beyond this fraction of mu N: at the friction cone


def mujoco_available() -> Optional[str]:
    """None if MuJoCo imports, else the reason (for a skipped section or test)."""
    try:
        import mujoco  # noqa: F401
    except ImportError as exc:
        return f"MuJoCo is not installed ({exc}); pip install 'cargo-cosim[mujoco]'"
    return None


def _vec(v) -> str:
    return " ".join(repr(float(c)) for c in v)


def mjcf(params: Cargo6DofParams, contact_scale: float = 1.0) -> str:
    """The MJCF text of the cargo (module docstring). ``contact_scale`` multiplies the normal solref's stiffness
    and damping (:func:`calibrate_contact` finds it)."""
    model = force_model(params)
    g = params.geometry
    rope = params.rope
    n = params.n_contact_points
    if n != 4:
        raise ValueError(f"the MuJoCo cargo has MuJoCo's four box corners: contact_points_x/y must be 2 x 2, got {n}")
    k_point = float(params.contact_stiffness_N_per_m) / n
    c_point = float(params.contact_damping_Ns_per_m) / n
    inertia = params.principal_inertia_kg_m2
    com = model.com_in_cargo_frame_m
    com_nominal = g.nominal_position_m + com
    sites = "\n".join(f'      <site name="b{i + 1}" pos="{_vec(s)}" size="0.01"/>'
                      for i, s in enumerate(model.rope_points_m))
    world_sites = "\n".join(f'    <site name="B{i + 1}" pos="{_vec(b)}" size="0.01"/>'
                            for i, b in enumerate(model.rope_anchors_platform_m))
    tendons = []
    for i, (l0, k) in enumerate(zip(model.rest_lengths_m.tolist(), model.axial_stiffness_N_per_m.tolist())):
        slack = l0 * (1.0 - rope.pretension_N / rope.EA_N)
        tendons.append(
            f'    <spatial name="rope{i + 1}" stiffness="{k!r}" damping="{float(rope.damping_Ns_per_m)!r}" '
            f'springlength="0 {slack!r}">\n      <site site="b{i + 1}"/>\n      <site site="B{i + 1}"/>\n'
            '    </spatial>')
    tendon_text = "\n".join(tendons)
    return f"""<mujoco model="cargo6dof">
  <option timestep="{float(params.max_substep_s)!r}" integrator="implicitfast" cone="elliptic" solver="Newton"
          iterations="200" tolerance="1e-12" impratio="{IMPRATIO!r}"
          gravity="0 0 {-float(params.g_m_per_s2)!r}"/>
  <default>
    <geom condim="3" friction="{float(params.friction_coefficient)!r} 0 0" solimp="{IMPEDANCE} {IMPEDANCE} 0.001 0.5 2"
          solref="{-k_point * contact_scale!r} {-c_point * contact_scale!r}"/>
  </default>
  <worldbody>
    <geom name="deck" type="plane" size="10 10 0.1"/>
{world_sites}
    <body name="cargo" pos="{_vec(com_nominal)}">
      <freejoint name="cargo"/>
      <inertial pos="0 0 0" mass="{float(params.m_cargo_kg)!r}" diaginertia="{_vec(inertia)}"/>
      <geom name="box" type="box" size="{_vec([0.5 * g.cargo_length_m, 0.5 * g.cargo_width_m, 0.5 * g.cargo_height_m])}"
            mass="0" contype="1" conaffinity="1"/>
{sites}
    </body>
  </worldbody>
  <tendon>
{tendon_text}
  </tendon>
</mujoco>
"""


@dataclass(frozen=True)
class ContactState:
    """MuJoCo's contacts at one instant (world = platform frame)."""

    normal_N: np.ndarray  # (n,)
    tangential_N: np.ndarray  # (n, 2) in the world x, y
    at_cone: np.ndarray  # (n,) bool

    @property
    def sliding(self) -> bool:
        return bool(self.normal_N.size) and bool(np.all(self.at_cone))


class MujocoCargo:
    """The MuJoCo cargo: load with :func:`mjcf`, start at a given centre-of-mass pose, step under a load."""

    def __init__(self, params: Cargo6DofParams, contact_scale: Optional[float] = None) -> None:
        import mujoco

        self.params = params
        self._mj = mujoco
        self.contact_scale = calibrate_contact(params) if contact_scale is None else contact_scale
        self.model = mujoco.MjModel.from_xml_string(mjcf(params, self.contact_scale))
        self.data = mujoco.MjData(self.model)
        self._ten_k = self.model.tendon_stiffness.copy()
        self._ten_slack = self.model.tendon_lengthspring[:, 1].copy()
        self._ten_c = self.model.tendon_damping.copy()
        self._com = force_model(params).com_in_cargo_frame_m
        self._nominal_origin = params.geometry.nominal_position_m

    def reset(self, com_position_m: np.ndarray, quaternion: np.ndarray) -> None:
        """Start at rest with the centre of mass at ``com_position_m`` and attitude ``quaternion`` (w, x, y, z)."""
        self._mj.mj_resetData(self.model, self.data)
        self.data.qpos[:3] = com_position_m
        self.data.qpos[3:7] = quaternion
        self._mj.mj_forward(self.model, self.data)

    def set_load(self, a_longitudinal_m_per_s2: float = 0.0, a_lateral_m_per_s2: float = 0.0,
                 pitch_rad: float = 0.0, roll_rad: float = 0.0) -> None:
        """The platform's acceleration and tilt as gravity ``g_P - a_P`` (``cargo6dof_forces.body_load_N`` / m)."""
        g = self.params.g_m_per_s2
        g_p = -g * np.array([-math.sin(pitch_rad), math.cos(pitch_rad) * math.sin(roll_rad),
                             math.cos(pitch_rad) * math.cos(roll_rad)])
        self.model.opt.gravity[:] = g_p - np.array([a_longitudinal_m_per_s2, a_lateral_m_per_s2, 0.0])

    def settle(self, duration_s: float, damping_factor: float = 20.0) -> None:
        """Let the cargo find its rest under the current load for ``duration_s`` with the contact damping raised
        ``damping_factor`` times (MuJoCo's soft contact rings for long at its own impedance), then restore it."""
        damping = self.model.geom_solref[:, 1].copy()
        self.model.geom_solref[:, 1] = damping * damping_factor
        try:
            self.step(duration_s)
        finally:
            self.model.geom_solref[:, 1] = damping

    def step(self, duration_s: float) -> None:
        """Advance by ``duration_s`` in MuJoCo steps of ``timestep`` (load held)."""
        for _ in range(max(1, round(duration_s / self.model.opt.timestep))):
            self._mj.mj_step(self.model, self.data)

    # ------------------------------------------------------------------------------------------------- outputs
    def tensions_N(self) -> np.ndarray:
        """(6,) MuJoCo's tendon spring-damper forces: ``k (L - L_slack)`` above the dead band, plus damping."""
        stretch = np.maximum(self.data.ten_length - self._ten_slack, 0.0)
        return self._ten_k * stretch + self._ten_c * self.data.ten_velocity * (stretch > 0.0)

    def origin_displacement_m(self) -> np.ndarray:
        """(3,) displacement of O' (upper-face centre) from its nominal place (the FMU's x, y, z outputs)."""
        r = self.data.xmat[1].reshape(3, 3)
        return self.data.xpos[1] - r @ self._com - self._nominal_origin

    def bottom_displacement_m(self) -> float:
        """Horizontal displacement of the bottom-face centre from its nominal place (the FMU's sliding_distance)."""
        r = self.data.xmat[1].reshape(3, 3)
        bottom = self.data.xpos[1] + r @ np.array([0.0, 0.0, self._com[2]])
        return math.hypot(float(bottom[0]), float(bottom[1]))

    def contact_state(self) -> ContactState:
        """Normal and tangential forces of MuJoCo's contacts (``mj_contactForce``) and which are at the cone."""
        n = self.data.ncon
        normal, tangential = np.zeros(n), np.zeros((n, 2))
        out = np.zeros(6)
        for i in range(n):
            self._mj.mj_contactForce(self.model, self.data, i, out)
            frame = self.data.contact[i].frame.reshape(3, 3)  # rows: normal, tangent 1, tangent 2 (world)
            normal[i] = out[0]
            tangential[i] = (out[1] * frame[1] + out[2] * frame[2])[:2]
        size = np.sqrt(np.sum(tangential**2, axis=1))
        return ContactState(normal, tangential, size >= CONE_FRACTION * self.params.friction_coefficient * normal)


def _rest_penetration(params: Cargo6DofParams, scale: float, com: np.ndarray, quat: np.ndarray) -> tuple:
    cargo = MujocoCargo(params, contact_scale=scale)
    cargo.reset(com, quat)
    cargo.step(0.3)
    depth = -np.array([c.dist for c in cargo.data.contact[: cargo.data.ncon]])
    return cargo.contact_state().normal_N, depth


def calibrate_contact(params: Cargo6DofParams, tol: float = 1e-9) -> float:
    """Scale of the negative solref that makes MuJoCo's normal force per corner penetration equal to ``k_j`` of
    the parameter set, at the static equilibrium.

    MuJoCo's soft constraint at rest gives ``f = imp K r / R`` with ``K = s k_j / d^2`` (solref = -s k_j, -s c_j),
    ``imp = d`` and the regulariser ``R = (1 - d) / d A_ii`` (A_ii MuJoCo's approximate inverse inertia of the
    contact row), so ``s = R d`` makes ``f = k_j r`` and the damping ``c_j v``. That start is then corrected by a
    fixed-point iteration on the measured equilibrium (``s <- s k_j / (N_j / depth_j)``, mean over the corners).
    """
    import mujoco

    from ..physics.cargo6dof_model import Cargo6Dof

    x = Cargo6Dof(params).initial_state()
    k_point = params.contact_stiffness_N_per_m / params.n_contact_points
    probe = MujocoCargo(params, contact_scale=1.0)
    probe.reset(x[:3], x[3:7])
    mujoco.mj_forward(probe.model, probe.data)
    scale = float(probe.data.efc_R[0]) * IMPEDANCE
    for _ in range(20):
        normal, depth = _rest_penetration(params, scale, x[:3], x[3:7])
        measured = float(np.mean(normal / depth))
        new = scale * k_point / measured
        if abs(new / scale - 1.0) < tol:
            return new
        scale = new
    return scale


__all__ = ["mujoco_available", "mjcf", "ContactState", "MujocoCargo", "calibrate_contact"]
