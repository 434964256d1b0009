"""Parameter bindings -> start values, by SSP 1.0 precedence.

Precedence (SSP 1.0, ``TParameterBindings`` documentation), lowest to highest:

1. bindings on deeper elements lose to bindings on elements higher up the hierarchy (a system's binding beats a
   binding of a component or subsystem inside it);
2. among the bindings of one element, a later ParameterBinding beats an earlier one (document order);
3. within one parameter set a later entry for the same name beats an earlier one;
4. the ``parameter_set`` given to :func:`cargo_cosim.ssp.load_system` (``--parameter-set``) is applied as if it
   were the last binding of the top-level system, above everything in the SSD;
5. ``overrides`` (``--set component.variable=value``) beat everything.

Names: a binding on a component uses the FMU's variable names; a binding on a system uses hierarchical names
(``road.amplitude``, ``sub.road.amplitude``, or a connector of the system itself). The binding's ``prefix`` is
prepended first, then the ParameterMapping (.ssm) renames (entries not in the mapping keep their names) and
transforms values. Names that match nothing:

- a name addressed to a component (any name of a binding on the component itself, or ``road.amplitud`` on a
  system with a component ``road``) whose variable the FMU does not have is bad input: SspError naming the file,
  the binding, the name and its value, before any FMU is instantiated. Ignoring it would hide a typo or a set
  meant for another FMU, which then runs on its defaults without a word.
- a name whose first part names no element of the system (``trailer.mass`` with no ``trailer``) is ignored and
  reported in ``FlatSystem.warnings``: SSP 1.0 (SSV, "Parameters") does not require every parameter of a set to
  correspond to something, so that one large data set can parameterize several systems.

A name that matches a variable that cannot be set before initialization (a calculated output, a constant) is an
error too. Values are typed as the FMU declares the variable: Real takes Real or Integer values (a Real with a unit is
converted to the FMU variable's unit unless the mapping entry suppresses it), Integer/Boolean/String take their
own type, Enumeration takes an item name (or its Integer value). A value bound to a system connector flows along
that connector's connections into the component variables it feeds.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Callable, Dict, List, Mapping, Optional, Tuple

from ..errors import SspError
from ..variables import coerce as to_type
from .connect import Feed
from .flat import INTEGER_RANGES, ScalarValue, VariableType, element_names
from .model import (
    FMU_GUID_ANNOTATION,
    LinearTransformation,
    MappingEntry,
    MappingTransformation,
    Parameter,
    ParameterBinding,
    ParameterMapping,
    ParameterSet,
    Unit,
)
from .reader import read_ssm, read_ssv
from .tree import Tree, resolve_source
from .units import apply, conversion, maybe_unit

__all__ = ["Assignment", "bound_values", "collect_bindings", "coerce"]

Target = Tuple[str, str, str]  # ("var" | "sys", owner path, variable or connector name)


@dataclass(frozen=True)
class Assignment:
    priority: Tuple[int, ...]
    value: ScalarValue
    origin: str


def coerce(param: Parameter, vtype: VariableType, unit_name: Optional[str], enum_items: Dict[str, int],
           unit_tables: Tuple[Mapping[str, Unit], ...], target_units: Mapping[str, Unit],
           entry: Optional[MappingEntry]) -> ScalarValue:
    """Type ``param.value`` as ``vtype`` (the SSV's type must fit the FMU variable's; the conversion is
    :func:`cargo_cosim.variables.coerce`), with the unit conversion and the transformation of the binding's
    mapping; ValueError with a reason when it does not fit."""
    tr = entry.transformation if entry is not None else None
    value = param.value
    if vtype is VariableType.REAL:
        if param.type not in (VariableType.REAL, VariableType.INTEGER):
            raise ValueError(f"{param.type.value} value {value!r} for a Real variable")
        value = float(to_type(value, VariableType.REAL))
        suppress = entry is not None and entry.suppress_unit_conversion
        if not suppress and param.unit is not None and unit_name is not None:
            src = maybe_unit(param.unit, *unit_tables)
            dst = maybe_unit(unit_name, target_units, *unit_tables)
            value = apply(conversion(src, dst), value)
        if isinstance(tr, LinearTransformation):
            value = tr.factor * value + tr.offset
        if not math.isfinite(value):
            raise ValueError(f"value {value!r} is not finite")
        return value
    if isinstance(tr, MappingTransformation):
        value = dict(tr.entries).get(value, value)
    if vtype is VariableType.ENUMERATION:
        if param.type is VariableType.ENUMERATION or isinstance(value, str):
            if value not in enum_items:
                raise ValueError(f"{value!r} is not an item of the enumeration (items: {sorted(enum_items)})")
            return to_type(value, vtype, enum_items)
        if param.type is VariableType.INTEGER:
            if enum_items and value not in enum_items.values():
                raise ValueError(f"{value!r} is not the value of an enumeration item")
            return to_type(value, vtype, enum_items)
        raise ValueError(f"{param.type.value} value {value!r} for an Enumeration variable")
    if vtype in _INTEGERS:  # any integer value; its range is checked against the variable's type (assign)
        if param.type not in _INTEGERS or isinstance(value, bool):
            raise ValueError(f"{param.type.value} value {value!r} for a {vtype.value} variable")
        return to_type(value, vtype)
    if param.type is not vtype:
        raise ValueError(f"{param.type.value} value {value!r} for a {vtype.value} variable")
    return to_type(value, vtype)


_INTEGERS = (VariableType.INTEGER, VariableType.INT64, VariableType.UINT64)


def _dims(shape: Tuple[int, ...]) -> str:
    return "x".join(map(str, shape)) if shape else "scalar"


def _outside_type(value: ScalarValue, fmi_type: Optional[str]) -> Optional[str]:
    """Why an integer ``value`` does not fit the variable's FMI type (``INTEGER_RANGES``), or None."""
    bounds = INTEGER_RANGES.get(fmi_type or "")
    if bounds is None or not isinstance(value, int) or isinstance(value, bool):
        return None
    low, high = bounds
    if low <= value <= high:
        return None
    return f"outside the range of the variable's type {fmi_type} [{low}, {high}]"


