"""An FMU's modelDescription.xml as data, read once with FMPy (validated, never instantiated) and cached.

The SSP resolver (connector checks, bindings, ``--set``) and the master's components
(:class:`cargo_cosim.master.fmu2.Fmu2Component`) read the same :class:`FmuInfo`: one read per FMU file (cached
by path, mtime and size), one variable type (:class:`cargo_cosim.variables.Variable`).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Dict, Optional, Tuple

from ..errors import SspError
from ..variables import Causality, Initial, Variability, Variable, VariableType
from .model import BaseUnit, Unit

__all__ = ["FmuVariable", "FmuInfo", "read_fmu_info", "variables_of"]

FmuVariable = Variable
"""One variable of the FMU (the shared variable model)."""

_FMI_TYPES = {"Real": VariableType.REAL, "Integer": VariableType.INTEGER, "Boolean": VariableType.BOOLEAN,
              "String": VariableType.STRING, "Enumeration": VariableType.ENUMERATION,
              # FMI 3.0 types as the master exchanges them (cargo_cosim.master.fmu3: Float32 widens to a double
              # exactly, the small integers fit a 32-bit Integer exactly); Int64/UInt32/UInt64, Binary, Clock and
              # arrays are not exchanged and stay out (a connector naming one is "not a variable of the FMU")
              "Float64": VariableType.REAL, "Float32": VariableType.REAL, "Int32": VariableType.INTEGER,
              "Int16": VariableType.INTEGER, "UInt16": VariableType.INTEGER, "Int8": VariableType.INTEGER,
              "UInt8": VariableType.INTEGER}


@dataclass(frozen=True)
class FmuInfo:
    path: Path
    model_name: str
    fmi_version: str
    co_simulation: bool
    variables: Dict[str, FmuVariable]
    units: Dict[str, Unit]
    guid: Optional[str] = None
    model_identifier: Optional[str] = None  # of the CoSimulation interface
    default_step_size_s: Optional[float] = None  # DefaultExperiment stepSize


def variables_of(md: Any) -> Dict[str, Variable]:
    """Name -> :class:`Variable` of the scalar variables of an ``fmpy`` model description (FMI 2.0 or 3.0 types
    the master exchanges; arrays and other types left out: a connector naming one is "not a variable of the
    FMU")."""
    depends: Dict[str, Optional[Tuple[str, ...]]] = {}
    for unknown in getattr(md, "outputs", None) or ():
        deps = unknown.dependencies
        depends[unknown.variable.name] = None if deps is None else tuple(v.name for v in deps)
    variables = {}
    for v in md.modelVariables:
        vtype = _FMI_TYPES.get(v.type)
        if vtype is None or getattr(v, "dimensions", None):
            continue
        declared = v.declaredType
        unit = v.unit or (declared.unit if declared is not None else None)
        items: Tuple[Tuple[str, int], ...] = ()
        if vtype is VariableType.ENUMERATION and declared is not None:
            items = tuple((i.name, int(i.value)) for i in declared.items)
        variables[v.name] = Variable(
            name=v.name, value_reference=int(v.valueReference), type=vtype,
            causality=Causality(v.causality or "local"), variability=Variability(v.variability or "continuous"),
            unit=unit, depends_on=depends.get(v.name), description=v.description or "",
            nominal=_declared(v, "nominal"), max=_declared(v, "max"), min=_declared(v, "min"),
            initial=None if v.initial is None else Initial(v.initial), enum_items=items, fmi_type=v.type)
    return variables


def _declared(v: Any, attribute: str) -> Optional[float]:
    """``nominal``/``min``/``max`` as declared on the variable, else on its declared type, else None."""
    for source in (v, v.declaredType):
        value = getattr(source, attribute, None) if source is not None else None
        if value is not None:
            return _number(value)
    return None


def _number(text: object) -> Optional[float]:
    try:
        return None if text is None else float(text)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        return None


@functools.lru_cache(maxsize=64)
def _read(path: Path, mtime_ns: int, size: int) -> FmuInfo:
    from fmpy.model_description import read_model_description

    try:
        md = read_model_description(str(path))
    except Exception as exc:  # fmpy raises bare Exceptions for invalid FMUs
        raise SspError(f"{path}: cannot read the FMU's modelDescription.xml: {exc}") from None
    units = {}
    for u in md.unitDefinitions or ():
        b = u.baseUnit
        base = None if b is None else BaseUnit(b.kg, b.m, b.s, b.A, b.K, b.mol, b.cd, b.rad,
                                               float(b.factor), float(b.offset))
        units[u.name] = Unit(u.name, base)
    co_simulation = md.coSimulation
    step = getattr(md.defaultExperiment, "stepSize", None) if md.defaultExperiment is not None else None
    return FmuInfo(path, md.modelName, md.fmiVersion, co_simulation is not None, variables_of(md), units, md.guid,
                   co_simulation.modelIdentifier if co_simulation is not None else None,
                   None if step is None else float(step))


def read_fmu_info(path: Path) -> FmuInfo:
    """Read (and cache by path, mtime and size) the model description of the FMU at ``path`` (an .fmu file or
    an unpacked FMU folder)."""
    path = Path(path).resolve()
    described = path / "modelDescription.xml" if path.is_dir() else path
    if not described.is_file():
        raise SspError(f"{path}: FMU file not found")
    st = described.stat()
    return _read(path, st.st_mtime_ns, st.st_size)
