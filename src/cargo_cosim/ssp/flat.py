"""The flattened system: what the master needs from an SSP system, and nothing else.

The SSP reader (this package) resolves an .ssp/.ssd (variant, parameter sets, SSP 1.0 binding precedence, nested
systems, system-level connectors, unit conversion, transformations, ``--set`` overrides) into one
:class:`FlatSystem`. The master (``cargo_cosim.master``) takes a ``FlatSystem`` and runs it; it never reads XML.
All objects are frozen: no runtime state lives on them.
"""

from __future__ import annotations

import enum
import itertools
from dataclasses import dataclass, field
from pathlib import Path
from typing import List, Mapping, Optional, Tuple, Union

ScalarValue = Union[float, int, bool, str, bytes]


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


#: The SSP 1.0 / FMI 2.0 type names (the others are SSP 2.0 / FMI 3.0 only).
SSP1_TYPE_NAMES = frozenset(("Real", "Integer", "Boolean", "String", "Enumeration"))

#: Inclusive value range of each integer type by its FMI name (FMI 3.0.2 section 2.4.7.4 "fmi3Int8 ... fmi3UInt64"
#: are the C99 exact-width types; FMI 2.0's Integer is a 32-bit int): a connection or a start value is exact
#: only when every value of the source fits the target's range.
INTEGER_RANGES = {
    "Int8": (-2**7, 2**7 - 1), "UInt8": (0, 2**8 - 1), "Int16": (-2**15, 2**15 - 1), "UInt16": (0, 2**16 - 1),
    "Int32": (-2**31, 2**31 - 1), "Integer": (-2**31, 2**31 - 1), "UInt32": (0, 2**32 - 1),
    "Int64": (-2**63, 2**63 - 1), "UInt64": (0, 2**64 - 1),
}


def element_names(name: str, shape: Tuple[int, ...]) -> List[str]:
    """The names of the elements of an array variable of ``shape``, in FMI's row-major order (FMI 3.0.2 section
    2.4.7.6 "serialized in row major order"), 1-based as FMI's structured names write them: ``x[1]``, ``x[2]`` or
    ``m[1,1]``, ``m[1,2]``, ... The master and the SSP layer exchange an array element by element under these
    names; ``name`` itself for a scalar (``shape == ()``)."""
    if not shape:
        return [name]
    return [f"{name}[{','.join(str(i + 1) for i in index)}]"
            for index in itertools.product(*(range(n) for n in shape))]


@dataclass(frozen=True)
class VariableRef:
    """One variable of one component: ``component`` is the dotted instance path (``sub.road`` when nested)."""

    component: str
    variable: str

    def __str__(self) -> str:
        return f"{self.component}.{self.variable}"


@dataclass(frozen=True)
class FlatComponent:
    """One FMU instance.

    ``start_values`` holds every value to set before initialization (FMU variable name -> value), already resolved
    by SSP 1.0 precedence and overrides, typed as the FMU declares the variable.
    """

    name: str
    fmu_path: Path
    start_values: Mapping[str, ScalarValue] = field(default_factory=dict)


@dataclass(frozen=True)
class FlatConnection:
    """``target = factor * source + offset`` for Real; ``mapping`` maps source to target for Integer/Boolean/Enum.

    A source value that is not a key of ``mapping`` passes unchanged (``mapping.get(v, v)``).

    ``factor``/``offset`` combine the unit conversion across the connection (unless suppressUnitConversion) and an
    SSP LinearTransformation. ``mapping`` is None when the value passes unchanged.
    """

    source: VariableRef
    target: VariableRef
    type: VariableType = VariableType.REAL
    factor: float = 1.0
    offset: float = 0.0
    mapping: Optional[Mapping[ScalarValue, ScalarValue]] = None


@dataclass(frozen=True)
class DefaultExperiment:
    """Experiment defaults from the SSD (``DefaultExperiment`` and the step-size annotation); None where absent."""

    start_time: Optional[float] = None
    stop_time: Optional[float] = None
    step_size: Optional[float] = None


@dataclass(frozen=True)
class FlatSystem:
    """A resolved system: components, connections between them, experiment defaults and where it came from."""

    name: str
    components: Tuple[FlatComponent, ...]
    connections: Tuple[FlatConnection, ...]
    default_experiment: DefaultExperiment = DefaultExperiment()
    source_file: Optional[Path] = None
    #: Notes from resolving, e.g. parameter names that matched nothing and were ignored (SSP 1.0 allows that).
    warnings: Tuple[str, ...] = ()

    def component(self, name: str) -> FlatComponent:
        for comp in self.components:
            if comp.name == name:
                return comp
        raise KeyError(name)
