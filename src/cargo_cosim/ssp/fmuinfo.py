"""An FMU's modelDescription.xml as data, read once with FMPy (validated, never instantiated) and cached.

The SSP resolver (connector checks, bindings, ``--set``) and the master's components
(:class:`cargo_cosim.master.fmu_base.FmuComponentBase`) parse the same modelDescription once per FMU file
(:func:`model_description`, cached by path, mtime and size), and the resolver and the FMI 2.0 adapter see its
variables as one type (:class:`cargo_cosim.variables.Variable`, :func:`variables_of`).
"""

from __future__ import annotations

import functools
import math
import zipfile
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, Dict, Mapping, Optional, Tuple, Union

from ..errors import SspError
from ..variables import Causality, Initial, Variability, Variable, VariableType
from .flat import element_names
from .model import BaseUnit, Unit
from .xmlsafe import parse_bytes, parse_file

__all__ = ["FmuInfo", "FmuVariable", "alias_bases", "array_shapes", "array_start_texts", "model_description",
           "read_fmu_info", "variables_of"]

FmuVariable = Variable
"""One variable of the FMU (the shared variable model)."""

_FMI_TYPES = {"Real": VariableType.REAL, "Integer": VariableType.INTEGER, "Boolean": VariableType.BOOLEAN,
              "String": VariableType.STRING, "Enumeration": VariableType.ENUMERATION,
              # FMI 3.0 types as the master exchanges them (cargo_cosim.master.fmu3 and VariableType's doc);
              # Clock variables are not exchanged and stay out (a connector naming one is "not a variable of
              # the FMU")
              "Float64": VariableType.REAL, "Float32": VariableType.REAL, "Int32": VariableType.INTEGER,
              "Int16": VariableType.INTEGER, "UInt16": VariableType.INTEGER, "Int8": VariableType.INTEGER,
              "UInt8": VariableType.INTEGER, "Int64": VariableType.INT64, "UInt32": VariableType.INT64,
              "UInt64": VariableType.UINT64, "Binary": VariableType.BINARY}
_NUMERIC = (VariableType.REAL, VariableType.INTEGER, VariableType.INT64, VariableType.UINT64)
# arrays the master exchanges (element by element: cargo_cosim.master.fmu3)
_ARRAY_TYPES = _NUMERIC + (VariableType.BOOLEAN, VariableType.ENUMERATION, VariableType.STRING, VariableType.BINARY)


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


#: The most elements an array may have: the master lists and exchanges each as a variable of its own (one
#: Variable and one value reference each), so a structural parameter of 10^9 must not get that far.
MAX_ARRAY_ELEMENTS = 100_000


def array_shapes(md: Any, structural: Optional[Mapping[str, object]] = None) -> Dict[str, Tuple[int, ...]]:
    """Name -> the dimensions of each variable of an ``fmpy`` model description (() for a scalar) with the
    structural parameters at the values of ``structural`` (variable name -> value; the others at their start).

    FMI 3.0 (section 2.4.7.6, ``<Dimension>``): a dimension is its ``start``, or the value of the structural
    parameter (or constant) its ``valueReference`` names. So once the master has chosen the structural
    parameters' values, the sizes follow from them without asking the FMU: the SSP loader checks connectors
    against these shapes, and :class:`cargo_cosim.master.fmu3.Fmu3Component` lists its array elements by them.
    A value that is not a size (negative, not an integer) is refused naming the parameter."""
    given = structural or {}
    shapes: Dict[str, Tuple[int, ...]] = {}
    for v in md.modelVariables:
        shape = []
        for d in getattr(v, "dimensions", None) or ():
            if d.start is not None:
                shape.append(int(d.start))
                continue
            sizing = d.variable  # fmpy resolves the valueReference to the variable
            value = given.get(sizing.name, sizing.start)
            if isinstance(value, bool) or not isinstance(value, (int, str)) or not str(value).strip().isdigit():
                raise SspError(f"{sizing.name} = {value!r} sizes the array {v.name!r}: an array size must be an "
                               "integer >= 0")
            shape.append(int(value))
        if math.prod(shape) > MAX_ARRAY_ELEMENTS:
            raise SspError(f"the array {v.name!r} would have {math.prod(shape)} elements (dimensions "
                           f"{'x'.join(map(str, shape))}), more than the {MAX_ARRAY_ELEMENTS} the master exchanges "
                           "one by one")
        shapes[v.name] = tuple(shape)
    return shapes