class _Collector:
    def __init__(self, tree: Tree, base_dir: Path, root: Optional[Path],
                 wanted: Optional[Callable[[Target], bool]] = None) -> None:
        self.tree = tree
        self.base_dir = base_dir
        self.root = root
        #: None: every name; else only names that resolve to a target it accepts (:func:`bound_values`)
        self.wanted = wanted
        self.assignments: Dict[Target, Assignment] = {}
        self.warnings: List[str] = []
        self.unknown: List[str] = []

    def check_guids(self, owner: str, pset: ParameterSet, prefix: str, label: str) -> None:
        """The FMUs that a set (or mapping) says it was written for (:data:`FMU_GUID_ANNOTATION`) are the ones
        the SSD binds it to: a named ``component`` (relative to ``owner``), else the component the binding is
        on, else every component its parameters address. SspError naming both GUIDs otherwise."""
        for component, guid in pset.fmu_guids:
            if component:
                if self.tree.nodes[owner].is_component:  # bound to a component: it must be the one named
                    path = owner if component == owner.rsplit(".", 1)[-1] else None
                else:
                    path = f"{owner}.{component}" if owner else component
                node = self.tree.nodes.get(path) if path else None
                if node is None or not node.is_component:
                    raise SspError(f"{label}: annotation {FMU_GUID_ANNOTATION!r} names component {component!r}, "
                                   f"which {owner or 'the system'!r} does not have")
                paths = [node.path]
            elif self.tree.nodes[owner].is_component:
                paths = [owner]
            else:
                paths = sorted({hit for p in pset.parameters
                                if (hit := self.addressed_component(owner, prefix + p.name)) is not None})
            for path in paths:
                fmu = self.tree.nodes[path].info
                if fmu.guid != guid:
                    raise SspError(f"{label}: annotation {FMU_GUID_ANNOTATION!r} expects FMU guid {guid!r} for "
                                   f"component {path!r}, but its FMU {fmu.path.name} has guid {fmu.guid!r}")

    def addressed_component(self, owner: str, name: str) -> Optional[str]:
        """The path of the component that ``name`` (relative to ``owner``) is addressed to, None if it names no
        element (see the module doc)."""
        node = self.tree.nodes[owner]
        if node.is_component:
            return owner
        for el in sorted(node.system.elements, key=lambda e: -len(e.name)):
            if name.startswith(el.name + "."):
                return self.addressed_component(f"{owner}.{el.name}" if owner else el.name, name[len(el.name) + 1:])
        return None

    def resolve(self, owner: str, name: str) -> Optional[Target]:
        node = self.tree.nodes[owner]
        if node.is_component:
            return ("var", owner, name) if name in node.info.variables else None
        if not node.is_system:  # a SignalDictionaryReference: its connectors are dictionary entries
            raise SspError(f"{name!r} of {owner!r} is a signal dictionary entry, not a parameter (a signal "
                           "dictionary reference takes no parameter values)")
        system = node.system
        if system.connector(name) is not None:
            return ("sys", owner, name)
        for el in sorted(system.elements, key=lambda e: -len(e.name)):
            if name.startswith(el.name + "."):
                hit = self.resolve(f"{owner}.{el.name}" if owner else el.name, name[len(el.name) + 1:])
                if hit is not None:
                    return hit
        return None

    def load_set(self, binding: ParameterBinding, where: str) -> ParameterSet:
        if binding.values is not None:
            return binding.values
        if binding.source is None:
            return ParameterSet("", ())
        return read_ssv(resolve_source(binding.source, self.base_dir, self.root, where))

    def load_mapping(self, binding: ParameterBinding, where: str) -> Optional[ParameterMapping]:
        if binding.mapping is not None:
            return binding.mapping
        if binding.mapping_source:
            return read_ssm(resolve_source(binding.mapping_source, self.base_dir, self.root, where))
        return None

    def apply_set(self, owner: str, pset: ParameterSet, prefix: str, mapping: Optional[ParameterMapping],
                  priority: Tuple[int, ...],
                  where: str) -> None:
        entries: Dict[str, List[MappingEntry]] = {}
        for e in (mapping.entries if mapping is not None else ()):
            entries.setdefault(e.source, []).append(e)
        origin = str(pset.source_file or where)
        label = origin if origin == where or pset.source_file is None else f"{origin} (bound by {where})"
        self.check_guids(owner, pset, prefix, label)
        if mapping is not None and mapping.fmu_guids:
            self.check_guids(owner, ParameterSet("", pset.parameters, fmu_guids=mapping.fmu_guids), prefix,
                             str(mapping.source_file or where))
        set_units = {u.name: u for u in pset.units}
        set_enums = {e.name: dict(e.items) for e in pset.enumerations}
        for i, param in enumerate(pset.parameters):
            name = prefix + param.name
            for entry in entries.get(name, [None]):
                target_name = entry.target if entry is not None else name
                try:
                    target = self.resolve(owner, target_name)
                except SspError as exc:
                    raise SspError(f"{label}: parameter {target_name!r} = {param.value!r}: {exc}") from None
                if self.wanted is not None and (target is None or not self.wanted(target)):
                    continue  # the other names are collected (and their problems reported) by collect_bindings
                if target is None:
                    addressed = self.addressed_component(owner, target_name)
                    if addressed is None:
                        self.warnings.append(f"{label}: parameter {target_name!r} names no element of "
                                             f"{owner or 'the system'!r}; ignored (SSP 1.0)")
                        continue
                    renamed = f" (mapped from {name!r})" if entry is not None else ""
                    node = self.tree.nodes[addressed]
                    self.unknown.append(f"{label}: parameter {target_name!r}{renamed} = {param.value!r}: component "
                                        f"{addressed!r} (FMU {node.info.path.name}) has no variable "
                                        f"{target_name[len(addressed) - len(owner):].lstrip('.')!r}")
                    continue
                self.assign(target, param, entry, priority + (i,), origin, set_units, set_enums)

    def assign(self, target: Target, param: Parameter, entry: Optional[MappingEntry], priority: Tuple[int, ...],
               origin: str, set_units: Mapping[str, Unit], set_enums: Mapping[str, Dict[str, int]]) -> None:
        kind, owner, name = target
        label = f"{owner}.{name}" if owner else name
        if kind == "var":
            node = self.tree.nodes[owner]
            var = node.info.variables[name]
            if not var.settable_before_init:
                raise SspError(f"{origin}: parameter {param.name!r} -> {label}: the FMU variable has causality "
                               f"{var.causality.value!r}, variability {var.variability.value!r} and cannot be set")
            vtype, unit, items, fmu_units = var.type, var.unit, dict(var.enum_items), node.info.units
            if var.shape or param.dimensions:  # SSP 2.0 arrays: one start value per element, row-major
                if param.dimensions != var.shape:
                    raise SspError(f"{origin}: parameter {param.name!r} -> {label}: array size mismatch: the "
                                   f"parameter has dimensions {_dims(param.dimensions)}, the FMU variable "
                                   f"{_dims(var.shape)}")
                for element, value in zip(element_names(name, var.shape), param.elements):
                    self.assign(("var", owner, element), replace(param, value=value, dimensions=(), elements=()),
                                entry, priority, origin, set_units, set_enums)
                return
        else:
            conn = self.tree.connector(owner, name)
            if conn is None:  # resolve() returned it as a connector of that system
                raise SspError(f"{origin}: parameter {param.name!r} -> {label}: no such connector")
            vtype = conn.type or param.type
            unit, fmu_units = conn.unit, {}
            items = dict(next((e.items for e in self.tree.ssd.enumerations if e.name == conn.enumeration), ()))
        if not items and param.type is VariableType.ENUMERATION:
            items = set_enums.get(param.unit or "", {})
        try:
            value = coerce(param, vtype, unit, items, (set_units, self.tree.units), fmu_units, entry)
            outside = _outside_type(value, var.fmi_type or var.type.value) if kind == "var" else None
            if outside:
                raise ValueError(outside)
        except ValueError as exc:
            raise SspError(f"{origin}: parameter {param.name!r} = {param.value!r} -> {label}: {exc}") from None
        old = self.assignments.get(target)
        if old is None or old.priority <= priority:
            self.assignments[target] = Assignment(priority, value, origin)

    def collect(self) -> None:
        for path in self.tree.order:
            node = self.tree.nodes[path]
            for seq, binding in enumerate(node.element.bindings):
                where = f"{self.tree.ssd.source_file}: element {path or node.element.name!r} binding {seq + 1}"
                self.apply_set(path, self.load_set(binding, where), binding.prefix,
                               self.load_mapping(binding, where), (0, -node.depth, seq), where)


