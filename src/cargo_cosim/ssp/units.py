"""Unit conversion between SSP/FMI units.

A unit's ``BaseUnit`` gives ``value_SI = factor * value + offset`` with SI base exponents (kg, m, s, A, K, mol,
cd, rad). Converting a value ``x`` from unit 1 to unit 2 of the same exponents:

    y = (factor1 * x + offset1 - offset2) / factor2 = (factor1/factor2) * x + (offset1 - offset2)/factor2

so the conversion is the affine map ``(a, b) = (factor1/factor2, (offset1 - offset2)/factor2)``. Example: mm -> m
has factor1 = 1e-3, factor2 = 1, hence a = 1e-3. Units of the same name convert with (1, 0) even without a
BaseUnit; units of different names need a BaseUnit on both sides.
"""

from __future__ import annotations

from typing import Mapping, Optional, Tuple, overload

from .model import Unit

__all__ = ["Affine", "conversion", "compose", "equivalent"]

Affine = Tuple[float, float]
_SI = ("kg", "m", "s", "A", "K", "mol", "cd", "rad")


def _describe(unit: Unit) -> str:
    if unit.base_unit is None:
        return repr(unit.name)
    b = unit.base_unit
    dims = "*".join(f"{n}^{e}" for n, e in zip(_SI, b.exponents) if e) or "1"
    return f"{unit.name!r} ({dims})"


def conversion(source: Unit, target: Unit) -> Affine:
    """The affine map from values in ``source`` to values in ``target``; ValueError if they are incompatible."""
    if source.name == target.name:
        return (1.0, 0.0)
    if source.base_unit is None or target.base_unit is None:
        missing = source if source.base_unit is None else target
        raise ValueError(f"cannot convert {source.name!r} to {target.name!r}: unit {missing.name!r} has no "
                         "BaseUnit definition")
    s, t = source.base_unit, target.base_unit
    if s.exponents != t.exponents:
        raise ValueError(f"incompatible units {_describe(source)} and {_describe(target)}")
    return (s.factor / t.factor, (s.offset - t.offset) / t.factor)


def equivalent(a: Unit, b: Unit) -> bool:
    """Same name, or both defined with identical exponents, factor and offset."""
    if a.name == b.name:
        return True
    return a.base_unit is not None and a.base_unit == b.base_unit


def compose(first: Affine, then: Affine) -> Affine:
    """``then(first(x))`` for ``x -> a x + b`` maps."""
    a1, b1 = first
    a2, b2 = then
    return (a2 * a1, a2 * b1 + b2)


def apply(affine: Affine, value: float) -> float:
    return affine[0] * value + affine[1]


@overload
def maybe_unit(name: str, *tables: Mapping[str, Unit]) -> Unit: ...
@overload
def maybe_unit(name: None, *tables: Mapping[str, Unit]) -> None: ...
@overload
def maybe_unit(name: Optional[str], *tables: Mapping[str, Unit]) -> Optional[Unit]: ...


def maybe_unit(name: Optional[str], *tables: Mapping[str, Unit]) -> Optional[Unit]:
    """Look ``name`` up in the given unit tables (mappings name -> Unit); a name-only Unit when not found."""
    if name is None:
        return None
    for table in tables:
        if table and name in table:
            return table[name]
    return Unit(name, None)