def variables_of(md: Any, structural: Optional[Mapping[str, object]] = None) -> Dict[str, Variable]:
    """Name -> :class:`Variable` of the variables of an ``fmpy`` model description that the master exchanges:
    FMI 2.0 and 3.0 scalars, and the elements of the arrays it exchanges (``element_names``: ``x[1]``, ... each a
    scalar of the array's kind); other types left out (a connector naming one is "not a variable of the FMU").
    Arrays have the sizes that the structural parameters' values in ``structural`` give (:func:`array_shapes`).
    Aliases (:attr:`Variable.alias_of`: FMI 3.0 ``<Alias>``, which FMPy lists as variables of their own after
    the others, and FMI 2.0 alias sets) have the base's type, causality and unit."""
    shapes = array_shapes(md, structural)
    depends: Dict[str, Optional[Tuple[str, ...]]] = {}
    for unknown in getattr(md, "outputs", None) or ():
        deps = unknown.dependencies
        depends[unknown.variable.name] = None if deps is None else tuple(v.name for v in deps)
    bases = alias_bases(md)
    variables: Dict[str, Variable] = {}
    for v in md.modelVariables:
        vtype = _FMI_TYPES.get(v.type)
        shape = shapes[v.name]
        if vtype is None or (shape and vtype not in _ARRAY_TYPES):
            continue
        base = bases.get(v.name)
        declared = v.declaredType
        unit = v.unit or (declared.unit if declared is not None else None)
        items: Tuple[Tuple[str, int], ...] = ()
        if vtype is VariableType.ENUMERATION and declared is not None:
            items = tuple((i.name, int(i.value)) for i in declared.items)
        variables[v.name] = Variable(
            name=v.name, value_reference=int(v.valueReference), type=vtype,
            causality=Causality(v.causality or "local"), variability=Variability(v.variability or "continuous"),
            unit=unit, depends_on=depends.get(base or v.name), description=v.description or "",
            nominal=_declared(v, "nominal"), max=_declared(v, "max"), min=_declared(v, "min"),
            initial=None if v.initial is None else Initial(v.initial), enum_items=items, fmi_type=v.type,
            shape=shape, alias_of=base)
        if shape:  # each element is a scalar variable of the same kind (an alias's: another name of the base's)
            for element, of in zip(element_names(v.name, shape), element_names(base or v.name, shape)):
                variables[element] = replace(variables[v.name], name=element, shape=(),
                                             alias_of=of if base else None)
    return variables


def alias_bases(md: Any) -> Dict[str, str]:
    """Alias name -> the name of the variable it is another name of, for an ``fmpy`` model description.

    FMI 3.0 (section 2.4.7.1, ``<Alias>``): an alias is another name of its variable, not a variable of its own;
    FMPy 0.3.32 lists each as one more ModelVariable with ``alias`` set to the base. FMI 2.0 (section 2.2.7):
    the ScalarVariables with one value reference and one base type (Enumeration sharing Integer's, as the
    fmi2GetInteger family does) are one alias set, one value; the first in the modelDescription is the base."""
    out: Dict[str, str] = {}
    if str(md.fmiVersion).startswith("3"):
        for v in md.modelVariables:
            base = getattr(v, "alias", None)
            if base is not None:
                out[v.name] = base.name
        return out
    first: Dict[Tuple[str, int], str] = {}
    for v in md.modelVariables:
        family = "Integer" if v.type == "Enumeration" else str(v.type)
        name = first.setdefault((family, int(v.valueReference)), v.name)
        if name != v.name:
            out[v.name] = name
    return out


def _declared(v: Any, attribute: str) -> Union[int, float, None]:
    """``nominal``/``min``/``max`` as declared on the variable, else on its declared type, else None."""
    for source in (v, v.declaredType):
        value = getattr(source, attribute, None) if source is not None else None
        if value is not None:
            return _number(value)
    return None


