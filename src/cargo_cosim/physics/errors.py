"""Errors raised by the physics layer.

Kept inside ``physics`` (not in ``cargo_cosim.errors``) so that the physics layer, which is bundled into every FMU,
imports with numpy/scipy alone.
"""

from __future__ import annotations

from typing import SupportsFloat


class ParameterError(ValueError):
    """A physical parameter is outside its allowed range.

    The message names the parameter, its value and the allowed range, e.g.
    ``m_tire = -3.0 kg is not allowed: must be > 0``.
    """

    def __init__(self, name: str, value: object, allowed: str, unit: str = "") -> None:
        self.name = name
        self.value = value
        self.allowed = allowed
        self.unit = unit
        unit_text = f" {unit}" if unit else ""
        super().__init__(f"{name} = {value!r}{unit_text} is not allowed: must be {allowed}")


class MonolithicSolveError(RuntimeError):
    """The monolithic reference solve failed: ``solve_ivp`` failed (message from scipy) or the force law returned a
    non-finite value. A failed run, not bad input: the CLI exits with 1."""


def require_positive(name: str, value: SupportsFloat, unit: str = "") -> float:
    """Return ``value`` as float if it is finite and > 0, else raise :class:`ParameterError`."""
    v = float(value)
    if not (v > 0.0 and v < float("inf")):
        raise ParameterError(name, value, "> 0 and finite", unit)
    return v


def require_non_negative(name: str, value: SupportsFloat, unit: str = "") -> float:
    """Return ``value`` as float if it is finite and >= 0, else raise :class:`ParameterError`."""
    v = float(value)
    if not (v >= 0.0 and v < float("inf")):
        raise ParameterError(name, value, ">= 0 and finite", unit)
    return v


def require_in_range(name: str, value: float, low: float, high: float, unit: str = "") -> float:
    """Return ``value`` as float if ``low <= value <= high``, else raise :class:`ParameterError`."""
    v = float(value)
    if not (low <= v <= high):
        raise ParameterError(name, value, f"in [{low}, {high}]", unit)
    return v
