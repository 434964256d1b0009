"""Vertical dynamics of the secured cargo (paper Eq. 13, row 3) with two securing-stiffness models.

    m_3 z_cargo'' = F_securing(z_rel, v_rel),   z_rel = z_cargo - z_platform,  v_rel = v_cargo - v_platform   [N]

Displacements are perturbations about the static equilibrium, + up (gravity and the static rope/deck forces cancel
and do not appear). The securing force on the cargo is

* ``StiffnessModel.EQUIVALENT``: ``F = -(k_3 z_rel + c_3 v_rel)`` with the paper's k_3 = 8e4 N/m, c_3 = 1.2e3 N s/m
  (Table 3): linear.
* ``StiffnessModel.ROPES``: the six tension-only ropes of ``securing_geometry``/``ropes`` at the nominal pose
  translated vertically by ``z_rel``: ``F = -(sum_i T_i u_iz - sum_i T_0 u_iz0) - c_3 v_rel`` with
  ``T_i = max(0, T_0 + EA/L_i0 (L_i - L_i0) + c_rope dL_i/dt)`` and ``dL_i/dt = u_iz v_rel``. Nonlinear (geometry,
  slack); its small-signal stiffness is K_zz = 4.69e6 N/m (``ropes.vertical_stiffness_N_per_m``).
  The deck contact under the cargo is not modelled (as in the paper's 3-DOF model): the cargo hangs on its ropes.

The force on the platform is the reaction ``-F`` (+ up). Per-step outputs (:class:`CargoVerticalOutputs`): the six
rope tensions and lengths (for both models from the rope kinematics at the displaced pose), that force, the cargo's
kinetic energy ``m_3 v^2 / 2`` (its term of Eq. 27), and slack (any tension = 0) / overload (any tension > S_p).

Time stepping (:meth:`CargoVertical.step`): the master delivers the platform's displacement and velocity at the
start of the step. How the platform moves inside the step is :class:`PlatformMotion`:

* ``HELD`` (default): ``z_p(tau) = z_p`` and ``v_p(tau) = v_p`` -- zero-order hold of both, the FMI 2.0 meaning
  of an input between communication points. A master that extrapolates its coupling signals (``run_ssp
  --extrapolation linear``) then composes correctly. Without that, the hold lags the platform by half a step,
  which on the stiff rope securing (K_zz = 4.69e6 N/m) acts as a spurious damper of about K_zz h / 2 = 2.3 kN s/m
  at h = 1 ms, against the suspension's c_2 = 4.2 kN s/m (a coupled loop with the quarter vehicle at 1 ms under
  the paper's sine road: platform amplitude 4.7 % off the analytic one).
* ``EXTRAPOLATED``: ``z_p(tau) = z_p + v_p tau``, ``v_p(tau) = v_p`` -- the displacement follows the velocity it
  comes with (first-order hold), for masters that do not extrapolate (e.g. a plain fixed-step host). Do not combine
  it with a master that already extrapolates z_platform: the lead would be counted twice (the error of a 10 ms
  run_ssp run with linear extrapolation grows by two orders of magnitude; benchmarks/bench_accuracy.py).

EQUIVALENT is integrated exactly for either motion (matrix exponential of the system augmented with the platform
state, cached per step size). ROPES uses classical RK4 on ``ceil(dt / max_substep_s)`` equal substeps (<= 0.5 ms
by default): at the rope model's 6.3 Hz (omega h = 0.02) the local truncation error is ~(omega h)^5 / 120 = 3e-11
relative, so the result does not depend on the caller's step beyond the platform motion assumed inside it.
The default 0.5 ms was chosen against 0.01 ms substeps on ropes-class-E-60kmh (overloaded and slack ropes
included): its substep error there stays orders of magnitude below the coupling error of a 1 ms communication
step, at a fraction of the cost of finer substeps.
"""

from __future__ import annotations

import enum
import functools
import math
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg

from .errors import ParameterError, require_non_negative, require_positive
from .ropes import RopeParams, nominal_rest_lengths_m, strength_N
from .securing_geometry import MIN_ROPE_LENGTH_M, DegenerateRopeError, SecuringGeometry, default_geometry


class StiffnessModel(enum.IntEnum):
    """Which securing stiffness the cargo sees (the FMU parameter's integer value)."""

    EQUIVALENT = 0  # the paper's k_3, c_3 (Table 3)
    ROPES = 1  # the six tension-only ropes of the 6-SPS geometry