def _collected(tree: Tree, base_dir: Path, root: Optional[Path], feeds: Tuple[Feed, ...],
               parameter_set: Optional[ParameterSet], wanted: Optional[Callable[[Target], bool]]) -> _Collector:
    c = _Collector(tree, base_dir, root, wanted)
    c.collect()
    if parameter_set is not None:
        c.apply_set("", parameter_set, "", None, (1, 0, 0), str(parameter_set.source_file))
    for feed in feeds:
        a = None if feed.from_constant else c.assignments.get(("sys",) + feed.system_connector)
        if a is None:  # an undriven system connector without a value; a constant's value: ssp.structural
            continue
        value = a.value
        if feed.type is VariableType.REAL:
            value = apply(feed.affine, float(value))
        elif feed.mapping is not None:
            value = feed.mapping.get(value, value)
        target = ("var", feed.target.component, feed.target.variable)
        old = c.assignments.get(target)
        if old is None or old.priority <= a.priority:
            c.assignments[target] = Assignment(a.priority, value, a.origin)
    return c


def bound_values(tree: Tree, base_dir: Path, root: Optional[Path], feeds: Tuple[Feed, ...],
                 parameter_set: Optional[ParameterSet], wanted: Callable[[Target], bool],
                 ) -> Dict[Target, ScalarValue]:
    """The values that the bindings (and ``feeds``) give the targets ``wanted`` accepts, by the same precedence
    as :func:`collect_bindings`; names that resolve to other targets, or to none, are passed over. The
    structural stage (:mod:`cargo_cosim.ssp.structural`) asks it for structural parameters and system
    connectors before the arrays they size have their size."""
    c = _collected(tree, base_dir, root, feeds, parameter_set, wanted)
    return {target: a.value for target, a in c.assignments.items()}


def collect_bindings(tree: Tree, base_dir: Path, root: Optional[Path], feeds: Tuple[Feed, ...],
                     parameter_set: Optional[ParameterSet]) -> Tuple[Dict[str, Dict[str, ScalarValue]], List[str]]:
    """Start values per component path (FMU variable -> typed value) and the warnings about ignored names."""
    c = _collected(tree, base_dir, root, feeds, parameter_set, None)
    if c.unknown:
        raise SspError(f"{len(c.unknown)} unknown parameter name(s): " + "; ".join(c.unknown))
    values: Dict[str, Dict[str, ScalarValue]] = {n.path: {} for n in tree.components}
    for (kind, owner, name), a in sorted(c.assignments.items(), key=lambda kv: kv[0]):
        if kind == "var":
            values[owner][name] = a.value
    return values, c.warnings
