"""Geometry of the 6-SPS cargo securing system (paper Eq. 1-8, Fig. 3, Table 1).

Frames
------
* ``O-XYZ`` (platform frame): origin on the deck, under the centre of the cargo; X along the truck (forward), Y to
  the left, Z up. The platform securing points ``B_i`` lie in the deck plane ``z = 0`` (Eq. 4).
* ``O'-X'Y'Z'`` (cargo frame): origin at the centre of the cargo's UPPER face; axes parallel to ``O-XYZ`` at the
  nominal pose. The cargo securing points ``b_i`` lie in the upper face ``z' = 0`` (Eq. 3).

Pose and rotation convention (Eq. 2)
------------------------------------
The pose of the cargo is ``(x, y, z, roll, pitch, yaw)``: the position ``p`` of ``O'`` in ``O`` and intrinsic
Z-Y'-X'' (yaw-pitch-roll, Tait-Bryan) angles::

    R = Rz(yaw) @ Ry(pitch) @ Rx(roll),     T = [[R, p], [0, 0, 0, 1]]          (Eq. 2)

so a point with cargo coordinates ``b`` is at ``R b + p`` in the platform frame (Eq. 1). At the nominal pose
``p = (0, 0, h)`` and ``R = I``.

Rope vectors (Eq. 5-7)
----------------------
``l_i = R b_i + p - B_i`` points from the deck anchor ``B_i`` to the cargo anchor ``b_i``; its length is
``L_i = |l_i|`` (Eq. 6-7), its unit vector ``u_i = l_i / L_i`` and its angle to the platform (deck plane)
``gamma_i = arcsin(l_iz / L_i)``.

Securing points (Eq. 3-4)
-------------------------
Eq. 3 puts ``b_1,3,4,6`` on the circumscribed circle of the upper face (radius ``r``, azimuth ``alpha_2``), i.e. at
the top corners ``(+-l/2, +-d/2, 0)``, and ``b_2,5 = (0, +-d/2, 0)``. Eq. 4 puts ``B_1,3,4,6`` on the circumscribed
circle of the platform (radius ``R``, azimuth ``alpha_1``); with the gaps ``d_1, d_2`` "between the cargo and the
platform in X and Y" these are the platform corners ``(+-(l/2 + d_1), +-(d/2 + d_2), 0)``, and Eq. 4 states
``B_2,5 = (0, +-(d/2 + d_2), 0)`` explicitly. Numbering as Eq. 3: 1 (+x,+y), 2 (0,+y), 3 (-x,+y), 4 (-x,-y),
5 (0,-y), 6 (+x,-y). So a corner rope spans ``(d_1, d_2, h)`` and a middle rope ``(0, d_2, h)``::

    l'^2 = d_1^2 + d_2^2 + h^2,      l''^2 = d_2^2 + h^2.

Default geometry: what Table 1 and Eq. 8 fix, and what they do not
-------------------------------------------------------------------
* Table 1 (``l' = 916.254 mm``, ``l'' = 826.480 mm``) fixes ``d_1 = sqrt(l'^2 - l''^2) = 395.540 mm`` alone.
* ``gamma_1 = arcsin(h / l_6) = 40.5 deg`` (Eq. 8, printed to 0.1 deg) fixes ``h`` to 594.45 ... 595.67 mm; we take
  the round ``h = 595 mm`` (``gamma_1 = 40.495 deg``). Then ``d_2 = sqrt(l''^2 - h^2) = 573.624 mm``.
  ``d_1`` and ``d_2`` are stored to 0.1 um, which reproduces Table 1 to better than 0.001 mm.
* The cargo length and width do not enter Table 1 (only the gaps do). We choose ``l = 3.4 m``, ``d = 0.95 m``:
  the anchors ``B_1,3,4,6`` are then the corners of a 4.191 m x 2.097 m deck, i.e. the common 4.2 m x 2.1 m cargo
  bed of a Chinese light truck such as the paper's FAW Jiefang (the paper gives no deck size), and the 3 t cargo of
  Table 3 has a plausible mean density of 3000 / (3.4 * 0.95 * 0.595) = 1561 kg/m^3 (a loaded crate or machine).

The other two angles of Eq. 8 (residuals against the paper)
------------------------------------------------------------
* Rope 2's vertical rise is also ``h``, so its angle to the platform is ``arcsin(h / l_2) = 46.05 deg``. The paper's
  formula ``gamma_2 = arcsin(d_2 / l_2)`` gives 43.95 deg with the same geometry: that is the angle between rope 2
  and the VERTICAL (``90 - 46.05``), not to the platform. Neither equals the printed 41.7 deg: ``arcsin(x / l_2) =
  41.7 deg`` needs ``x = 549.8 mm``, i.e. a design gap ``d_2 ~ 550 mm``, which contradicts Table 1 + gamma_1
  (``d_2 = 573.6 mm``; the 0.1 deg rounding of gamma_1 moves it by only +-0.7 mm). With ``d_2 = 550 mm`` and
  ``l_2 = 826.48 mm`` the rise would be 616.9 mm and gamma_1 = 42.3 deg, not 40.5 deg.
* ``gamma_3 = arccos(d_1 / (l_1 cos gamma_1))`` (azimuth of rope 1's horizontal projection from the X axis) comes
  out as 55.41 deg (55.38 ... 55.44 over gamma_1's rounding), not 54.9 deg. The printed value needs
  ``d_1 = 400.6 mm`` (with gamma_1 = 40.5 deg), a design gap of ~400 mm, whereas Table 1 fixes ``d_1 = 395.54 mm``.
  So the paper's gamma_2 and gamma_3 were evidently computed from round design gaps (~400 mm, ~550 mm) that do not
  reproduce its own Table 1; we keep Table 1 (and gamma_1) and report the angles it implies.
  :func:`paper_eq8_angles_rad` evaluates Eq. 8 literally on any geometry.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .declared import fmu
from .errors import ParameterError, require_positive

N_ROPES = 6

# Smallest rope length accepted (m): a shorter rope has no defined direction.
MIN_ROPE_LENGTH_M = 1e-9


class DegenerateRopeError(ParameterError):
    """A pose puts a cargo securing point on its deck anchor (rope length ~ 0, direction undefined)."""

    def __init__(self, rope_index: int, length_m: float, pose: tuple[float, ...]) -> None:
        names = ("x_m", "y_m", "z_m", "roll_rad", "pitch_rad", "yaw_rad")
        pose_text = ", ".join(f"{name}={value:.6g}" for name, value in zip(names, pose))
        self.rope_index = rope_index
        self.pose = pose
        super().__init__(
            f"length of rope {rope_index + 1} at pose ({pose_text})", length_m, f"> {MIN_ROPE_LENGTH_M:g}", "m"
        )


@dataclass(frozen=True)
class SecuringGeometry:
    """Cargo and platform securing points of the 6-SPS securing model (Fig. 3, Eq. 3-4). Lengths in m.

    cargo_length_m (l, along X), cargo_width_m (d, along Y), cargo_height_m (h), gap_x_m (d_1), gap_y_m (d_2).
    """

    cargo_length_m: float = field(metadata=fmu(
        "cargo_length", "m", "Cargo length l along the truck.", min=1e-3, max=100.0))
    cargo_width_m: float = field(metadata=fmu(
        "cargo_width", "m", "Cargo width d across the truck.", min=1e-3, max=100.0))
    cargo_height_m: float = field(metadata=fmu(
        "cargo_height", "m", "Cargo height h (rise of every rope).", min=1e-3, max=100.0))
    gap_x_m: float = field(metadata=fmu(
        "gap_x", "m", "Gap d1 between cargo and platform anchors along the truck.", min=0.0, max=100.0))
    gap_y_m: float = field(metadata=fmu(
        "gap_y", "m", "Gap d2 between cargo and platform anchors across the truck.", min=0.0, max=100.0))

    def __post_init__(self) -> None:
        require_positive("cargo_length_m", self.cargo_length_m, "m")
        require_positive("cargo_width_m", self.cargo_width_m, "m")
        require_positive("cargo_height_m", self.cargo_height_m, "m")
        # A zero gap is allowed (vertical rope in that plane); the rope still has length h > 0.
        for name in ("gap_x_m", "gap_y_m"):
            value = float(getattr(self, name))
            if not (value >= 0.0 and math.isfinite(value)):
                raise ParameterError(name, getattr(self, name), ">= 0 and finite", "m")

    @property
    def anchors_cargo_m(self) -> np.ndarray:
        """(6, 3) cargo securing points b_i in the cargo frame O' (Eq. 3), m."""
        hl, hd = 0.5 * self.cargo_length_m, 0.5 * self.cargo_width_m
        return np.array(
            [[hl, hd, 0.0], [0.0, hd, 0.0], [-hl, hd, 0.0], [-hl, -hd, 0.0], [0.0, -hd, 0.0], [hl, -hd, 0.0]]
        )

    @property
    def anchors_platform_m(self) -> np.ndarray:
        """(6, 3) platform securing points B_i in the platform frame O (Eq. 4), m."""
        px = 0.5 * self.cargo_length_m + self.gap_x_m
        py = 0.5 * self.cargo_width_m + self.gap_y_m
        return np.array(
            [[px, py, 0.0], [0.0, py, 0.0], [-px, py, 0.0], [-px, -py, 0.0], [0.0, -py, 0.0], [px, -py, 0.0]]
        )

    @property
    def nominal_position_m(self) -> np.ndarray:
        """Position (0, 0, h) of O' in O at the nominal pose, m."""
        return np.array([0.0, 0.0, self.cargo_height_m])

    @property
    def nominal_transform(self) -> np.ndarray:
        """Homogeneous transform (4, 4) of the nominal pose (R = I, p = (0, 0, h))."""
        return homogeneous_transform(0.0, 0.0, self.cargo_height_m, 0.0, 0.0, 0.0)

    @property
    def platform_length_m(self) -> float:
        """Deck length spanned by the corner anchors, l + 2 d_1, m."""
        return self.cargo_length_m + 2.0 * self.gap_x_m

    @property
    def platform_width_m(self) -> float:
        """Deck width spanned by the corner anchors, d + 2 d_2, m."""
        return self.cargo_width_m + 2.0 * self.gap_y_m


