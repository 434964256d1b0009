"""Securing ropes (paper Eq. 9-11): material, pretension, tension-only tension law, strength, stiffness matrices.

Material (Eq. 9, Table 2): the initial modulus of polyester, 110 cN/dtex (mean of 79.2 ... 140), converts by
``1 cN/dtex = 98 rho MPa`` (rho = 1.38 g/cm^3) to ``E = 110 * 98 * 1.38 = 14876.4 MPa`` (~ 14.9 GPa).

Pretension (Eq. 10): ``T_0 = E A eps_0`` with ``A = 1e-4 m^2`` and ``eps_0 = 1.5 %``. With our exact E this is
``14876.4e6 * 1e-4 * 0.015 = 22314.6 N``; the paper's 22.34 kN uses the rounded ``E = 14.9 GPa`` (which gives
22350 N, so the printed 22.34 kN is itself rounded down). The rope is pretensioned AT the nominal pose: its rest
length is the nominal length ``L_i0`` (Table 1), and the tension law is

    T_i = max(0, T_0 + (E A / L_i0) (L_i - L_i0) + c_rope dL_i/dt)                                  [N]

(tension-only: a rope that would be compressed goes slack with T_i = 0).

Strength (Eq. 11): ``S_p = S g / (k_p k_r) = 5000 * 9.8 / (2 * 1) = 24.5 kN``.

Stiffness of one taut rope (force on the cargo anchor ``f_i = -T_i u_i``, ``u_i`` from deck to cargo)::

    K_i = -d f_i / d l_i = (dT/dL) u_i u_i^T + (T_i / L_i) (I - u_i u_i^T),   dT/dL = E A / L_i0          [N/m]

(elastic plus geometric term; at the nominal pose ``L_i = L_i0``). A slack rope contributes nothing.

6x6 spatial stiffness about the cargo reference point O' (position p, small rotation ``dphi`` applied in the
platform frame, ``R -> (I + [dphi]x) R``; with ``r_i = R b_i``, ``dl_i = dp - [r_i]x dphi``). The wrench on the cargo
is ``W = (sum f_i, sum r_i x f_i)``; differentiating,

    K = -dW/d(p, phi) = sum_i [[ K_i,          -K_i [r_i]x                           ],
                               [ [r_i]x K_i,   -[r_i]x K_i [r_i]x + T_i [u_i]x [r_i]x ]]

The last term is the geometric stiffness of the moment arm (from ``dr_i = dphi x r_i``); K is not symmetric away
from an equilibrium. At the nominal pose (R = I) small Euler angles (roll, pitch, yaw) equal ``dphi`` to first order.

Equivalent vertical stiffness: ``K_zz = sum_i (E A / L_i0) sin^2 gamma_i + (T_i / L_i) cos^2 gamma_i``. The issue's
4.34e6 N/m is the elastic part with the paper's rounded angles (40.5 deg for ropes 1, 3, 4, 6 and 41.7 deg for
ropes 2, 5) and E = 14.9 GPa (:func:`vertical_stiffness_paper_angles_N_per_m`). Our consistent geometry gives rope 2
an angle of 46.05 deg (not 41.7 deg, see ``securing_geometry``), so its ``sin^2`` is 0.518 instead of 0.442, and E is
14.876 GPa: elastic part 4.605e6 N/m, plus 8.2e4 N/m geometric (pretension) part = 4.687e6 N/m
(:func:`vertical_stiffness_N_per_m`). The paper's k3 = 8e4 N/m (Table 3) is ~54x (paper angles) to ~59x (ours)
lower; it is, by coincidence, about the size of the geometric part alone.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .errors import ParameterError, require_non_negative, require_positive
from .securing_geometry import (
    N_ROPES,
    TABLE1_CORNER_ROPE_LENGTH_M,
    TABLE1_MIDDLE_ROPE_LENGTH_M,
    SecuringGeometry,
    rope_vectors_m,
)

G_PAPER_M_PER_S2 = 9.8  # the paper's g (Eq. 11, Eq. 12)
CN_PER_DTEX_TO_MPA_PER_G_PER_CM3 = 98.0  # Eq. 9: 1 cN/dtex = 98 rho MPa, rho in g/cm^3


def polyester_modulus_Pa(modulus_cN_per_dtex: float = 110.0, density_g_per_cm3: float = 1.38) -> float:
    """Elastic modulus E = modulus * 98 * rho MPa (Eq. 9), returned in Pa. Default: 14876.4e6 Pa."""
    require_positive("modulus_cN_per_dtex", modulus_cN_per_dtex, "cN/dtex")
    require_positive("density_g_per_cm3", density_g_per_cm3, "g/cm^3")
    return modulus_cN_per_dtex * CN_PER_DTEX_TO_MPA_PER_G_PER_CM3 * density_g_per_cm3 * 1e6


@dataclass(frozen=True)
class RopeParams:
    """One securing rope type (all six ropes alike).

    E_Pa: elastic modulus (Eq. 9); A_m2: cross-section; pretension_strain: strain at the nominal pose (Eq. 10);
    damping_Ns_per_m: viscous damping along the rope (0 in the paper).
    """

    E_Pa: float = 14876.4e6
    A_m2: float = 1e-4
    pretension_strain: float = 0.015
    damping_Ns_per_m: float = 0.0

    def __post_init__(self) -> None:
        require_positive("E_Pa", self.E_Pa, "Pa")
        require_positive("A_m2", self.A_m2, "m^2")
        require_non_negative("pretension_strain", self.pretension_strain)
        require_non_negative("damping_Ns_per_m", self.damping_Ns_per_m, "N s/m")

    @property
    def EA_N(self) -> float:
        """Axial rigidity E A, N."""
        return self.E_Pa * self.A_m2

    @property
    def pretension_N(self) -> float:
        """Pretension T_0 = E A eps_0 (Eq. 10), N (22314.6 N by default)."""
        return self.EA_N * self.pretension_strain


def _as_lengths(name: str, values: np.ndarray) -> np.ndarray:
    arr = np.asarray(values, dtype=float)
    if arr.ndim != 1 or not np.all(np.isfinite(arr)) or np.any(arr <= 0.0):
        raise ParameterError(name, arr.tolist(), "a 1-D array of finite lengths > 0", "m")
    return arr


def rope_tensions_N(
    lengths_m: np.ndarray,
    rest_lengths_m: np.ndarray,
    rope: RopeParams,
    rate_m_per_s: np.ndarray | None = None,
) -> np.ndarray:
    """Tension-only tensions ``T_i = max(0, T_0 + EA/L_i0 (L_i - L_i0) + c dL_i/dt)``, N.

    ``rest_lengths_m`` are the lengths at which the rope carries exactly the pretension T_0 (the nominal lengths).
    """
    lengths = _as_lengths("lengths_m", lengths_m)
    rest = _as_lengths("rest_lengths_m", rest_lengths_m)
    if rest.shape != lengths.shape:
        raise ParameterError("rest_lengths_m", rest.tolist(), f"the same shape as lengths_m {lengths.shape}", "m")
    tension = rope.pretension_N + rope.EA_N / rest * (lengths - rest)
    if rate_m_per_s is not None and rope.damping_Ns_per_m > 0.0:
        tension = tension + rope.damping_Ns_per_m * np.asarray(rate_m_per_s, dtype=float)
    return np.maximum(tension, 0.0)


def strength_N(
    nominal_load_kg: float = 5000.0, k_p: float = 2.0, k_r: float = 1.0, g: float = G_PAPER_M_PER_S2
) -> float:
    """Rope strength ``S_p = S g / (k_p k_r)`` (Eq. 11), N. Paper: 5000 kg, k_p = 2, k_r = 1, g = 9.8 -> 24.5 kN."""
    require_positive("nominal_load_kg", nominal_load_kg, "kg")
    require_positive("k_p", k_p)
    require_positive("k_r", k_r)
    require_positive("g", g, "m/s^2")
    return nominal_load_kg * g / (k_p * k_r)


def rope_stiffness_matrices_N_per_m(
    unit_vectors: np.ndarray,
    lengths_m: np.ndarray,
    tensions_N: np.ndarray,
    rope: RopeParams,
    rest_lengths_m: np.ndarray | None = None,
) -> np.ndarray:
    """Per-rope stiffness (n, 3, 3) ``K_i = EA/L_i0 u u^T + T_i/L_i (I - u u^T)`` for taut ropes, 0 for slack, N/m.

    ``rest_lengths_m`` defaults to ``lengths_m`` (the nominal pose, where L_i = L_i0).
    """
    u = np.asarray(unit_vectors, dtype=float)
    lengths = _as_lengths("lengths_m", lengths_m)
    rest = lengths if rest_lengths_m is None else _as_lengths("rest_lengths_m", rest_lengths_m)
    tensions = np.asarray(tensions_N, dtype=float)
    if u.shape != (lengths.size, 3) or tensions.shape != lengths.shape or rest.shape != lengths.shape:
        raise ParameterError("unit_vectors", f"shape {u.shape}", f"shape ({lengths.size}, 3) matching lengths_m")
    if np.any(tensions < 0.0):
        raise ParameterError("tensions_N", tensions.tolist(), ">= 0 (ropes carry tension only)", "N")
    uu = np.einsum("ij,ik->ijk", u, u)
    taut = tensions > 0.0
    k_axial = np.where(taut, rope.EA_N / rest, 0.0)
    return k_axial[:, None, None] * uu + (tensions / lengths)[:, None, None] * (np.eye(3) - uu)


def rope_stiffness_matrix_N_per_m(
    unit_vectors: np.ndarray,
    lengths_m: np.ndarray,
    tensions_N: np.ndarray,
    rope: RopeParams,
    rest_lengths_m: np.ndarray | None = None,
) -> np.ndarray:
    """Translational stiffness (3, 3) of all ropes, ``sum_i K_i`` (see :func:`rope_stiffness_matrices_N_per_m`), N/m."""
    return rope_stiffness_matrices_N_per_m(unit_vectors, lengths_m, tensions_N, rope, rest_lengths_m).sum(axis=0)


def nominal_rest_lengths_m(geometry: SecuringGeometry) -> np.ndarray:
    """Rest lengths L_i0 (6,): the rope lengths at the nominal pose, where each rope carries T_0, m."""
    vectors = rope_vectors_m(geometry, geometry.nominal_transform)
    return np.sqrt(np.einsum("ij,ij->i", vectors, vectors))


def _rope_state(geometry: SecuringGeometry, transform: np.ndarray, rope: RopeParams, rest_lengths_m: np.ndarray | None,
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    vectors = rope_vectors_m(geometry, transform)
    lengths = np.sqrt(np.einsum("ij,ij->i", vectors, vectors))
    rest = nominal_rest_lengths_m(geometry) if rest_lengths_m is None else _as_lengths("rest_lengths_m", rest_lengths_m)
    tensions = rope_tensions_N(lengths, rest, rope)
    arms = geometry.anchors_cargo_m @ np.asarray(transform, dtype=float)[:3, :3].T
    return vectors / lengths[:, None], lengths, rest, tensions, arms


def rope_wrench_on_cargo(
    geometry: SecuringGeometry,
    transform: np.ndarray,
    rope: RopeParams,
    rest_lengths_m: np.ndarray | None = None,
) -> np.ndarray:
    """Wrench (6,) of the ropes on the cargo: force ``sum -T_i u_i`` (N) and moment about O' ``sum r_i x f_i`` (N m).

    Platform frame components; ``r_i = R b_i``; quasi-static (no rope damping). The platform gets the opposite force.
    """
    u, _, _, tensions, arms = _rope_state(geometry, transform, rope, rest_lengths_m)
    forces = -tensions[:, None] * u
    return np.concatenate([forces.sum(axis=0), np.cross(arms, forces).sum(axis=0)])


def _skew(v: np.ndarray) -> np.ndarray:
    """Cross-product matrices (n, 3, 3): skew(v) @ w = v x w."""
    s = np.zeros(v.shape[:-1] + (3, 3))
    s[..., 0, 1], s[..., 0, 2] = -v[..., 2], v[..., 1]
    s[..., 1, 0], s[..., 1, 2] = v[..., 2], -v[..., 0]
    s[..., 2, 0], s[..., 2, 1] = -v[..., 1], v[..., 0]
    return s


def spatial_stiffness_matrix(
    geometry: SecuringGeometry,
    transform: np.ndarray,
    rope: RopeParams,
    rest_lengths_m: np.ndarray | None = None,
) -> np.ndarray:
    """6x6 stiffness ``-dW/d(p, phi)`` of the ropes about O' at the given pose (see module docstring).

    Rows/columns: (x, y, z) in N/m, N and (rotation about x, y, z of the platform frame) in N/rad, N m/rad.
    Elastic and geometric terms, including the moment-arm term ``T_i [u_i]x [r_i]x``.
    """
    u, lengths, rest, tensions, arms = _rope_state(geometry, transform, rope, rest_lengths_m)
    k = rope_stiffness_matrices_N_per_m(u, lengths, tensions, rope, rest)
    r_x = _skew(arms)
    u_x = _skew(u)
    out = np.zeros((6, 6))
    out[:3, :3] = k.sum(axis=0)
    out[:3, 3:] = -(k @ r_x).sum(axis=0)
    out[3:, :3] = (r_x @ k).sum(axis=0)
    out[3:, 3:] = (-(r_x @ k @ r_x) + tensions[:, None, None] * (u_x @ r_x)).sum(axis=0)
    return out


def vertical_stiffness_N_per_m(geometry: SecuringGeometry, rope: RopeParams, include_geometric: bool = True) -> float:
    """Equivalent vertical stiffness K_zz of the six ropes at the nominal pose, N/m.

    ``sum_i EA/L_i0 sin^2 gamma_i`` (+ ``T_0/L_i0 cos^2 gamma_i`` if ``include_geometric``). Default geometry and
    ropes: 4.687e6 N/m (4.605e6 N/m elastic only).
    """
    u, lengths, rest, tensions, _ = _rope_state(geometry, geometry.nominal_transform, rope, None)
    taut = tensions > 0.0
    sin2 = u[:, 2] ** 2
    k_zz = np.where(taut, rope.EA_N / rest, 0.0) * sin2
    if include_geometric:
        k_zz = k_zz + tensions / lengths * (1.0 - sin2)
    return float(k_zz.sum())


def vertical_stiffness_paper_angles_N_per_m(
    E_Pa: float = 14.9e9,
    A_m2: float = 1e-4,
    gamma_corner_deg: float = 40.5,
    gamma_middle_deg: float = 41.7,
    corner_length_m: float = TABLE1_CORNER_ROPE_LENGTH_M,
    middle_length_m: float = TABLE1_MIDDLE_ROPE_LENGTH_M,
) -> float:
    """The issue's 4.34e6 N/m: ``sum EA/L_i sin^2 gamma_i`` with the paper's printed numbers, N/m.

    Four corner ropes (Table 1 l', Eq. 8 gamma_1 = 40.5 deg) and two middle ropes (l'', gamma_2 = 41.7 deg), E rounded
    to 14.9 GPa, elastic term only. Differs from :func:`vertical_stiffness_N_per_m` because the paper's gamma_2 is not
    rope 2's angle to the platform in the Table 1 geometry (46.05 deg) and E is rounded.
    """
    ea = require_positive("E_Pa", E_Pa, "Pa") * require_positive("A_m2", A_m2, "m^2")
    s1 = math.sin(math.radians(gamma_corner_deg))
    s2 = math.sin(math.radians(gamma_middle_deg))
    corner = require_positive("corner_length_m", corner_length_m, "m")
    middle = require_positive("middle_length_m", middle_length_m, "m")
    return 4.0 * ea / corner * s1**2 + 2.0 * ea / middle * s2**2


__all__ = [
    "G_PAPER_M_PER_S2",
    "N_ROPES",
    "polyester_modulus_Pa",
    "RopeParams",
    "rope_tensions_N",
    "strength_N",
    "rope_stiffness_matrices_N_per_m",
    "rope_stiffness_matrix_N_per_m",
    "nominal_rest_lengths_m",
    "rope_wrench_on_cargo",
    "spatial_stiffness_matrix",
    "vertical_stiffness_N_per_m",
    "vertical_stiffness_paper_angles_N_per_m",
]
