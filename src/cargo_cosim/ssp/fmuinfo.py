"""What the resolver needs from an FMU's modelDescription.xml, read with FMPy (validated, never instantiated)."""

from __future__ import annotations

import functools
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Dict, Optional, Tuple

from ..errors import SspError
from .flat import ScalarValue, VariableType, element_names
from .model import BaseUnit, Unit

__all__ = ["FmuVariable", "FmuInfo", "read_fmu_info"]

_FMI_TYPES = {"Real": VariableType.REAL, "Integer": VariableType.INTEGER, "Boolean": VariableType.BOOLEAN,
              "String": VariableType.STRING, "Enumeration": VariableType.ENUMERATION,
              # FMI 3.0 types as the master exchanges them (cargo_cosim.master.fmu3 and VariableType's doc);
              # Clock variables and arrays are not exchanged and stay out (a connector naming one is "not a
              # variable of the FMU")
              "Float64": VariableType.REAL, "Float32": VariableType.REAL, "Int32": VariableType.INTEGER,
              "Int16": VariableType.INTEGER, "UInt16": VariableType.INTEGER, "Int8": VariableType.INTEGER,
              "UInt8": VariableType.INTEGER, "Int64": VariableType.INT64, "UInt32": VariableType.INT64,
              "UInt64": VariableType.UINT64, "Binary": VariableType.BINARY}
_NUMERIC = (VariableType.REAL, VariableType.INTEGER, VariableType.INT64, VariableType.UINT64)
# arrays the master exchanges (element by element: cargo_cosim.master.fmu3); String and Binary arrays are not
_ARRAY_TYPES = _NUMERIC + (VariableType.BOOLEAN, VariableType.ENUMERATION)


@dataclass(frozen=True)
class FmuVariable:
    name: str
    type: VariableType
    causality: str
    variability: str
    initial: Optional[str]
    unit: Optional[str]
    enum_items: Tuple[Tuple[str, int], ...] = ()
    min: Optional[float] = None  # declared range (Real/Integer/Enumeration), inclusive; None = unbounded
    max: Optional[float] = None
    fmi_type: Optional[str] = None  # the modelDescription's type element ("Real", "Float64", "Int8", ...)
    #: an FMI 3.0 array's dimensions (``<Dimension start=...>`` or the start value of the variable it names);
    #: () for a scalar. Its elements are variables of their own too, named by ``element_names``.
    shape: Tuple[int, ...] = ()

    def out_of_range(self, value: ScalarValue) -> Optional[str]:
        """A phrase like ``"below the minimum 0.001"`` if ``value`` is outside [min, max], else None."""
        if self.type not in _NUMERIC or isinstance(value, bool) or not isinstance(value, (int, float)):
            return None
        allowed = f"allowed [{_fmt(self.min, '-inf')}, {_fmt(self.max, 'inf')}]"
        if self.min is not None and value < self.min:
            return f"below the FMU's minimum ({allowed})"
        if self.max is not None and value > self.max:
            return f"above the FMU's maximum ({allowed})"
        return None

    @property
    def settable_before_init(self) -> bool:
        """FMI 2.0 / SSP 1.0 (and FMI 3.0, section 2.4.7.5): variability != constant and (input, or initial
        exact/approx; parameters are exact)."""
        if self.variability == "constant" or self.causality == "independent":
            return False
        if self.causality in ("parameter", "structuralParameter", "input"):
            return True
        return self.initial in ("exact", "approx")


@dataclass(frozen=True)
class FmuInfo:
    path: Path
    model_name: str
    fmi_version: str
    co_simulation: bool
    variables: Dict[str, FmuVariable]
    units: Dict[str, Unit]
    guid: Optional[str] = None
    #: the FMI 3.0 interfaces other than co-simulation it declares ("ModelExchange", "ScheduledExecution")
    other_interfaces: Tuple[str, ...] = ()


def _fmt(bound: Optional[float], unbounded: str) -> str:
    return unbounded if bound is None else f"{bound:g}"


def _number(text: object) -> Optional[float]:
    """A declared min/max: an int where the text is one (a 64-bit bound stays exact), else a float."""
    if text is None:
        return None
    try:
        return int(str(text))
    except ValueError:
        pass
    try:
        return float(str(text))
    except ValueError:
        return None


@functools.lru_cache(maxsize=64)
def _read(path: Path, mtime_ns: int, size: int) -> FmuInfo:
    from fmpy.model_description import read_model_description  # noqa: PLC0415 -- FMPy only when an FMU is read

    try:
        md = read_model_description(str(path))
    except Exception as exc:  # noqa: BLE001 -- fmpy raises bare Exceptions for invalid FMUs
        raise SspError(f"{path}: cannot read the FMU's modelDescription.xml: {exc}") from None
    units = {}
    for u in md.unitDefinitions or ():
        b = u.baseUnit
        base = None if b is None else BaseUnit(b.kg, b.m, b.s, b.A, b.K, b.mol, b.cd, b.rad,
                                               float(b.factor), float(b.offset))
        units[u.name] = Unit(u.name, base)
    variables = {}
    for v in md.modelVariables:
        vtype = _FMI_TYPES.get(v.type)
        shape = tuple(int(n) for n in getattr(v, "shape", None) or ())
        if vtype is None or (shape and vtype not in _ARRAY_TYPES):
            continue
        declared = v.declaredType
        unit = v.unit or (declared.unit if declared is not None else None)
        items: Tuple[Tuple[str, int], ...] = ()
        if vtype is VariableType.ENUMERATION and declared is not None:
            items = tuple((i.name, int(i.value)) for i in declared.items)
        low = v.min if v.min is not None else (declared.min if declared is not None else None)
        high = v.max if v.max is not None else (declared.max if declared is not None else None)
        variables[v.name] = FmuVariable(v.name, vtype, v.causality or "local", v.variability or "continuous",
                                        v.initial, unit, items, _number(low), _number(high), v.type, shape)
        if shape:  # each element is a scalar variable of the same kind
            for element in element_names(v.name, shape):
                variables[element] = replace(variables[v.name], name=element, shape=())
    others = tuple(name for name, kind in (("ModelExchange", md.modelExchange),
                                           ("ScheduledExecution", getattr(md, "scheduledExecution", None)))
                   if kind is not None)
    return FmuInfo(path, md.modelName, md.fmiVersion, md.coSimulation is not None, variables, units, md.guid,
                   others)


def read_fmu_info(path: Path) -> FmuInfo:
    """Read (and cache by path, mtime and size) the model description of the FMU at ``path``."""
    path = Path(path).resolve()
    if not path.is_file():
        raise SspError(f"{path}: FMU file not found")
    st = path.stat()
    return _read(path, st.st_mtime_ns, st.st_size)
