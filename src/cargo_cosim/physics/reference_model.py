"""The paper's 3-DOF vehicle-cargo model (Eq. 13/14): parameters, couplings and the M, C, K matrices.

Tire z1 (m1, k1 to the road, optional c1), platform z2 (m2, suspension k2/c2), cargo z3 (m3, securing k3/c3);
displacements about the static equilibrium, + up, SI units. ``M z'' + C z' + K z = f(t)`` with
``f = [k1 z_road + c1 dz_road, 0, 0]``.

Two couplings of the platform row (row 2):

- :attr:`Coupling.RECIPROCAL` (default, Newton's third law):
  ``m2 z2'' + k2 (z2 - z1) + c2 (z2' - z1') + k3 (z2 - z3) + c3 (z2' - z3') = 0``; symmetric M, C, K.
- :attr:`Coupling.LITERAL` (Eq. 13/14 as printed): ``... + k3 z2 + c3 z2' = 0``: the securing ties the platform
  to the ground and the cargo does not load the platform (K[1, 2] = C[1, 2] = 0, non-symmetric matrices).
  In the quarter vehicle this is ``k_ground = k3``, ``c_ground = c3`` with no cargo force fed back
  (:meth:`ThreeDofParams.vehicle_params`).
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

import numpy as np

from .errors import ParameterError, require_non_negative, require_positive
from .suspension import QuarterVehicleParams


class Coupling(enum.IntEnum):
    """How the securing acts on the platform in row 2 of Eq. 13 (integer values for FMU parameters)."""

    RECIPROCAL = 0
    """``k3 (z2 - z3) + c3 (dz2 - dz3)``: the cargo loads the platform (physically consistent, default)."""
    LITERAL = 1
    """``k3 z2 + c3 dz2`` as printed in Eq. 13/14: the cargo does not load the platform."""


def coupling_from(value: object) -> Coupling:
    """Return ``value`` as a :class:`Coupling` (accepts the enum, its integer value or its name, any case)."""
    if isinstance(value, Coupling):
        return value
    if isinstance(value, str):
        try:
            return Coupling[value.strip().upper()]
        except KeyError:
            pass
    elif isinstance(value, (int, np.integer)) and not isinstance(value, bool):
        try:
            return Coupling(int(value))
        except ValueError:
            pass
    allowed = ", ".join(f"{c.name} ({c.value})" for c in Coupling)
    raise ParameterError("coupling", value, f"one of {allowed}")


def _check_number(name: str, value: object, unit: str, positive: bool) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ParameterError(name, value, "a real number", unit)
    return require_positive(name, value, unit) if positive else require_non_negative(name, value, unit)


@dataclass(frozen=True)
class ThreeDofParams:
    """Parameters of the 3-DOF model of Eq. 13 (paper notation); defaults are the paper's Table 3.

    Attributes:
        m1: tire mass, kg (> 0). Table 3: 30 kg.
        k1: tire stiffness, N/m (> 0). Table 3: 400 kN/m.
        c1: tire damping, N s/m (>= 0). Not in Table 3 (Eq. 25 names it): 0.
        m2: platform mass, kg (> 0). Table 3: 4 t.
        k2: suspension stiffness, N/m (> 0). Table 3: 265 kN/m.
        c2: suspension damping, N s/m (>= 0). Table 3: 4.2 kN s/m.
        m3: cargo mass, kg (> 0). Table 3: 3 t.
        k3: equivalent securing stiffness, N/m (> 0). Table 3: 8e4 N/m.
        c3: equivalent securing damping, N s/m (>= 0). Table 3: 1.2e3 N s/m.
    """

    m1: float = 30.0
    k1: float = 400e3
    c1: float = 0.0
    m2: float = 4000.0
    k2: float = 265e3
    c2: float = 4.2e3
    m3: float = 3000.0
    k3: float = 8e4
    c3: float = 1.2e3

    def __post_init__(self) -> None:
        for name, unit, positive in (
            ("m1", "kg", True),
            ("k1", "N/m", True),
            ("c1", "N s/m", False),
            ("m2", "kg", True),
            ("k2", "N/m", True),
            ("c2", "N s/m", False),
            ("m3", "kg", True),
            ("k3", "N/m", True),
            ("c3", "N s/m", False),
        ):
            object.__setattr__(self, name, _check_number(name, getattr(self, name), unit, positive))

    @classmethod
    def paper_table3(cls) -> "ThreeDofParams":
        """The paper's Table 3 (m1 30 kg, k1 400 kN/m, c1 0, m2 4 t, k2 265 kN/m, c2 4.2 kN s/m, m3 3 t, k3 8e4 N/m,
        c3 1.2e3 N s/m)."""
        return cls()

    def vehicle_params(self, coupling: Coupling | int | str = Coupling.RECIPROCAL) -> QuarterVehicleParams:
        """The quarter vehicle (rows 1-2) of this model.

        RECIPROCAL: no ground tie (the cargo's reaction enters as the platform force input). LITERAL:
        ``k_ground = k3``, ``c_ground = c3`` (the printed row 2), to be run with no cargo force fed back.
        """
        literal = coupling_from(coupling) is Coupling.LITERAL
        return QuarterVehicleParams(
            m_tire_kg=self.m1,
            k_tire_N_per_m=self.k1,
            c_tire_Ns_per_m=self.c1,
            m_platform_kg=self.m2,
            k_suspension_N_per_m=self.k2,
            c_suspension_Ns_per_m=self.c2,
            k_ground_N_per_m=self.k3 if literal else 0.0,
            c_ground_Ns_per_m=self.c3 if literal else 0.0,
        )

    def cargo_params(self) -> "LinearCargoParams":
        """The cargo and its linear securing (row 3): m3, k3, c3."""
        return LinearCargoParams(m_cargo_kg=self.m3, k_securing_N_per_m=self.k3, c_securing_Ns_per_m=self.c3)


@dataclass(frozen=True)
class LinearCargoParams:
    """Cargo on a linear equivalent securing (Eq. 13 row 3): ``m3 z3'' = -k3 (z3 - z2) - c3 (z3' - z2')``.

    Same field names as ``securing.CargoVerticalParams`` (either can be passed to ``simulate_monolithic``).

    Attributes:
        m_cargo_kg: cargo mass m3 (> 0). Table 3: 3000 kg.
        k_securing_N_per_m: equivalent securing stiffness k3 (> 0). Table 3: 8e4 N/m.
        c_securing_Ns_per_m: equivalent securing damping c3 (>= 0). Table 3: 1.2e3 N s/m.
    """

    m_cargo_kg: float = 3000.0
    k_securing_N_per_m: float = 8e4
    c_securing_Ns_per_m: float = 1.2e3

    def __post_init__(self) -> None:
        for name, unit, positive in (
            ("m_cargo_kg", "kg", True),
            ("k_securing_N_per_m", "N/m", True),
            ("c_securing_Ns_per_m", "N s/m", False),
        ):
            object.__setattr__(self, name, _check_number(name, getattr(self, name), unit, positive))


def matrices(
    params: ThreeDofParams, coupling: Coupling | int | str = Coupling.RECIPROCAL
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Mass, damping and stiffness matrices ``(M, C, K)`` of Eq. 14 (each (3, 3); kg, N s/m, N/m).

    ``C[0, 0] = c1 + c2`` (Eq. 14 has c1 = 0). RECIPROCAL: ``K[1, 2] = -k3``, ``C[1, 2] = -c3`` (symmetric);
    LITERAL: both 0, as printed.
    """
    if not isinstance(params, ThreeDofParams):
        raise ParameterError("params", params, "a ThreeDofParams")
    p = params
    reciprocal = coupling_from(coupling) is Coupling.RECIPROCAL
    M = np.diag([p.m1, p.m2, p.m3])
    C = np.array(
        [
            [p.c1 + p.c2, -p.c2, 0.0],
            [-p.c2, p.c2 + p.c3, -p.c3 if reciprocal else 0.0],
            [0.0, -p.c3, p.c3],
        ]
    )
    K = np.array(
        [
            [p.k1 + p.k2, -p.k2, 0.0],
            [-p.k2, p.k2 + p.k3, -p.k3 if reciprocal else 0.0],
            [0.0, -p.k3, p.k3],
        ]
    )
    return M, C, K
