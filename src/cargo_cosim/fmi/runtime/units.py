"""SI units of the FMU variables and their FMI 2.0 ``<BaseUnit>`` exponents.

FMI 2.0 (section 2.2.2) describes a unit by the exponents of the seven SI base units plus ``rad`` and a
``factor``/``offset`` to SI: value_SI = factor * value + offset. All our variables are SI already, so every
factor is 1 and every offset 0; only the exponents differ. A variable whose unit is not in :data:`UNITS` is a
programming error caught when the model description is written (:func:`base_unit_exponents`).
"""

from __future__ import annotations

from typing import Dict, Mapping

# exponent names in the order of the FMI 2.0 schema (fmi2Unit.xsd: kg m s A K mol cd rad)
BASE_UNIT_ATTRIBUTES = ("kg", "m", "s", "A", "K", "mol", "cd", "rad")

# unit string (as written in the modelDescription) -> non-zero SI base-unit exponents
UNITS: Mapping[str, Mapping[str, int]] = {
    "1": {},  # dimensionless (strain, utilization, counts)
    "s": {"s": 1},
    "m": {"m": 1},
    "m2": {"m": 2},
    "m3": {"m": 3},  # displacement PSD Gd(n) [m^2 / (cycles/m)] = m^3
    "1/m": {"m": -1},  # spatial frequency [cycles/m]
    "m/s": {"m": 1, "s": -1},
    "m/s2": {"m": 1, "s": -2},
    "kg": {"kg": 1},
    "N": {"kg": 1, "m": 1, "s": -2},
    "N/m": {"kg": 1, "s": -2},
    "N.s/m": {"kg": 1, "s": -1},
    "Pa": {"kg": 1, "m": -1, "s": -2},
    "J": {"kg": 1, "m": 2, "s": -2},
    "W": {"kg": 1, "m": 2, "s": -3},
    "Hz": {"s": -1},
    "rad": {"rad": 1},
}


def base_unit_exponents(unit: str) -> Dict[str, int]:
    """Return the non-zero SI base-unit exponents of ``unit`` (e.g. ``"N/m"`` -> ``{"kg": 1, "s": -2}``).

    Raises ``KeyError`` naming the unit and the known units if ``unit`` is not declared in :data:`UNITS`.
    """
    try:
        return dict(UNITS[unit])
    except KeyError:
        raise KeyError(f"unit {unit!r} has no SI base-unit definition; known units: {sorted(UNITS)}") from None
