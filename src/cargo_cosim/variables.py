"""The variable model that ``ssp/`` and ``master/`` share: types, causality, variability, one FMU variable, values.

One FMU variable is one frozen :class:`Variable`, read once per modelDescription (``ssp.fmuinfo``) and used by
the SSP resolver (connector checks, bindings, ``--set``) and by the master (exchange plan, validation, start
values) alike; causality, variability and initial are enums, never strings compared across the code (FMI 2.0.4
section 2.2.7, FMI 3.0 section 2.4.7).

:func:`coerce` is the one conversion of a value to a variable's type: SSV parameter text, an SSP binding's typed
value, a ``--set`` text and a start value for an FMU's buffer all go through it. It raises :class:`ValueError`
with the reason only; each caller names its file, element, variable and value in its own message.
"""

from __future__ import annotations

import enum
import math
from collections.abc import Mapping
from dataclasses import dataclass

ScalarValue = float | int | bool | str | bytes


class VariableType(enum.Enum):
    """The master's value types: the FMI 2.0 scalar types (an SSP Enumeration connector maps to FMI Enumeration =
    Integer values) and the FMI 3.0 / SSP 2.0 types that none of them holds exactly.

    Each is one buffer element type of the master (:func:`cargo_cosim.master.component.buffer_type`). FMI 3.0
    Float64/Float32 travel as REAL (a double holds every Float32 exactly), Int32/Int16/UInt16/Int8/UInt8 as
    INTEGER (a 32-bit int holds each exactly); INT64 carries Int64 and UInt32 (a 64-bit int holds every UInt32),
    UINT64 carries UInt64, BINARY carries Binary values as bytes. So a 64-bit value never passes through a
    double on its way between components.
    """

    REAL = "Real"
    INTEGER = "Integer"
    BOOLEAN = "Boolean"
    STRING = "String"
    ENUMERATION = "Enumeration"
    INT64 = "Int64"
    UINT64 = "UInt64"
    BINARY = "Binary"


class Causality(enum.Enum):
    """FMI ``causality`` (FMI 2.0.4 section 2.2.7; ``structuralParameter`` is FMI 3.0's)."""

    PARAMETER = "parameter"
    STRUCTURAL_PARAMETER = "structuralParameter"  # FMI 3.0
    CALCULATED_PARAMETER = "calculatedParameter"
    INPUT = "input"
    OUTPUT = "output"
    LOCAL = "local"
    INDEPENDENT = "independent"


class Variability(enum.Enum):
    """FMI ``variability`` (FMI 2.0.4 section 2.2.7)."""

    CONSTANT = "constant"
    FIXED = "fixed"
    TUNABLE = "tunable"
    DISCRETE = "discrete"
    CONTINUOUS = "continuous"


class Initial(enum.Enum):
    """FMI ``initial`` (FMI 2.0.4 section 2.2.7): how the start value is defined."""

    EXACT = "exact"
    APPROX = "approx"
    CALCULATED = "calculated"


_PARAMETERS = (Causality.PARAMETER, Causality.CALCULATED_PARAMETER, Causality.STRUCTURAL_PARAMETER)
_NUMERIC = (VariableType.REAL, VariableType.INTEGER, VariableType.INT64, VariableType.UINT64)


@dataclass(frozen=True)
class Variable:
    """One scalar variable of an FMU, as its modelDescription declares it.

    ``depends_on``: for an output, the variables it depends on (ModelStructure/Outputs; None = not declared, i.e.
    all); ``nominal``/``min``/``max``: as declared on the variable or its declared type (None: not declared);
    ``enum_items``: (name, value) of an Enumeration's declared type; ``fmi_type``: the modelDescription's type
    element ("Real", "Float64", "Int8", ...), which SSP 2.0 connector types are checked against.
    """

    name: str
    value_reference: int
    type: VariableType
    causality: Causality
    variability: Variability
    unit: str | None = None
    depends_on: tuple[str, ...] | None = None
    description: str = ""
    nominal: float | None = None
    max: float | None = None
    min: float | None = None
    initial: Initial | None = None
    enum_items: tuple[tuple[str, int], ...] = ()
    fmi_type: str | None = None
    #: an FMI 3.0 array's dimensions (``<Dimension start=...>`` or the start value of the variable it names);
    #: () for a scalar. Its elements are variables of their own too (``ssp.flat.element_names``).
    shape: tuple[int, ...] = ()
    #: the name of the variable this one is another name of, None for the variable itself: an FMI 3.0
    #: ``<Alias>`` (of an array: each element is the base's element of the same index, ``yy[2]`` -> ``y[2]``), or
    #: in FMI 2.0 a later ScalarVariable of an alias set (same value reference and type: the first one in the
    #: modelDescription's order is the base). One variable, one value: recorded once, set by one source.
    alias_of: str | None = None

    @property
    def base_name(self) -> str:
        """The name of the variable itself (``alias_of`` or ``name``)."""
        return self.alias_of or self.name

    @property
    def is_static(self) -> bool:
        """True if the value cannot change during stepping unless the master sets it (constants, parameters)."""
        return (self.variability in (Variability.CONSTANT, Variability.FIXED, Variability.TUNABLE)
                or self.causality in _PARAMETERS)

    @property
    def settable_before_init(self) -> bool:
        """FMI 2.0 / SSP 1.0 (and FMI 3.0, section 2.4.7.5): variability != constant and (input, or initial
        exact/approx; parameters are exact)."""
        if self.variability is Variability.CONSTANT or self.causality is Causality.INDEPENDENT:
            return False
        if self.causality in (Causality.PARAMETER, Causality.STRUCTURAL_PARAMETER, Causality.INPUT):
            return True
        return self.initial in (Initial.EXACT, Initial.APPROX)

    def out_of_range(self, value: object) -> str | None:
        """A phrase like ``"below the FMU's minimum (allowed [0.001, inf])"`` if ``value`` is outside [min, max],
        else None."""
        if self.type not in _NUMERIC or not isinstance(value, (int, float)) or isinstance(value, bool):
            return None
        allowed = f"allowed [{_bound(self.min, '-inf')}, {_bound(self.max, 'inf')}]"
        if self.min is not None and value < self.min:
            return f"below the FMU's minimum ({allowed})"
        if self.max is not None and value > self.max:
            return f"above the FMU's maximum ({allowed})"
        return None