def _number(text: object) -> Union[int, float, None]:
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
def _parse(path: Path, mtime_ns: int, size: int) -> Any:
    from fmpy.model_description import read_model_description  # noqa: PLC0415 -- FMPy only when an FMU is read

    try:
        md = read_model_description(str(path))
    except Exception as exc:  # noqa: BLE001 -- fmpy raises bare Exceptions for invalid FMUs
        raise SspError(f"{path}: cannot read the FMU's modelDescription.xml: {exc}") from None
    _unsigned_bounds(md, path)
    return md


def _unsigned_bounds(md: Any, path: Path) -> None:
    """FMPy 0.3.32 reads ``min``/``max`` of the FMI 3.0 Float and Int types but not of UInt8..UInt64 (its
    attribute list is chosen by the type name starting with "Float" or "Int"): put them back from the file, so
    that a UInt start value or structural parameter is checked against its range like the others."""
    unsigned = {v.name: v for v in md.modelVariables if str(v.type).startswith("UInt")}
    if not unsigned:
        return
    if path.is_dir():
        data = (path / "modelDescription.xml").read_bytes()
    else:
        with zipfile.ZipFile(path) as archive:
            data = archive.read("modelDescription.xml")
    root = parse_bytes(data, f"{path}: modelDescription.xml")
    aliases = {name: [v for v in unsigned.values() if getattr(v, "alias", None) is base]
               for name, base in unsigned.items()}
    for element in root.iterfind("ModelVariables/*"):
        variable = unsigned.get(element.get("name"))
        if variable is not None:  # and its FMI 3.0 aliases, FMPy's copies of it made before this
            for each in [variable] + aliases[variable.name]:
                each.min = element.get("min", variable.min)
                each.max = element.get("max", variable.max)


def model_description(path: Path) -> Any:
    """The ``fmpy`` model description of the FMU at ``path`` (an .fmu file or an unpacked FMU folder), parsed
    once per file content (cached by path, mtime and size): the resolver and the master's components share it
    (read-only)."""
    path = Path(path).resolve()
    described = path / "modelDescription.xml" if path.is_dir() else path
    if not described.is_file():
        raise SspError(f"{path}: FMU file not found")
    st = described.stat()
    return _parse(path, st.st_mtime_ns, st.st_size)


def array_start_texts(path: Path) -> Dict[str, Tuple[str, ...]]:
    """Name -> the ``<Start value="...">`` texts, in order, of every String and Binary array of the FMI 3.0 FMU
    at ``path`` (an .fmu file or an unpacked folder): one per element (FMI 3.0.2 section 2.4.7.4), or one for all
    of them. FMPy's model description keeps the first only."""
    path = Path(path).resolve()
    if path.is_dir():
        root = parse_file(path / "modelDescription.xml")
    else:
        with zipfile.ZipFile(path) as archive:
            root = parse_bytes(archive.read("modelDescription.xml"), f"{path}: modelDescription.xml")
    variables = root.find("ModelVariables")
    return {v.get("name"): tuple(s.get("value", "") for s in v.findall("Start"))
            for v in (variables if variables is not None else ()) if v.tag in ("String", "Binary")
            and v.find("Dimension") is not None}


@functools.lru_cache(maxsize=64)
def _info(md: Any, path: Path) -> FmuInfo:
    units = {}
    for u in md.unitDefinitions or ():
        b = u.baseUnit
        base = None if b is None else BaseUnit(b.kg, b.m, b.s, b.A, b.K, b.mol, b.cd, b.rad,
                                               float(b.factor), float(b.offset))
        units[u.name] = Unit(u.name, base)
    others = tuple(name for name, kind in (("ModelExchange", md.modelExchange),
                                           ("ScheduledExecution", getattr(md, "scheduledExecution", None)))
                   if kind is not None)
    return FmuInfo(path, md.modelName, md.fmiVersion, md.coSimulation is not None, variables_of(md), units, md.guid,
                   others)


def read_fmu_info(path: Path) -> FmuInfo:
    """What the resolver needs of the FMU at ``path``: its :func:`model_description` as data (cached alike)."""
    path = Path(path).resolve()
    return _info(model_description(path), path)