class PlatformMotion(enum.IntEnum):
    """How the platform moves inside a step, given its displacement and velocity at the step's start."""

    HELD = 0  # zero-order hold of z_p and v_p (default, FMI 2.0 input semantics)
    EXTRAPOLATED = 1  # z_p + v_p tau: displacement consistent with the velocity


@dataclass(frozen=True)
class CargoVerticalParams:
    """Parameters of the cargo's vertical model.

    m_cargo_kg: m_3 (Table 3: 3 t); k_securing_N_per_m, c_securing_Ns_per_m: k_3, c_3 (Table 3; c_3 is also the
    lumped damping of the ROPES model); rope_strength_N: overload threshold S_p (Eq. 11: 24.5 kN);
    max_substep_s: largest internal RK4 substep of the ROPES model; platform_motion: :class:`PlatformMotion`.
    """

    m_cargo_kg: float = 3000.0
    stiffness_model: StiffnessModel = StiffnessModel.EQUIVALENT
    k_securing_N_per_m: float = 8e4
    c_securing_Ns_per_m: float = 1.2e3
    geometry: SecuringGeometry = field(default_factory=default_geometry)
    rope: RopeParams = field(default_factory=RopeParams)
    rope_strength_N: float = field(default_factory=strength_N)
    max_substep_s: float = 5e-4
    platform_motion: PlatformMotion = PlatformMotion.HELD

    def __post_init__(self) -> None:
        require_positive("m_cargo_kg", self.m_cargo_kg, "kg")
        try:
            object.__setattr__(self, "stiffness_model", StiffnessModel(self.stiffness_model))
        except ValueError:
            raise ParameterError(
                "stiffness_model", self.stiffness_model, "0 (EQUIVALENT) or 1 (ROPES)"
            ) from None
        require_positive("k_securing_N_per_m", self.k_securing_N_per_m, "N/m")
        require_non_negative("c_securing_Ns_per_m", self.c_securing_Ns_per_m, "N s/m")
        if not isinstance(self.geometry, SecuringGeometry):
            raise ParameterError("geometry", self.geometry, "a SecuringGeometry")
        if not isinstance(self.rope, RopeParams):
            raise ParameterError("rope", self.rope, "a RopeParams")
        require_positive("rope_strength_N", self.rope_strength_N, "N")
        require_positive("max_substep_s", self.max_substep_s, "s")
        try:
            object.__setattr__(self, "platform_motion", PlatformMotion(self.platform_motion))
        except ValueError:
            raise ParameterError("platform_motion", self.platform_motion, "0 (HELD) or 1 (EXTRAPOLATED)") from None


@dataclass(frozen=True)
class _VerticalRopes:
    """Nominal rope vectors reduced to what a vertical translation changes (plain floats: 6 ropes, hot loop)."""

    horizontal_sq_m2: tuple[float, ...]  # l_ix^2 + l_iy^2 at the nominal pose
    vertical_m: tuple[float, ...]  # l_iz at the nominal pose
    rest_lengths_m: tuple[float, ...]  # L_i0
    axial_stiffness_N_per_m: tuple[float, ...]  # EA / L_i0
    nominal_vertical_force_N: float  # sum T_0 u_iz0
    height_m: float

    @property
    def rows(self) -> tuple[tuple[float, float, float, float], ...]:
        """Per rope ``(l_ix^2 + l_iy^2, l_iz, L_i0, EA / L_i0)``, the loop order of :func:`_rope_state`."""
        return self._rows  # type: ignore[attr-defined]

    @property
    def distinct(self) -> tuple[tuple[float, float, float, float, int], ...]:
        """The distinct rows with how many ropes share each (under a vertical translation, ropes with equal rows
        carry equal tensions: the symmetric 6-SPS layout has two, four corner ropes and two middle ones)."""
        return self._distinct  # type: ignore[attr-defined]

    def __post_init__(self) -> None:
        rows = tuple(zip(self.horizontal_sq_m2, self.vertical_m, self.rest_lengths_m, self.axial_stiffness_N_per_m))
        counts: dict[tuple[float, float, float, float], int] = {}
        for row in rows:
            counts[row] = counts.get(row, 0) + 1
        object.__setattr__(self, "_rows", rows)
        object.__setattr__(self, "_distinct", tuple(row + (n,) for row, n in counts.items()))