# Table 1 of the paper (mm): l' (ropes 1, 3, 4, 6) and l'' (ropes 2, 5).
TABLE1_CORNER_ROPE_LENGTH_M = 0.916254
TABLE1_MIDDLE_ROPE_LENGTH_M = 0.826480
PAPER_GAMMA_1_DEG = 40.5
PAPER_GAMMA_2_DEG = 41.7
PAPER_GAMMA_3_DEG = 54.9

# Default geometry (see the module docstring): h = 595 mm (gamma_1 = 40.495 deg), d_1 = sqrt(l'^2 - l''^2),
# d_2 = sqrt(l''^2 - h^2), both to 0.1 um; l, d from a 4.2 m x 2.1 m light-truck deck.
DEFAULT_CARGO_LENGTH_M = 3.4
DEFAULT_CARGO_WIDTH_M = 0.95
DEFAULT_CARGO_HEIGHT_M = 0.595
DEFAULT_GAP_X_M = 0.3955404
DEFAULT_GAP_Y_M = 0.5736237


def default_geometry() -> SecuringGeometry:
    """The documented default geometry that reproduces Table 1 and gamma_1 = 40.5 deg (see module docstring)."""
    return SecuringGeometry(
        cargo_length_m=DEFAULT_CARGO_LENGTH_M,
        cargo_width_m=DEFAULT_CARGO_WIDTH_M,
        cargo_height_m=DEFAULT_CARGO_HEIGHT_M,
        gap_x_m=DEFAULT_GAP_X_M,
        gap_y_m=DEFAULT_GAP_Y_M,
    )


