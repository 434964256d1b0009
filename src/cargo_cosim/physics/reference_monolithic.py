"""Monolithic time-domain reference: quarter vehicle + cargo integrated as one ODE (scipy ``solve_ivp``).

State ``y = [z_tire, v_tire, z_platform, v_platform, z_cargo, v_cargo]`` (m, m/s), about the static equilibrium::

    [z_tire .. v_platform]' = A_vehicle x + B_vehicle [z_road(t), dz_road(t), F_platform]
    m3 z_cargo'' = F_securing(z_rel, v_rel),   z_rel = z_cargo - z_platform, v_rel = v_cargo - v_platform
    F_platform   = -F_securing  (RECIPROCAL)   or   0  (LITERAL: the cargo does not load the platform)

The vehicle rows are :class:`~cargo_cosim.physics.suspension.QuarterVehicle`'s own matrices, so the reference and
the vehicle FMU share one model. ``F_securing`` defaults to the linear ``-(k3 z_rel + c3 v_rel)`` (Eq. 13
row 3), or for a ``securing.CargoVerticalParams`` to its ``securing_force_on_cargo_N`` (EQUIVALENT or ROPES); any
callable ``force_on_cargo(z_rel_m, v_rel_m_per_s) -> N`` (+ up, on the cargo) can replace it (another nonlinear
securing law, a perturbed model, ...). The paper's literal Eq. 13 is LITERAL with a vehicle whose
``k_ground = k3``, ``c_ground = c3`` (``ThreeDofParams.vehicle_params(LITERAL)``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Callable, Protocol, cast

import numpy as np
from scipy.integrate import solve_ivp

from .errors import MonolithicSolveError, ParameterError, require_non_negative, require_positive
from .reference_model import Coupling, coupling_from
from .suspension import QuarterVehicle, QuarterVehicleParams

if TYPE_CHECKING:
    from .cargo_vertical import CargoVerticalParams

ForceLaw = Callable[[float, float], float]
"""``force_on_cargo(z_rel_m, v_rel_m_per_s) -> N``: the securing's force on the cargo, + up."""


class CargoLike(Protocol):
    """What the monolithic solve reads from the cargo parameters (``LinearCargoParams`` or ``CargoVerticalParams``)."""

    # read-only (properties), so that frozen dataclasses satisfy the protocol
    @property
    def m_cargo_kg(self) -> float: ...
    @property
    def k_securing_N_per_m(self) -> float: ...
    @property
    def c_securing_Ns_per_m(self) -> float: ...


@dataclass(frozen=True)
class MonolithicSettings:
    """Integrator settings of :func:`simulate_monolithic`.

    Attributes:
        method: ``solve_ivp`` method. LSODA (default) switches to BDF on the stiff tire mode (tau 0.014 s vs the
            cargo mode 11 s): 10x faster than DOP853 at rtol 1e-10, amplitudes agree within 1e-8.
        rtol: relative tolerance (> 0).
        atol: absolute tolerance, m and m/s (> 0); well below the motions of interest (mm).
        max_step_s: largest internal step, s (> 0; inf = free). Set it to the grid of a piecewise road.
    """

    method: str = "LSODA"
    rtol: float = 1e-10
    atol: float = 1e-13
    max_step_s: float = math.inf

    def __post_init__(self) -> None:
        if self.method not in ("RK45", "RK23", "DOP853", "Radau", "BDF", "LSODA"):
            raise ParameterError("method", self.method, "one of RK45, RK23, DOP853, Radau, BDF, LSODA")
        require_positive("rtol", self.rtol)
        require_positive("atol", self.atol)
        if not self.max_step_s > 0.0:
            raise ParameterError("max_step_s", self.max_step_s, "> 0 (inf allowed)", "s")