@functools.lru_cache(maxsize=32)
def _vertical_ropes(geometry: SecuringGeometry, rope: RopeParams) -> _VerticalRopes:
    t = geometry.nominal_transform
    vectors = geometry.anchors_cargo_m @ t[:3, :3].T + t[:3, 3] - geometry.anchors_platform_m
    rest = nominal_rest_lengths_m(geometry)
    return _VerticalRopes(
        horizontal_sq_m2=tuple(float(v) for v in vectors[:, 0] ** 2 + vectors[:, 1] ** 2),
        vertical_m=tuple(float(v) for v in vectors[:, 2]),
        rest_lengths_m=tuple(float(v) for v in rest),
        axial_stiffness_N_per_m=tuple(float(rope.EA_N / v) for v in rest),
        nominal_vertical_force_N=float(np.sum(rope.pretension_N * vectors[:, 2] / rest)),
        height_m=geometry.cargo_height_m,
    )


def _rope_state(
    ropes: _VerticalRopes, rope: RopeParams, z_rel_m: float, v_rel_m_per_s: float
) -> tuple[list[float], list[float], list[float]]:
    """Lengths L_i, vertical unit components u_iz and tensions T_i (6 each) with the cargo raised by z_rel."""
    lengths, uz, tensions = [], [], []
    t0, c_rope, sqrt = rope.pretension_N, rope.damping_Ns_per_m, math.sqrt
    for i, (hsq, lz0, rest, k_axial) in enumerate(ropes.rows):
        lz = lz0 + z_rel_m
        length = sqrt(hsq + lz * lz)
        if length <= MIN_ROPE_LENGTH_M:
            raise DegenerateRopeError(i, length, (0.0, 0.0, ropes.height_m + z_rel_m, 0.0, 0.0, 0.0))
        u = lz / length
        tension = t0 + k_axial * (length - rest) + c_rope * u * v_rel_m_per_s
        lengths.append(length)
        uz.append(u)
        tensions.append(tension if tension > 0.0 else 0.0)
    return lengths, uz, tensions


def securing_force_on_cargo_N(params: CargoVerticalParams, z_rel_m: float, v_rel_m_per_s: float) -> float:
    """Perturbation securing force on the cargo (N, + up) for ``z_rel = z_cargo - z_platform`` (m), ``v_rel`` (m/s).

    EQUIVALENT: ``-(k_3 z_rel + c_3 v_rel)``; ROPES: ``-(sum T_i u_iz - sum T_0 u_iz0) - c_3 v_rel`` (module doc).
    """
    z_rel, v_rel = float(z_rel_m), float(v_rel_m_per_s)
    if params.stiffness_model is StiffnessModel.EQUIVALENT:
        return _equivalent_force_on_cargo_N(params, z_rel, v_rel)
    return _ropes_force_on_cargo_N(_vertical_ropes(params.geometry, params.rope), params, z_rel, v_rel)


def _equivalent_force_on_cargo_N(params: CargoVerticalParams, z_rel: float, v_rel: float) -> float:
    return -(params.k_securing_N_per_m * z_rel + params.c_securing_Ns_per_m * v_rel)


def rope_extremes(tensions_N: list[float], strength_N: float) -> tuple[float, float, bool, bool]:
    """``(max tension N, max tension / strength, slack, overload)`` of the rope tensions: slack when a tension is 0,
    overload when one exceeds the strength. On the 6-element list in plain Python (numpy's reductions cost more
    than the ropes here)."""
    max_tension = max(tensions_N)
    return max_tension, max_tension / strength_N, min(tensions_N) <= 0.0, max_tension > strength_N


def _ropes_force_on_cargo_N(ropes: _VerticalRopes, params: CargoVerticalParams, z_rel: float, v_rel: float) -> float:
    # _rope_state summed in place over the distinct ropes, each times its count (the RK4 calls this 4 times per
    # substep): the terms of sum T_i u_iz, no lists; equal to the rope-by-rope sum up to rounding (~1e-16)
    t0, c_rope, sqrt = params.rope.pretension_N, params.rope.damping_Ns_per_m, math.sqrt
    vertical = 0.0
    for hsq, lz0, rest, k_axial, count in ropes.distinct:
        lz = lz0 + z_rel
        length = sqrt(hsq + lz * lz)
        if length <= MIN_ROPE_LENGTH_M:
            i = ropes.rows.index((hsq, lz0, rest, k_axial))
            raise DegenerateRopeError(i, length, (0.0, 0.0, ropes.height_m + z_rel, 0.0, 0.0, 0.0))
        u = lz / length
        tension = t0 + k_axial * (length - rest) + c_rope * u * v_rel
        if tension > 0.0:
            vertical += count * tension * u
    return -(vertical - ropes.nominal_vertical_force_N) - params.c_securing_Ns_per_m * v_rel


