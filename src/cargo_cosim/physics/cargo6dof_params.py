"""Parameters, state layout and input layout of the 6-DOF rigid cargo on six ropes and the deck (issue 7).

Frames (as ``securing_geometry``): the platform frame ``O-XYZ`` (origin on the deck under the cargo centre, X
forward, Y left, Z up, deck plane z = 0) moves with the vehicle; the cargo frame ``O'`` sits at the centre of the
cargo's UPPER face. The cargo's centre of mass (homogeneous box) is at ``(0, 0, -h/2)`` in ``O'``.

The dynamics are written in the platform frame, which is not inertial: the platform's acceleration ``a_P``
(longitudinal, lateral, vertical; platform-frame components) enters as the inertial (d'Alembert) force
``-m a_P`` at the centre of mass, gravity as ``m g_P`` with ``g_P = R_P^T (0, 0, -g)`` for a platform tilted by
``pitch`` (about +Y) and ``roll`` (about +X), ``R_P = Ry(pitch) Rx(roll)``. The platform's angular velocity and
acceleration are neglected (centrifugal ``w^2 r`` and Euler ``dw/dt x r`` terms): for pitch/roll rates of
0.1 rad/s and r ~ 2 m they are ~0.02 m/s^2, < 0.3 % of g. So pitch and roll act quasi-statically (tilt of g).

Flat state (``state_names(n)``, ``15 + 3 n`` floats for n contact points, complete for FMI get/set state):
``[x_c, y_c, z_c]`` centre of mass in O (m), ``[q_w, q_x, q_y, q_z]`` unit quaternion cargo -> platform,
``[vx_c, vy_c, vz_c]`` centre-of-mass velocity relative to the platform, platform components (m/s),
``[wx, wy, wz]`` angular velocity relative to the platform, CARGO-frame components (rad/s),
``slip_path`` accumulated slip of the bottom face while in contact (m; mean over the loaded contact points of
their anchors' travel, ``cargo6dof_contact``),
``v_platform_prev`` the platform's vertical velocity input of the previous step (m/s, used by
``PlatformVertical.VELOCITY_DIFFERENCE`` only) -- these 15 are ``STATE_NAMES``; then the friction state
(``cargo6dof_contact``): ``[anchor_x_j, anchor_y_j]`` for j = 1..n, the stick anchors of the contact points in the
deck plane (m, platform frame; index ``I_ANCHORS``), then ``contact_state_j`` for j = 1..n (0 open, 1 stick,
2 slip; the state of the last substep's return map).

Flat input (``INPUT_NAMES``, 7 floats): ``z_platform`` (m), ``v_platform`` (m/s), ``a_platform`` (m/s^2), vertical,
perturbations about the static equilibrium, + up; ``a_longitudinal``, ``a_lateral`` (m/s^2), the vehicle's
acceleration along +X (forward; braking is negative) and +Y (left; a left turn is positive); ``pitch_platform``,
``roll_platform`` (rad).
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field

import numpy as np

from .declared import fmu
from .errors import ParameterError, require_non_negative, require_positive
from .ropes import RopeParams, strength_N
from .securing_geometry import SecuringGeometry, default_geometry

STATE_NAMES = (
    "x_c", "y_c", "z_c", "q_w", "q_x", "q_y", "q_z", "vx_c", "vy_c", "vz_c", "wx", "wy", "wz",
    "slip_path", "v_platform_prev",
)  # fmt: skip
"""Order of the rigid-body part of the flat state vector (units in the module docstring)."""

N_STATE = len(STATE_NAMES)  # the rigid-body part; the whole state has state_size(n_points) floats
POS, QUAT, VEL, OMEGA = slice(0, 3), slice(3, 7), slice(7, 10), slice(10, 13)
I_SLIP_PATH, I_V_PLATFORM_PREV = 13, 14
I_ANCHORS = N_STATE  # first of the 2 n anchor coordinates, then the n contact states


def state_size(n_points: int) -> int:
    """Length of the flat state for ``n_points`` contact points: 15 + 2 n anchors + n contact states."""
    return N_STATE + 3 * n_points


def state_names(n_points: int) -> tuple[str, ...]:
    """Names of the whole flat state for ``n_points`` contact points (module docstring)."""
    anchors = tuple(f"anchor_{c}_{j}" for j in range(1, n_points + 1) for c in ("x", "y"))
    return STATE_NAMES + anchors + tuple(f"contact_state_{j}" for j in range(1, n_points + 1))


INPUT_NAMES = (
    "z_platform", "v_platform", "a_platform", "a_longitudinal", "a_lateral", "pitch_platform", "roll_platform",
)  # fmt: skip
"""Order of the flat input vector (m, m/s, m/s^2, m/s^2, m/s^2, rad, rad)."""

N_INPUT = len(INPUT_NAMES)
I_Z_P, I_V_P, I_A_P, I_A_X, I_A_Y, I_PITCH, I_ROLL = range(N_INPUT)

G_STANDARD_M_PER_S2 = 9.81  # EN 12195-1 uses g = 9.81 m/s^2


class PlatformVertical(enum.IntEnum):
    """Where the platform's vertical acceleration comes from (the FMU parameter's integer value).

    ACCELERATION: the ``a_platform`` input, held over the step (e.g. the vehicle's platform acceleration output).
    VELOCITY_DIFFERENCE: ``(v_platform - v_platform_prev) / dt`` over each step, for hosts that only deliver the
    platform's displacement and velocity (the 3-DOF cargo interface). It is exact on average (the relative velocity
    jump over a step equals the platform's velocity change) and lags the platform by half a step. Use it for a
    prescribed (one-way) platform motion only: in an explicit two-way coupling with the quarter vehicle the extra
    step of delay makes the loop unstable (measured at 1 ms with 1.5e9 N/m and even 5e8 N/m deck stiffness, and at
    0.5 ms), while ACCELERATION with the vehicle's ``a_platform`` output is stable at 1 ms.
    """

    ACCELERATION = 0
    VELOCITY_DIFFERENCE = 1


def box_inertia_kg_m2(m_kg: float, length_m: float, width_m: float, height_m: float) -> tuple[float, float, float]:
    """Principal moments of a homogeneous box about its centre, ``m/12 (d^2 + h^2, l^2 + h^2, l^2 + d^2)``, kg m^2."""
    k = m_kg / 12.0
    return (k * (width_m**2 + height_m**2), k * (length_m**2 + height_m**2), k * (length_m**2 + width_m**2))


@dataclass(frozen=True)
class Cargo6DofParams:
    """Parameters of the 6-DOF cargo model (SI). Defaults: the paper's 3 t cargo on the default 6-SPS geometry.

    m_cargo_kg: cargo mass (Table 3: 3 t). geometry, rope: the 6-SPS securing (``securing_geometry``, ``ropes``);
    the box dimensions are the geometry's. inertia_kg_m2: principal moments about the centre of mass along the cargo
    axes, or None for the homogeneous box. g_m_per_s2: gravity (9.81).
    contact_enabled: the bottom face touches the deck (False: the cargo hangs on its ropes only).
    contact_stiffness_N_per_m: total normal penalty stiffness of the bottom face, shared equally by the contact
    points. Default 1.5e9 N/m: under weight + pretension (119.15 kN with the defaults) the face sinks 0.079 mm
    (< 0.1 mm); the bounce / roll / pitch modes on it are at 113 / 166 / 192 Hz, i.e. omega h = 0.07 / 0.10 / 0.12 at
    the 0.1 ms internal step (stable below 2, Verlet phase error (omega h)^2 / 24 < 0.06 %). Not stiffer, because
    the explicit two-way coupling with the quarter vehicle (platform 4 t) is unstable when the cargo-platform
    contact frequency ``sqrt(k (1/m_cargo + 1/m_platform))`` times the communication step exceeds ~1.2: measured
    unstable at 4e9 N/m (1527 rad/s) and stable at 1.5e9 / 2e9 N/m (935 / 1080 rad/s) with a 1 ms step.
    contact_damping_ratio: damping of the bounce mode, ``c = 2 zeta sqrt(k m)`` shared by the points (0.1).
    contact_points_x, contact_points_y: grid of contact points on the bottom face (2 x 2 = the four corners).
    friction_coefficient: Coulomb mu (0.3, the paper's mu f_mu), static = kinetic.
    stick_stiffness_N_per_m: total tangential stiffness k_t of the stick springs (``cargo6dof_contact``), shared
    equally by the contact points. Default 1e10 N/m: the pre-sliding (elastic) displacement is 2.35 um at 0.8 g
    braking (the ropes take 9.4 N of the 23.5 kN through it and the pitch, +-5.2 N per corner rope) and 3.6 um at
    the sliding onset; the stiffest stick mode (yaw on the four
    corners, ``omega^2 = k_t sum r_j^2 / (n I_z)`` = k_t / 1000 kg m^2 -> 3162 rad/s) has omega h = 0.32 at the
    0.1 ms substep (explicit Verlet stable below 2).
    stick_damping_ratio: damping of the translational stick mode, ``c_t = 2 zeta_t sqrt(k_t m)`` shared by the
    points (0.5: a stick oscillation dies within a few periods of 3.4 ms; taken implicitly, so not a step limit).
    lift_threshold_m: clearance above which an unloaded corner counts as lifted (``tipping``/``lift_off``; 0: the
    corner's contact is open, i.e. it carries no normal force and is above the deck).
    rope_strength_N: overload threshold S_p (Eq. 11: 24.5 kN).
    max_substep_s: largest internal step (0.1 ms); platform_vertical: see :class:`PlatformVertical`.
    """

    m_cargo_kg: float = field(default=3000.0, metadata=fmu(
        "m_cargo", "kg", "Cargo mass m3 (homogeneous box).", min=1e-3, max=1e6, nominal=3e3))
    geometry: SecuringGeometry = field(default_factory=default_geometry)
    rope: RopeParams = field(default_factory=RopeParams)
    inertia_kg_m2: tuple[float, float, float] | None = None
    g_m_per_s2: float = G_STANDARD_M_PER_S2
    contact_enabled: bool = True
    contact_stiffness_N_per_m: float = field(default=1.5e9, metadata=fmu(
        "contact_stiffness", "N/m", "Total normal penalty stiffness of the bottom face on the deck.", min=1.0,
        max=1e13, nominal=4e9))
    contact_damping_ratio: float = field(default=0.1, metadata=fmu(
        "contact_damping", "1", "Damping ratio of the cargo's bounce mode on the deck contact.", min=0.0, max=10.0))
    contact_points_x: int = field(default=2, metadata=fmu(
        "contact_points_x", None, "Contact points along the bottom face's length (2 = corners).", min=2, max=50))
    contact_points_y: int = field(default=2, metadata=fmu(
        "contact_points_y", None, "Contact points across the bottom face's width (2 = corners).", min=2, max=50))
    friction_coefficient: float = 0.3
    stick_stiffness_N_per_m: float = field(default=1e10, metadata=fmu(
        "stick_stiffness", "N/m", "Total tangential stiffness of the friction's stick springs (shared by the "
        "contact points).", min=1.0, max=1e13, nominal=1e10))
    stick_damping_ratio: float = field(default=0.5, metadata=fmu(
        "stick_damping", "1", "Damping ratio of the cargo's translational mode on the stick springs.", min=0.0,
        max=10.0))
    lift_threshold_m: float = field(default=0.0, metadata=fmu(
        "lift_threshold", "m", "Clearance above the deck above which an unloaded corner counts as lifted (0: its "
        "contact is open).", min=0.0, max=1.0, nominal=1e-5))
    rope_strength_N: float = field(default_factory=strength_N)
    max_substep_s: float = field(default=1e-4, metadata=fmu(
        "max_substep", "s", "Largest internal integration step (the result does not depend on the communication "
        "step).", min=1e-7, max=1e-2, nominal=1e-4))
    platform_vertical: PlatformVertical = field(default=PlatformVertical.ACCELERATION, metadata=fmu(
        "platform_vertical", None, "Platform vertical acceleration from: 0 the a_platform input (connect it), 1 "
        "the change of v_platform over each step (prescribed platform motion only: unstable in an explicit "
        "two-way coupling)."))

    def __post_init__(self) -> None:
        require_positive("m_cargo_kg", self.m_cargo_kg, "kg")
        if not isinstance(self.geometry, SecuringGeometry):
            raise ParameterError("geometry", self.geometry, "a SecuringGeometry")
        if not isinstance(self.rope, RopeParams):
            raise ParameterError("rope", self.rope, "a RopeParams")
        if self.inertia_kg_m2 is not None:
            inertia = tuple(float(v) for v in self.inertia_kg_m2)
            if len(inertia) != 3 or not all(v > 0.0 and math.isfinite(v) for v in inertia):
                raise ParameterError("inertia_kg_m2", self.inertia_kg_m2, "None or 3 finite values > 0", "kg m^2")
            a, b, c = inertia
            if a > b + c or b > a + c or c > a + b:
                raise ParameterError("inertia_kg_m2", self.inertia_kg_m2, "satisfying the triangle inequality")
            object.__setattr__(self, "inertia_kg_m2", inertia)
        require_non_negative("g_m_per_s2", self.g_m_per_s2, "m/s^2")
        object.__setattr__(self, "contact_enabled", bool(self.contact_enabled))
        require_positive("contact_stiffness_N_per_m", self.contact_stiffness_N_per_m, "N/m")
        require_non_negative("contact_damping_ratio", self.contact_damping_ratio)
        for name in ("contact_points_x", "contact_points_y"):
            value = getattr(self, name)
            if isinstance(value, bool) or int(value) != value or not 2 <= int(value) <= 50:
                raise ParameterError(name, value, "an integer in [2, 50]")
            object.__setattr__(self, name, int(value))
        require_non_negative("friction_coefficient", self.friction_coefficient)
        require_positive("stick_stiffness_N_per_m", self.stick_stiffness_N_per_m, "N/m")
        require_non_negative("stick_damping_ratio", self.stick_damping_ratio)
        require_non_negative("lift_threshold_m", self.lift_threshold_m, "m")
        require_positive("rope_strength_N", self.rope_strength_N, "N")
        require_positive("max_substep_s", self.max_substep_s, "s")
        try:
            object.__setattr__(self, "platform_vertical", PlatformVertical(self.platform_vertical))
        except ValueError:
            raise ParameterError(
                "platform_vertical", self.platform_vertical, "0 (ACCELERATION) or 1 (VELOCITY_DIFFERENCE)"
            ) from None

    @property
    def principal_inertia_kg_m2(self) -> np.ndarray:
        """(3,) principal moments about the centre of mass (override or homogeneous box), kg m^2."""
        if self.inertia_kg_m2 is not None:
            return np.array(self.inertia_kg_m2)
        g = self.geometry
        return np.array(box_inertia_kg_m2(self.m_cargo_kg, g.cargo_length_m, g.cargo_width_m, g.cargo_height_m))

    @property
    def contact_damping_Ns_per_m(self) -> float:
        """Total normal damping of the bottom face ``2 zeta sqrt(k m)``, N s/m."""
        return 2.0 * self.contact_damping_ratio * math.sqrt(self.contact_stiffness_N_per_m * self.m_cargo_kg)

    @property
    def stick_damping_Ns_per_m(self) -> float:
        """Total tangential damping of the stick springs ``2 zeta_t sqrt(k_t m)``, N s/m."""
        return 2.0 * self.stick_damping_ratio * math.sqrt(self.stick_stiffness_N_per_m * self.m_cargo_kg)

    @property
    def n_contact_points(self) -> int:
        """Number of contact points of the bottom-face grid."""
        return self.contact_points_x * self.contact_points_y


def make_inputs(
    z_platform_m: float = 0.0,
    v_platform_m_per_s: float = 0.0,
    a_platform_m_per_s2: float = 0.0,
    a_longitudinal_m_per_s2: float = 0.0,
    a_lateral_m_per_s2: float = 0.0,
    pitch_platform_rad: float = 0.0,
    roll_platform_rad: float = 0.0,
) -> np.ndarray:
    """The flat input vector (``INPUT_NAMES`` order) from named values."""
    return np.array(
        [
            z_platform_m, v_platform_m_per_s, a_platform_m_per_s2, a_longitudinal_m_per_s2, a_lateral_m_per_s2,
            pitch_platform_rad, roll_platform_rad,
        ],
        dtype=float,
    )  # fmt: skip


__all__ = [
    "STATE_NAMES",
    "N_STATE",
    "I_ANCHORS",
    "state_size",
    "state_names",
    "INPUT_NAMES",
    "N_INPUT",
    "G_STANDARD_M_PER_S2",
    "PlatformVertical",
    "box_inertia_kg_m2",
    "Cargo6DofParams",
    "make_inputs",
]