def _bound(bound: float | None, unbounded: str) -> str:
    return unbounded if bound is None else f"{bound:g}"


_TRUE = frozenset({"true", "1", "yes", "on"})
_FALSE = frozenset({"false", "0", "no", "off"})


def coerce(value: ScalarValue, vtype: VariableType, enum_items: Mapping[str, int] | None = None) -> ScalarValue:
    """``value`` (a typed value, or text to parse) as a value of ``vtype``; ValueError with the reason otherwise.

    - Real: an int or float (not a bool), or a decimal text -> float;
    - Integer: an int (not a bool), a float with an integral value, or a decimal integer text -> int;
    - Boolean: a bool, the int 0 or 1 (fmi2Boolean), or the text true/false, 1/0 (xs:boolean) and yes/no,
      on/off, any case -> bool;
    - String: a str, unchanged;
    - Enumeration: an item name of ``enum_items`` -> its value; an int (or integer text) that is an item's value
      (any int when no items are given);
    - Int64, UInt64 (FMI 3.0): as Integer, exact at any width (a Python int);
    - Binary (FMI 3.0): bytes, or hexadecimal text (xs:hexBinary) -> bytes; bytes fit no other type.
    Finiteness and ranges (of the variable, or of its integer type) are not the conversion's business: the
    callers check them where their rules ask.
    """
    if vtype is VariableType.BINARY:  # FMI 3.0 only
        if isinstance(value, (bytes, bytearray)):
            return bytes(value)
        if isinstance(value, str):
            return bytes.fromhex(value)  # as an SSV file writes it (xs:hexBinary)
        raise ValueError(f"{value!r} is not a Binary value")
    if isinstance(value, (bytes, bytearray)):
        raise ValueError(f"a Binary value {value!r} for a {vtype.value} variable")
    if vtype is VariableType.REAL:
        if isinstance(value, bool):
            raise ValueError(f"a Boolean value {value!r} for a Real variable")
        return float(value)
    if vtype is VariableType.BOOLEAN:
        if isinstance(value, bool):
            return value
        if isinstance(value, int) and value in (0, 1):  # an fmi2Boolean
            return bool(value)
        if isinstance(value, str) and value.strip().lower() in _TRUE | _FALSE:
            return value.strip().lower() in _TRUE
        raise ValueError(f"{value!r} is not a Boolean value (true/false, 1/0)")
    if vtype is VariableType.STRING:
        if isinstance(value, str):
            return value
        raise ValueError(f"{value!r} is not a String value")
    items = dict(enum_items or {})
    if vtype is VariableType.ENUMERATION and isinstance(value, str) and value in items:
        return items[value]
    number = _integer(value)
    if vtype is VariableType.ENUMERATION and items and number not in items.values():
        raise ValueError(f"{value!r} is not an item of the enumeration (items: {sorted(items)})")
    return number


def _integer(value: ScalarValue) -> int:
    if value is True or value is False:
        raise ValueError(f"a Boolean value {value!r} for an Integer variable")
    if isinstance(value, str):
        return int(value)
    if isinstance(value, float) and not (math.isfinite(value) and value.is_integer()):
        raise ValueError(f"{value!r} is not an integer")
    return int(value)


__all__ = ["Causality", "Initial", "ScalarValue", "Variability", "Variable", "VariableType", "coerce"]