def rotation_matrix(roll_rad: float, pitch_rad: float, yaw_rad: float) -> np.ndarray:
    """R = Rz(yaw) Ry(pitch) Rx(roll) (3, 3): rotation part d_ij of Eq. 2. Angles in rad."""
    cr, sr = math.cos(roll_rad), math.sin(roll_rad)
    cp, sp = math.cos(pitch_rad), math.sin(pitch_rad)
    cy, sy = math.cos(yaw_rad), math.sin(yaw_rad)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def homogeneous_transform(
    x_m: float, y_m: float, z_m: float, roll_rad: float, pitch_rad: float, yaw_rad: float
) -> np.ndarray:
    """Homogeneous transform T (4, 4) from the cargo frame O' to the platform frame O (Eq. 2).

    ``T = [[R, p], [0, 0, 0, 1]]`` with ``R = Rz(yaw) Ry(pitch) Rx(roll)`` and ``p = (x, y, z)`` in m.
    """
    values = {"x_m": x_m, "y_m": y_m, "z_m": z_m, "roll_rad": roll_rad, "pitch_rad": pitch_rad, "yaw_rad": yaw_rad}
    for name, value in values.items():
        if not math.isfinite(float(value)):
            raise ParameterError(name, value, "finite", "rad" if name.endswith("rad") else "m")
    t = np.eye(4)
    t[:3, :3] = rotation_matrix(float(roll_rad), float(pitch_rad), float(yaw_rad))
    t[:3, 3] = (float(x_m), float(y_m), float(z_m))
    return t


def pose_from_transform(transform: np.ndarray) -> tuple[float, float, float, float, float, float]:
    """Inverse of :func:`homogeneous_transform`: (x_m, y_m, z_m, roll_rad, pitch_rad, yaw_rad), |pitch| <= pi/2."""
    t = np.asarray(transform, dtype=float)
    r = t[:3, :3]
    pitch = -math.asin(max(-1.0, min(1.0, r[2, 0])))
    roll = math.atan2(r[2, 1], r[2, 2])
    yaw = math.atan2(r[1, 0], r[0, 0])
    return float(t[0, 3]), float(t[1, 3]), float(t[2, 3]), roll, pitch, yaw