@dataclass(frozen=True)
class CargoVerticalOutputs:
    """What the cargo reports at one instant (all SI)."""

    tensions_N: np.ndarray  # (6,) rope tensions
    lengths_m: np.ndarray  # (6,) rope lengths
    force_on_platform_N: float  # reaction of the securing on the platform, + up (perturbation)
    kinetic_energy_J: float  # m_3 v_cargo^2 / 2 (Eq. 27, cargo term)
    max_tension_N: float
    max_tension_ratio: float  # max tension / S_p
    slack: bool  # any rope tension == 0
    overload: bool  # any rope tension > S_p


class CargoVertical:
    """The cargo's vertical model with state ``x = [z_cargo_m, v_cargo_m_per_s]`` (perturbation, + up)."""

    def __init__(self, params: CargoVerticalParams) -> None:
        if not isinstance(params, CargoVerticalParams):
            raise ParameterError("params", params, "a CargoVerticalParams")
        self.params = params
        self._ropes = _vertical_ropes(params.geometry, params.rope)
        self._discrete_cache: dict[float, tuple[float, ...]] = {}

    def force_on_cargo_N(self, z_rel_m: float, v_rel_m_per_s: float) -> float:
        """:func:`securing_force_on_cargo_N` of this model for floats the caller has checked to be finite (hot path)."""
        params = self.params
        if params.stiffness_model is StiffnessModel.EQUIVALENT:
            return _equivalent_force_on_cargo_N(params, z_rel_m, v_rel_m_per_s)
        return _ropes_force_on_cargo_N(self._ropes, params, z_rel_m, v_rel_m_per_s)

    def ropes_at(self, z_rel_m: float, v_rel_m_per_s: float) -> tuple[list[float], list[float]]:
        """Rope lengths L_i (m) and tensions T_i (N), 6 each, with the cargo raised by ``z_rel_m`` relative to the
        platform and moving at ``v_rel_m_per_s``, for floats the caller has checked to be finite (hot path of
        :meth:`outputs`: no arrays, no validation)."""
        lengths, _, tensions = _rope_state(self._ropes, self.params.rope, z_rel_m, v_rel_m_per_s)
        return lengths, tensions

    def acceleration_m_per_s2(self, x: np.ndarray, z_platform_m: float, v_platform_m_per_s: float) -> float:
        """``z_cargo'' = F_securing / m_3`` (m/s^2)."""
        z, v = _check_state(x)
        force = securing_force_on_cargo_N(self.params, z - z_platform_m, v - v_platform_m_per_s)
        return force / self.params.m_cargo_kg

    def step(self, x: np.ndarray, z_platform_m: float, v_platform_m_per_s: float, dt_s: float) -> np.ndarray:
        """Advance ``x`` by ``dt_s`` with the platform moving as ``params.platform_motion``; returns the state (2,)."""
        z, v = _check_state(x)
        dt = require_positive("dt_s", dt_s, "s")
        zp = _finite("z_platform_m", z_platform_m, "m")
        vp = _finite("v_platform_m_per_s", v_platform_m_per_s, "m/s")
        return np.array(self.advance(z, v, zp, vp, dt))

    def advance(self, z_m: float, v_m_per_s: float, z_platform_m: float, v_platform_m_per_s: float,
                dt_s: float) -> tuple[float, float]:
        """:meth:`step` on floats: ``(z_cargo, v_cargo)`` after ``dt_s``, for a caller that has checked its
        arguments (finite, ``dt_s > 0``); the FMU's hot path (no arrays, no validation; same arithmetic)."""
        if self.params.stiffness_model is StiffnessModel.EQUIVALENT:
            a11, a12, a21, a22, b11, b12, b21, b22 = self._discretization(dt_s)
            return (a11 * z_m + a12 * v_m_per_s + b11 * z_platform_m + b12 * v_platform_m_per_s,
                    a21 * z_m + a22 * v_m_per_s + b21 * z_platform_m + b22 * v_platform_m_per_s)
        return self._rk4(z_m, v_m_per_s, z_platform_m, v_platform_m_per_s, dt_s,
                         self.params.platform_motion is PlatformMotion.EXTRAPOLATED)

    def outputs(self, x: np.ndarray, z_platform_m: float, v_platform_m_per_s: float) -> CargoVerticalOutputs:
        """Tensions, lengths, force on the platform, kinetic energy and flags at state ``x``."""
        z, v = _check_state(x)
        z_rel = z - _finite("z_platform_m", z_platform_m, "m")
        v_rel = v - _finite("v_platform_m_per_s", v_platform_m_per_s, "m/s")
        lengths, _, tension_list = _rope_state(self._ropes, self.params.rope, z_rel, v_rel)
        max_tension, ratio, slack, overload = rope_extremes(tension_list, self.params.rope_strength_N)
        return CargoVerticalOutputs(
            tensions_N=np.array(tension_list),
            lengths_m=np.array(lengths),
            force_on_platform_N=-self.force_on_cargo_N(z_rel, v_rel),
            kinetic_energy_J=0.5 * self.params.m_cargo_kg * v * v,
            max_tension_N=max_tension,
            max_tension_ratio=ratio,
            slack=slack,
            overload=overload,
        )

    def substeps(self, dt_s: float) -> int:
        """Number of equal RK4 substeps the ROPES model takes for a step of ``dt_s``."""
        return max(1, math.ceil(dt_s / self.params.max_substep_s * (1.0 - 1e-12)))

    def _discretization(self, dt: float) -> tuple[float, ...]:
        """``(Ad11, Ad12, Ad21, Ad22, Bd11, Bd12, Bd21, Bd22)`` of the exact step of length ``dt`` (cached)."""
        cached = self._discrete_cache.get(dt)
        if cached is None:
            m, k, c = self.params.m_cargo_kg, self.params.k_securing_N_per_m, self.params.c_securing_Ns_per_m
            # state [z, v, z_p, v_p]; v_p held, z_p' = v_p when EXTRAPOLATED (else held too)
            aug = np.zeros((4, 4))
            aug[:2, :2] = [[0.0, 1.0], [-k / m, -c / m]]
            aug[:2, 2:] = [[0.0, 0.0], [k / m, c / m]]
            if self.params.platform_motion is PlatformMotion.EXTRAPOLATED:
                aug[2, 3] = 1.0
            phi = scipy.linalg.expm(aug * dt)
            cached = tuple(float(c) for c in phi[:2, :4].ravel()[[0, 1, 4, 5, 2, 3, 6, 7]])
            if len(self._discrete_cache) >= 16:
                self._discrete_cache.clear()
            self._discrete_cache[dt] = cached
        return cached

    def _rk4(self, z: float, v: float, zp: float, vp: float, dt: float, extrapolate: bool) -> tuple[float, float]:
        n = self.substeps(dt)
        h = dt / n
        inv_m = 1.0 / self.params.m_cargo_kg
        ropes, params = self._ropes, self.params
        slope = vp if extrapolate else 0.0  # dz_p/dtau inside the step

        def accel(zc: float, vc: float, tau: float) -> float:
            return _ropes_force_on_cargo_N(ropes, params, zc - (zp + slope * tau), vc - vp) * inv_m

        for j in range(n):
            tau = j * h
            a1 = accel(z, v, tau)
            z2, v2 = z + 0.5 * h * v, v + 0.5 * h * a1
            a2 = accel(z2, v2, tau + 0.5 * h)
            z3, v3 = z + 0.5 * h * v2, v + 0.5 * h * a2
            a3 = accel(z3, v3, tau + 0.5 * h)
            z4, v4 = z + h * v3, v + h * a3
            a4 = accel(z4, v4, tau + h)
            z, v = z + h / 6.0 * (v + 2.0 * v2 + 2.0 * v3 + v4), v + h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4)
        return z, v


def _finite(name: str, value: float, unit: str) -> float:
    v = float(value)
    if not math.isfinite(v):
        raise ParameterError(name, value, "finite", unit)
    return v


def _check_state(x: np.ndarray) -> tuple[float, float]:
    arr = np.asarray(x, dtype=float)
    if arr.shape != (2,) or not np.all(np.isfinite(arr)):
        raise ParameterError("x", arr.tolist(), "finite [z_cargo_m, v_cargo_m_per_s]")
    return float(arr[0]), float(arr[1])


__all__ = [
    "StiffnessModel",
    "PlatformMotion",
    "CargoVerticalParams",
    "CargoVerticalOutputs",
    "CargoVertical",
    "securing_force_on_cargo_N",
    "rope_extremes",
]