@dataclass(frozen=True)
class MonolithicResult:
    """Time histories at ``t_s`` (all arrays of shape (n,), SI units; ``rope_tensions_N`` (n, k) or None)."""

    t_s: np.ndarray
    z_road_m: np.ndarray
    z_tire_m: np.ndarray
    v_tire_m_per_s: np.ndarray
    z_platform_m: np.ndarray
    v_platform_m_per_s: np.ndarray
    z_cargo_m: np.ndarray
    v_cargo_m_per_s: np.ndarray
    force_on_cargo_N: np.ndarray
    force_on_platform_N: np.ndarray
    rope_tensions_N: np.ndarray | None
    coupling: Coupling

    @property
    def z_rel_m(self) -> np.ndarray:
        """Cargo displacement relative to the platform, ``z_cargo - z_platform`` (m)."""
        return self.z_cargo_m - self.z_platform_m

    def kinetic_energy_J(self, m_tire_kg: float, m_platform_kg: float, m_cargo_kg: float) -> np.ndarray:
        """Eq. 27: ``E_k = (m1 v1^2 + m2 v2^2 + m3 v3^2) / 2`` (J)."""
        return 0.5 * (
            m_tire_kg * self.v_tire_m_per_s**2
            + m_platform_kg * self.v_platform_m_per_s**2
            + m_cargo_kg * self.v_cargo_m_per_s**2
        )


def linear_force_law(k_securing_N_per_m: float, c_securing_Ns_per_m: float) -> ForceLaw:
    """The equivalent securing of Eq. 13 row 3: ``F = -(k3 z_rel + c3 v_rel)`` (N, + up on the cargo)."""
    k = float(k_securing_N_per_m)
    c = float(c_securing_Ns_per_m)

    def force(z_rel_m: float, v_rel_m_per_s: float) -> float:
        return -(k * z_rel_m + c * v_rel_m_per_s)

    return force


def _default_force_law(cargo: CargoLike) -> ForceLaw:
    if getattr(cargo, "stiffness_model", None) is not None:
        # A securing.CargoVerticalParams: its own law (EQUIVALENT or ROPES). Imported here, not at module level,
        # so that the reference does not need the rope model for the linear case.
        from .cargo_vertical import securing_force_on_cargo_N  # noqa: PLC0415 - see the comment above

        def force(z_rel_m: float, v_rel_m_per_s: float) -> float:
            return securing_force_on_cargo_N(cast("CargoVerticalParams", cargo), z_rel_m, v_rel_m_per_s)

        return force
    try:
        k = cargo.k_securing_N_per_m
        c = cargo.c_securing_Ns_per_m
    except AttributeError as exc:
        raise ParameterError("cargo", cargo, "an object with k_securing_N_per_m and c_securing_Ns_per_m") from exc
    k = require_positive("k_securing_N_per_m", k, "N/m")
    return linear_force_law(k, require_non_negative("c_securing_Ns_per_m", c, "N s/m"))


def _check_time_grid(t_eval: object) -> np.ndarray:
    t = np.asarray(t_eval, dtype=float)
    if t.ndim != 1 or t.size < 2:
        raise ParameterError("t_eval", t_eval, "a 1-D array of at least 2 times", "s")
    if not np.all(np.isfinite(t)) or not np.all(np.diff(t) > 0.0):
        raise ParameterError("t_eval", t_eval, "finite and strictly increasing", "s")
    return t