def _check_transform(transform: np.ndarray) -> np.ndarray:
    t = np.asarray(transform, dtype=float)
    if t.shape != (4, 4):
        raise ParameterError("transform", f"array of shape {t.shape}", "a (4, 4) homogeneous transform")
    if not np.all(np.isfinite(t)):
        raise ParameterError("transform", t.tolist(), "finite")
    r = t[:3, :3]
    if np.max(np.abs(r.T @ r - np.eye(3))) > 1e-6 or np.max(np.abs(t[3] - (0.0, 0.0, 0.0, 1.0))) > 0.0:
        raise ParameterError("transform", t.tolist(), "[[R, p], [0, 0, 0, 1]] with R orthonormal (|R^T R - I| <= 1e-6)")
    return t


def rope_vectors_m(geometry: SecuringGeometry, transform: np.ndarray) -> np.ndarray:
    """Rope vectors (6, 3) ``l_i = R b_i + p - B_i`` in the platform frame, from B_i to b_i (Eq. 5), m.

    Raises :class:`DegenerateRopeError` (a :class:`ParameterError`) if a rope length is <= 1e-9 m.
    """
    t = _check_transform(transform)
    vectors = geometry.anchors_cargo_m @ t[:3, :3].T + t[:3, 3] - geometry.anchors_platform_m
    lengths = np.sqrt(np.einsum("ij,ij->i", vectors, vectors))
    short = np.flatnonzero(lengths <= MIN_ROPE_LENGTH_M)
    if short.size:
        raise DegenerateRopeError(int(short[0]), float(lengths[short[0]]), pose_from_transform(t))
    return vectors


def rope_lengths_m(geometry: SecuringGeometry, transform: np.ndarray) -> np.ndarray:
    """Rope lengths (6,) ``L_i = |l_i|`` (Eq. 6-7), m."""
    vectors = rope_vectors_m(geometry, transform)
    return np.sqrt(np.einsum("ij,ij->i", vectors, vectors))


def rope_unit_vectors(geometry: SecuringGeometry, transform: np.ndarray) -> np.ndarray:
    """Unit vectors (6, 3) ``u_i = l_i / L_i``, from the deck anchor towards the cargo anchor (dimensionless)."""
    vectors = rope_vectors_m(geometry, transform)
    return vectors / np.sqrt(np.einsum("ij,ij->i", vectors, vectors))[:, None]


def rope_angles_to_platform_rad(geometry: SecuringGeometry, transform: np.ndarray) -> np.ndarray:
    """Angles (6,) between each rope and the deck plane, ``gamma_i = arcsin(l_iz / L_i)``, rad (+ cargo above)."""
    u = rope_unit_vectors(geometry, transform)
    return np.arcsin(np.clip(u[:, 2], -1.0, 1.0))


def rope_azimuths_rad(geometry: SecuringGeometry, transform: np.ndarray) -> np.ndarray:
    """Azimuths (6,) of each rope's horizontal projection from the +X axis, ``atan2(l_iy, l_ix)``, rad."""
    vectors = rope_vectors_m(geometry, transform)
    return np.arctan2(vectors[:, 1], vectors[:, 0])


def paper_eq8_angles_rad(geometry: SecuringGeometry) -> tuple[float, float, float]:
    """The paper's Eq. 8 evaluated literally at the nominal pose: (gamma_1, gamma_2, gamma_3) in rad.

    ``gamma_1 = arcsin(h / l_6)``, ``gamma_2 = arcsin(d_2 / l_2)`` (the angle of rope 2 to the VERTICAL, see the module
    docstring), ``gamma_3 = arccos(d_1 / (l_1 cos gamma_1))``.
    """
    lengths = rope_lengths_m(geometry, geometry.nominal_transform)
    gamma_1 = math.asin(geometry.cargo_height_m / lengths[5])
    gamma_2 = math.asin(geometry.gap_y_m / lengths[1])
    gamma_3 = math.acos(geometry.gap_x_m / (lengths[0] * math.cos(gamma_1)))
    return gamma_1, gamma_2, gamma_3


__all__ = [
    "N_ROPES",
    "MIN_ROPE_LENGTH_M",
    "DegenerateRopeError",
    "SecuringGeometry",
    "TABLE1_CORNER_ROPE_LENGTH_M",
    "TABLE1_MIDDLE_ROPE_LENGTH_M",
    "PAPER_GAMMA_1_DEG",
    "PAPER_GAMMA_2_DEG",
    "PAPER_GAMMA_3_DEG",
    "DEFAULT_CARGO_LENGTH_M",
    "DEFAULT_CARGO_WIDTH_M",
    "DEFAULT_CARGO_HEIGHT_M",
    "DEFAULT_GAP_X_M",
    "DEFAULT_GAP_Y_M",
    "default_geometry",
    "rotation_matrix",
    "homogeneous_transform",
    "pose_from_transform",
    "rope_vectors_m",
    "rope_lengths_m",
    "rope_unit_vectors",
    "rope_angles_to_platform_rad",
    "rope_azimuths_rad",
    "paper_eq8_angles_rad",
]
