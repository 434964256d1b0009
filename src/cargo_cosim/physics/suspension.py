"""Quarter vehicle (tire + platform) as a linear state-space model with an exact discrete step.

Rows 1-2 of the paper's Eq. 13, with the securing's force on the platform as an input instead of the cargo's
state, so that the cargo can live in another model (co-simulation, displacement-force coupling). Displacements are
perturbations about the static equilibrium, positive upward, SI units::

    m1 a1 = -k1 (z1 - z_road) - c1 (v1 - dz_road) - k2 (z1 - z2) - c2 (v1 - v2)
    m2 a2 = -k2 (z2 - z1) - c2 (v2 - v1) - k_ground z2 - c_ground v2 + F_cargo

z1/v1 tire (unsprung mass m1, tire stiffness k1 and damping c1), z2/v2 platform (sprung mass m2, suspension k2/c2),
F_cargo the force of the securing on the platform (N, + up). ``k_ground``/``c_ground`` tie the platform to the
ground; they are 0 for a real vehicle and equal the paper's k3/c3 for its literal Eq. 13 row 2 (``+k3 z2 + c3
dz2``, where the cargo does not load the platform; see ``reference.Coupling.LITERAL``).

State ``x = [z_tire, v_tire, z_platform, v_platform]``, input ``u = [z_road_m, dz_road_m_per_s, F_cargo_N]``,
``dx/dt = A x + B u``. :meth:`QuarterVehicle.step` holds ``u`` constant over the step (zero-order hold) and is
exact for that input: ``x+ = Ad x + Bd u`` with ``[[Ad, Bd], [0, I]] = expm([[A, B], [0, 0]] dt)`` (Van Loan).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.linalg

from .declared import fmu
from .errors import ParameterError, require_non_negative, require_positive

STATE_NAMES = ("z_tire", "v_tire", "z_platform", "v_platform")
"""Order of the state vector (m, m/s, m, m/s)."""

INPUT_NAMES = ("z_road", "dz_road", "F_cargo")
"""Order of the input vector (m, m/s, N)."""

OUTPUT_NAMES = ("z_tire", "v_tire", "z_platform", "v_platform", "a_tire", "a_platform")
"""Order of the output vector of :meth:`QuarterVehicle.state_space` (m, m/s, m, m/s, m/s^2, m/s^2)."""

_MAX_CACHED_STEPS = 64


@dataclass(frozen=True)
class QuarterVehicleParams:
    """Parameters of the quarter vehicle; defaults are the paper's Table 3 (c1 = 0: the paper gives no tire damping).

    Attributes:
        m_tire_kg: unsprung (tire) mass m1, > 0.
        k_tire_N_per_m: tire vertical stiffness k1, > 0.
        c_tire_Ns_per_m: tire damping c1, >= 0.
        m_platform_kg: sprung (platform) mass m2, > 0.
        k_suspension_N_per_m: suspension stiffness k2, > 0.
        c_suspension_Ns_per_m: suspension damping c2, >= 0.
        k_ground_N_per_m: platform-to-ground stiffness, >= 0 (0 for a real vehicle; k3 for the paper's literal Eq. 13).
        c_ground_Ns_per_m: platform-to-ground damping, >= 0 (0 for a real vehicle; c3 for the literal Eq. 13).
    """

    m_tire_kg: float = field(default=30.0, metadata=fmu(
        "m_tire", "kg", "Unsprung (tire and axle) mass m1.", min=1e-3, max=1e5, nominal=30.0))
    k_tire_N_per_m: float = field(default=400e3, metadata=fmu(
        "k_tire", "N/m", "Vertical tire stiffness k1.", min=1e-3, max=1e10, nominal=4e5))
    c_tire_Ns_per_m: float = field(default=0.0, metadata=fmu(
        "c_tire", "N.s/m", "Vertical tire damping c1 (the paper gives none).", min=0.0, max=1e8))
    m_platform_kg: float = field(default=4000.0, metadata=fmu(
        "m_platform", "kg", "Sprung (platform) mass m2.", min=1e-3, max=1e6, nominal=4e3))
    k_suspension_N_per_m: float = field(default=265e3, metadata=fmu(
        "k_suspension", "N/m", "Suspension stiffness k2.", min=1e-3, max=1e10, nominal=2.65e5))
    c_suspension_Ns_per_m: float = field(default=4.2e3, metadata=fmu(
        "c_suspension", "N.s/m", "Suspension damping c2.", min=0.0, max=1e8, nominal=4.2e3))
    k_ground_N_per_m: float = field(default=0.0, metadata=fmu(
        "k_ground", "N/m", "Platform-to-ground stiffness: 0 for a real vehicle, k3 for the paper's literal Eq. 13.",
        min=0.0, max=1e10))
    c_ground_Ns_per_m: float = field(default=0.0, metadata=fmu(
        "c_ground", "N.s/m", "Platform-to-ground damping: 0 for a real vehicle, c3 for the paper's literal Eq. 13.",
        min=0.0, max=1e8))

    def __post_init__(self) -> None:
        checks = (
            ("m_tire_kg", require_positive, "kg"),
            ("k_tire_N_per_m", require_positive, "N/m"),
            ("c_tire_Ns_per_m", require_non_negative, "N s/m"),
            ("m_platform_kg", require_positive, "kg"),
            ("k_suspension_N_per_m", require_positive, "N/m"),
            ("c_suspension_Ns_per_m", require_non_negative, "N s/m"),
            ("k_ground_N_per_m", require_non_negative, "N/m"),
            ("c_ground_Ns_per_m", require_non_negative, "N s/m"),
        )
        for name, check, unit in checks:
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
                raise ParameterError(name, value, "a real number", unit)
            object.__setattr__(self, name, check(name, value, unit))


def _as_vector(name: str, value: object, size: int) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    if arr.shape != (size,):
        raise ParameterError(name, value, f"a vector of {size} numbers")
    if not np.all(np.isfinite(arr)):
        raise ParameterError(name, value, "finite")
    return arr


class QuarterVehicle:
    """Linear quarter vehicle: continuous state space and exact zero-order-hold step (cached per step size).

    Args:
        params: the vehicle's parameters (:class:`QuarterVehicleParams`).
    """

    def __init__(self, params: QuarterVehicleParams | None = None) -> None:
        self.params = QuarterVehicleParams() if params is None else params
        if not isinstance(self.params, QuarterVehicleParams):
            raise ParameterError("params", self.params, "a QuarterVehicleParams")
        self._A, self._B = self._continuous_matrices()
        self._discrete: dict[float, tuple[np.ndarray, np.ndarray]] = {}

    def _continuous_matrices(self) -> tuple[np.ndarray, np.ndarray]:
        p = self.params
        m1, m2 = p.m_tire_kg, p.m_platform_kg
        k1, c1, k2, c2 = p.k_tire_N_per_m, p.c_tire_Ns_per_m, p.k_suspension_N_per_m, p.c_suspension_Ns_per_m
        kg, cg = p.k_ground_N_per_m, p.c_ground_Ns_per_m
        A = np.array(
            [
                [0.0, 1.0, 0.0, 0.0],
                [-(k1 + k2) / m1, -(c1 + c2) / m1, k2 / m1, c2 / m1],
                [0.0, 0.0, 0.0, 1.0],
                [k2 / m2, c2 / m2, -(k2 + kg) / m2, -(c2 + cg) / m2],
            ]
        )
        B = np.array(
            [
                [0.0, 0.0, 0.0],
                [k1 / m1, c1 / m1, 0.0],
                [0.0, 0.0, 0.0],
                [0.0, 0.0, 1.0 / m2],
            ]
        )
        return A, B

    def state_space(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Continuous model ``dx/dt = A x + B u``, ``y = C x + D u``.

        Returns:
            ``(A (4,4), B (4,3), C (6,4), D (6,3))``; state, input and output order in :data:`STATE_NAMES`,
            :data:`INPUT_NAMES`, :data:`OUTPUT_NAMES` (outputs: the state, then tire and platform accelerations).
        """
        A, B = self._A.copy(), self._B.copy()
        C = np.vstack([np.eye(4), A[[1, 3], :]])
        D = np.vstack([np.zeros((4, 3)), B[[1, 3], :]])
        return A, B, C, D

    def discrete_matrices(self, dt_s: float) -> tuple[np.ndarray, np.ndarray]:
        """Exact zero-order-hold discretisation ``(Ad (4,4), Bd (4,3))`` for the step ``dt_s`` (s, > 0).

        ``expm([[A, B], [0, 0]] dt) = [[Ad, Bd], [0, I]]``; cached per step size (at most 64 sizes kept).
        """
        dt = require_positive("dt_s", dt_s, "s")
        cached = self._discrete.get(dt)
        if cached is not None:
            return cached
        n, m = self._B.shape
        augmented = np.zeros((n + m, n + m))
        augmented[:n, :n] = self._A * dt
        augmented[:n, n:] = self._B * dt
        phi = scipy.linalg.expm(augmented)
        result = (phi[:n, :n].copy(), phi[:n, n:].copy())
        for arr in result:
            arr.setflags(write=False)
        if len(self._discrete) >= _MAX_CACHED_STEPS:
            self._discrete.pop(next(iter(self._discrete)))
        self._discrete[dt] = result
        return result

    def step(self, x: object, u: object, dt_s: float) -> np.ndarray:
        """Advance the state over ``dt_s`` with the input held constant (exact for a zero-order-hold input).

        Args:
            x: state ``[z_tire_m, v_tire_m_per_s, z_platform_m, v_platform_m_per_s]`` at the start of the step.
            u: input ``[z_road_m, dz_road_m_per_s, F_cargo_N]`` held over the step.
            dt_s: step size (s, > 0).

        Returns:
            the state at the end of the step, shape (4,).
        """
        x_arr = _as_vector("x", x, 4)
        u_arr = _as_vector("u", u, 3)
        Ad, Bd = self.discrete_matrices(dt_s)
        return Ad @ x_arr + Bd @ u_arr

    def derivative(self, x: object, u: object) -> np.ndarray:
        """``dx/dt = A x + B u`` (shape (4,)), for monolithic integration of coupled systems."""
        return self._A @ _as_vector("x", x, 4) + self._B @ _as_vector("u", u, 3)

    def accelerations(self, x: object, u: object) -> tuple[float, float]:
        """Tire and platform accelerations ``(a_tire, a_platform)`` in m/s^2 for state ``x`` and input ``u``."""
        dx = self.derivative(x, u)
        return float(dx[1]), float(dx[3])

    def static_state(self, z_road_m: float, F_cargo_N: float) -> np.ndarray:
        """Equilibrium state for constant road displacement and platform force (velocities 0).

        Solves ``A x + B u = 0``. With ``k_ground = 0``: ``z_tire = z_road + F/k1``,
        ``z_platform = z_tire + F/k2`` (springs in series).
        """
        u = _as_vector("u", [z_road_m, 0.0, F_cargo_N], 3)
        return np.linalg.solve(self._A, -self._B @ u)
