"""FMI 2.0 scalar variables that carry what plain pythonfmu variables lack: unit, min, max, nominal.

pythonfmu's ``Real`` writes only ``start``; these subclasses add the attributes of the FMI 2.0 ``fmi2RealType``
(unit, min, max, nominal) and, for outputs, the list of variables the output depends on at the same time
instant (``ModelStructure/Outputs/Unknown/@dependencies``). Numbers are written with ``repr`` so that a value
read back from the modelDescription is the same double (pythonfmu's ``%.16g`` can lose the last bit).
"""

from __future__ import annotations

from typing import Optional, Sequence
from xml.etree.ElementTree import Element

from pythonfmu.variables import Boolean, Integer, Real

from .units import base_unit_exponents


def _number(value: float) -> str:
    """Shortest text that reads back as the same double (``repr``), for ``min``/``max``/``nominal``/``start``."""
    return repr(float(value))


class _Described:
    """Mix-in: a full-sentence description is required and outputs may declare their direct dependencies."""

    depends_on: Optional[Sequence[str]]

    @staticmethod
    def _check_description(name: str, description: str) -> str:
        text = (description or "").strip()
        if not text.endswith(".") or len(text.split()) < 3:
            raise ValueError(f"variable {name!r}: the description must be a full sentence ending in '.', got {text!r}")
        return text


class RealVariable(Real, _Described):
    """A Real variable with ``unit`` (must be in :data:`units.UNITS`), optional ``min``/``max``/``nominal``.

    ``depends_on`` (outputs only): names of the inputs the output depends on directly (``()`` = none, i.e. it is a
    function of the internal state only; ``None`` = not declared, which FMI reads as "depends on all inputs").
    """

    def __init__(
        self,
        name: str,
        *,
        unit: str,
        description: str,
        min: Optional[float] = None,
        max: Optional[float] = None,
        nominal: Optional[float] = None,
        depends_on: Optional[Sequence[str]] = None,
        **kwargs,
    ) -> None:
        base_unit_exponents(unit)  # fail early on an undeclared unit
        super().__init__(name, description=self._check_description(name, description), **kwargs)
        if min is not None and max is not None and not float(min) <= float(max):
            raise ValueError(f"variable {name!r}: min = {min} > max = {max}")
        self.unit = unit
        self.min = None if min is None else float(min)
        self.max = None if max is None else float(max)
        self.nominal = None if nominal is None else float(nominal)
        self.depends_on = None if depends_on is None else tuple(depends_on)

    def to_xml(self) -> Element:
        element = super().to_xml()
        real = element.find("Real")
        start = self.start
        real.attrib.clear()
        real.set("unit", self.unit)
        for key in ("min", "max", "nominal"):
            value = getattr(self, key)
            if value is not None:
                real.set(key, _number(value))
        if start is not None:
            real.set("start", _number(start))
        return element


class IntegerVariable(Integer, _Described):
    """An Integer variable with optional ``min``/``max`` (FMI 2.0 Integer has no unit)."""

    def __init__(
        self,
        name: str,
        *,
        description: str,
        min: Optional[int] = None,
        max: Optional[int] = None,
        depends_on: Optional[Sequence[str]] = None,
        **kwargs,
    ) -> None:
        super().__init__(name, description=self._check_description(name, description), **kwargs)
        if min is not None and max is not None and not int(min) <= int(max):
            raise ValueError(f"variable {name!r}: min = {min} > max = {max}")
        self.unit = None
        self.min = None if min is None else int(min)
        self.max = None if max is None else int(max)
        self.depends_on = None if depends_on is None else tuple(depends_on)

    def to_xml(self) -> Element:
        element = super().to_xml()
        integer = element.find("Integer")
        start = integer.attrib.pop("start", None)
        integer.attrib.clear()
        for key in ("min", "max"):
            value = getattr(self, key)
            if value is not None:
                integer.set(key, str(int(value)))
        if start is not None:
            integer.set("start", str(int(start)))
        return element


class BooleanVariable(Boolean, _Described):
    """A Boolean variable (flags such as ``slack`` and ``overload``)."""

    def __init__(self, name: str, *, description: str, depends_on: Optional[Sequence[str]] = None, **kwargs) -> None:
        super().__init__(name, description=self._check_description(name, description), **kwargs)
        self.unit = None
        self.min = None
        self.max = None
        self.depends_on = None if depends_on is None else tuple(depends_on)