def simulate_monolithic(
    vehicle: QuarterVehicleParams,
    cargo: CargoLike,
    road_z: Callable[[float], float],
    road_dz: Callable[[float], float],
    t_eval: object,
    coupling: Coupling | int | str = Coupling.RECIPROCAL,
    *,
    force_on_cargo: ForceLaw | None = None,
    rope_tensions: Callable[[float, float], object] | None = None,
    x0: object | None = None,
    settings: MonolithicSettings = MonolithicSettings(),
) -> MonolithicResult:
    """Integrate the whole vehicle-cargo system in one ODE and sample it at ``t_eval``.

    Args:
        vehicle: quarter-vehicle parameters (its ``k_ground``/``c_ground`` included as they are).
        cargo: ``m_cargo_kg`` and, for the default force law, ``k_securing_N_per_m``/``c_securing_Ns_per_m``.
        road_z: road displacement under the tire ``z_road(t_s) -> m``.
        road_dz: its time derivative ``dz_road(t_s) -> m/s`` (used only through the tire damping c1).
        t_eval: output times, s (strictly increasing; the integration starts at ``t_eval[0]``).
        coupling: RECIPROCAL (the securing force acts on cargo and, reversed, on the platform) or LITERAL (the
            platform does not feel it).
        force_on_cargo: securing force law ``(z_rel_m, v_rel_m_per_s) -> N`` (+ up on the cargo); default: the
            cargo's own (``securing_force_on_cargo_N`` for a ``CargoVerticalParams``, else linear k3/c3).
        rope_tensions: optional ``(z_rel_m, v_rel_m_per_s) -> tensions (N)``, evaluated at the output times.
        x0: initial state ``[z_tire, v_tire, z_platform, v_platform, z_cargo, v_cargo]``; default rest (zeros).
        settings: integrator settings.

    Returns:
        :class:`MonolithicResult`.

    Raises:
        ParameterError: bad parameters, time grid, initial state or coupling.
        MonolithicSolveError: the integrator failed or the force law returned a non-finite value.
    """
    if not isinstance(vehicle, QuarterVehicleParams):
        raise ParameterError("vehicle", vehicle, "a QuarterVehicleParams")
    coupling = coupling_from(coupling)
    m_cargo_kg = require_positive("m_cargo_kg", getattr(cargo, "m_cargo_kg", float("nan")), "kg")
    force_law = _default_force_law(cargo) if force_on_cargo is None else force_on_cargo
    if not callable(force_law):
        raise ParameterError("force_on_cargo", force_law, "a callable (z_rel_m, v_rel_m_per_s) -> N")
    t = _check_time_grid(t_eval)
    y0 = np.zeros(6) if x0 is None else np.asarray(x0, dtype=float)
    if y0.shape != (6,) or not np.all(np.isfinite(y0)):
        raise ParameterError("x0", x0, "6 finite numbers [z_tire, v_tire, z_platform, v_platform, z_cargo, v_cargo]")

    A, B, _, _ = QuarterVehicle(vehicle).state_space()
    reciprocal = coupling is Coupling.RECIPROCAL

    def securing_force(y: np.ndarray) -> float:
        f = float(force_law(y[4] - y[2], y[5] - y[3]))
        if not math.isfinite(f):
            raise MonolithicSolveError(f"force_on_cargo({y[4] - y[2]!r}, {y[5] - y[3]!r}) returned {f!r}")
        return f

    def rhs(time_s: float, y: np.ndarray) -> np.ndarray:
        f = securing_force(y)
        u = np.array([road_z(time_s), road_dz(time_s), -f if reciprocal else 0.0])
        dy = np.empty(6)
        dy[:4] = A @ y[:4] + B @ u
        dy[4] = y[5]
        dy[5] = f / m_cargo_kg
        return dy

    sol = solve_ivp(
        rhs,
        (t[0], t[-1]),
        y0,
        method=settings.method,
        t_eval=t,
        rtol=settings.rtol,
        atol=settings.atol,
        max_step=settings.max_step_s,
    )
    if not sol.success:
        raise MonolithicSolveError(f"solve_ivp ({settings.method}) failed: {sol.message}")
    y = sol.y
    f_cargo = np.array([securing_force(y[:, i]) for i in range(t.size)])
    tensions = None
    if rope_tensions is not None:
        rows = [np.asarray(rope_tensions(y[4, i] - y[2, i], y[5, i] - y[3, i]), float) for i in range(t.size)]
        tensions = np.array(rows)
    return MonolithicResult(
        t_s=t,
        z_road_m=np.array([float(road_z(ti)) for ti in t]),
        z_tire_m=y[0],
        v_tire_m_per_s=y[1],
        z_platform_m=y[2],
        v_platform_m_per_s=y[3],
        z_cargo_m=y[4],
        v_cargo_m_per_s=y[5],
        force_on_cargo_N=f_cargo,
        force_on_platform_N=-f_cargo if reciprocal else np.zeros_like(f_cargo),
        rope_tensions_N=tensions,
        coupling=coupling,
    )
