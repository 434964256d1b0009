"""The structural stage of loading: structural parameters' values before anything else, and the array sizes they
make.

FMI 3.0 (section 2.4.7.6) sizes an array by a ``<Dimension valueReference>`` naming a structural parameter (or
a constant); the master sets structural parameters in Configuration Mode, before every other start value
(:meth:`cargo_cosim.master.fmu3.Fmu3Component.set_start_values`). So an array's size is known as soon as the
structural parameters' values are: :func:`cargo_cosim.ssp.fmuinfo.array_shapes` computes it from them, with no
FMU instantiated. SSP 2.0 says where those values come from (5___ssd.adoc, "Allowed Connections"): a
parameter set bound to the component (or ``--parameter-set``/``--set``), a system ``structuralParameter``
connector bound by a parameter set, or an element's ``constant`` (its FMU start value).

:func:`configure` runs between :func:`cargo_cosim.ssp.tree.build_tree` and the connection checks
(:func:`cargo_cosim.ssp.connect.flatten_connections`) in :func:`cargo_cosim.ssp.loader.resolve`:

1. the *structural view* of the tree: only its structuralParameter and constant connectors and the connections
   between them, which no array size depends on, checked and flattened (:func:`~.connect.flatten_connections`
   on it: the same checks and messages as for the whole tree);
2. the values the bindings give the structural parameters and system connectors (:func:`~.bindings.bound_values`,
   SSP precedence), then those the system connectors feed, then constants, then ``--set``; each within the FMU
   variable's [min, max] before any array is sized by it;
3. every component's variables re-listed at those sizes (``x[1]`` .. ``x[4]``), and every connector's
   ``ssc:Dimension sizeConnector`` replaced by the size the named structural parameter or constant gives.

The checks that follow (connectors against FMU variables, connections, bindings of array parameters) then see
the applied sizes: a connector declared with ``size="3"`` on an array that ``n = 4`` makes 4 long is refused
there, in one line. A constant's value feeds its targets as a start value (:func:`constant_values`).
"""

from __future__ import annotations

import re
from dataclasses import replace
from pathlib import Path
from typing import Dict, List, Mapping, Optional, Sequence, Tuple

from ..errors import SspError
from ..variables import Causality, coerce
from .bindings import bound_values
from .connect import Endpoint, Feed, flatten_connections
from .flat import ScalarValue, VariableType, element_names
from .fmuinfo import model_description, variables_of
from .model import Component, Connector, ConnectorKind, ParameterSet, System
from .tree import Node, Tree, join
from .units import apply

__all__ = ["configure", "constant_values"]

_STRUCTURE_KINDS = (ConnectorKind.STRUCTURAL_PARAMETER, ConnectorKind.CONSTANT)
_ELEMENT = re.compile(r"^(?P<base>.+)\[(?P<index>[0-9, ]+)\]$")

Override = Tuple[str, str, ScalarValue]  # (component path, FMU variable, value): a parsed --set


def _origin(tree: Tree) -> str:
    return str(tree.ssd.source_file or "<ssd>")


def _structural_view(tree: Tree) -> Tree:
    """``tree`` with only the structuralParameter and constant connectors whose sizes are fixed, and the
    connections whose both ends are among them."""
    def kept(c: Connector) -> bool:
        return c.kind in _STRUCTURE_KINDS and not c.size_connectors

    nodes: Dict[str, Node] = {}
    for path, node in tree.nodes.items():
        element = node.element
        connectors = tuple(c for c in element.connectors if kept(c))
        if isinstance(element, System):
            def end_kept(element_name: Optional[str], name: str, at: str = path) -> bool:
                owner = tree.nodes.get(join(at, element_name))
                found = owner.element.connector(name) if owner is not None else None
                return found is not None and kept(found)

            element = replace(element, connectors=connectors, connections=tuple(
                c for c in element.connections
                if end_kept(c.start_element, c.start_connector) and end_kept(c.end_element, c.end_connector)))
        else:
            element = replace(element, connectors=connectors)
        nodes[path] = replace(node, element=element)
    return replace(tree, nodes=nodes)


def _start(node: Node, name: str, vtype: VariableType) -> ScalarValue:
    """The modelDescription start value of the FMU variable (or array element ``x[2]``) ``name`` of ``node``."""
    md = model_description(node.info.path)
    by_name = {mv.name: mv for mv in md.modelVariables}
    index = 0
    mv = by_name.get(name)
    if mv is None and (m := _ELEMENT.match(name)) is not None and m.group("base") in by_name:
        mv = by_name[m.group("base")]
        names = element_names(mv.name, tuple(int(n) for n in getattr(mv, "shape", None) or ()))
        index = names.index(name) if name in names else -1
    texts = str(mv.start).split() if mv is not None and mv.start not in (None, "") else []
    where = f"component {node.path!r} (FMU {node.info.path.name}): variable {name!r}"
    if mv is None or not texts or index < 0:
        raise SspError(f"{where} has no start value")
    text = texts[index] if len(texts) > 1 else texts[0]  # FMI 3.0: one start value sets every element
    try:
        return coerce(text, VariableType.INTEGER if vtype is VariableType.ENUMERATION else vtype)
    except ValueError as exc:
        raise SspError(f"{where}: start value {text!r} is not a {vtype.value} value: {exc}") from None


def constant_values(tree: Tree, feeds: Sequence[Feed]) -> Dict[str, Dict[str, ScalarValue]]:
    """Component path -> FMU variable -> the value that an element's constant feeds it (the constant's start
    value, through the connection's unit conversion and transformation: SSP 2.0 "Element constant -> Element
    structuralParameter / parameter / input")."""
    out: Dict[str, Dict[str, ScalarValue]] = {}
    for feed in feeds:
        if not feed.from_constant:
            continue
        value = _start(tree.nodes[feed.system_connector[0]], feed.system_connector[1], feed.type)
        if feed.type is VariableType.REAL:
            value = apply(feed.affine, float(value))
        elif feed.mapping is not None:
            value = feed.mapping.get(value, value)
        out.setdefault(feed.target.component, {})[feed.target.variable] = value
    return out


def _structural_values(view: Tree, base_dir: Path, root: Optional[Path], parameter_set: Optional[ParameterSet],
                       overrides: Sequence[Override]) -> Tuple[Dict[str, Dict[str, ScalarValue]],
                                                               Dict[Endpoint, ScalarValue]]:
    """(component path -> structural parameter -> value, system connector -> bound value) of the view."""
    first = flatten_connections(view)

    def wanted(target: Tuple[str, str, str]) -> bool:
        kind, owner, name = target
        if kind == "sys":
            return True
        var = view.fmu_variable(owner, name)
        return var is not None and var.causality is Causality.STRUCTURAL_PARAMETER

    bound = bound_values(view, base_dir, root, first.feeds, parameter_set, wanted)
    values: Dict[str, Dict[str, ScalarValue]] = {n.path: {} for n in view.components}
    systems: Dict[Endpoint, ScalarValue] = {}
    for (kind, owner, name), value in bound.items():
        if kind == "var":
            values[owner][name] = value
        else:
            systems[(owner, name)] = value
    for comp, fed in constant_values(view, first.feeds).items():
        values[comp].update(fed)
    for comp, name, value in overrides:
        values[comp][name] = value
    problems = []
    for comp, assigned in values.items():
        for name, value in assigned.items():
            var = view.fmu_variable(comp, name)
            problem = var.out_of_range(value) if var is not None else None
            if problem:
                problems.append(f"structural parameter {comp}.{name} = {value!r} is {problem}")
    if problems:
        raise SspError(f"{_origin(view)}: " + "; ".join(problems))
    return values, systems


def _sized(tree: Tree, node: Node, connector: Connector, structural: Mapping[str, ScalarValue],
           systems: Mapping[Endpoint, ScalarValue]) -> Connector:
    """``connector`` with each ``sizeConnector`` dimension at the size the named connector's value gives."""
    if not connector.size_connectors:
        return connector
    dims = list(connector.dimensions)
    where = f"{_origin(tree)}: connector {join(node.path, connector.name)!r}"
    for index, by in connector.size_connectors:
        sizing = node.element.connector(by)
        label = f"{where}: ssc:Dimension sizeConnector={by!r}"
        if sizing is None:
            raise SspError(f"{label} names no connector of {node.path or node.element.name!r} (known: "
                           f"{', '.join(c.name for c in node.element.connectors)})")
        if sizing.kind not in _STRUCTURE_KINDS:
            raise SspError(f"{label} names a connector of kind {sizing.kind.value!r}; a size comes from a "
                           "structuralParameter or constant connector")
        value: Optional[ScalarValue]
        if node.is_component:
            var = node.info.variables.get(by)
            if var is None:
                raise SspError(f"{label}: FMU {node.info.path.name} has no variable {by!r}")
            value = structural[by] if by in structural else _start(node, by, var.type)
        else:
            value = systems.get((node.path, by))
            if value is None:
                raise SspError(f"{label}: the system connector {by!r} has no value (bind it with a parameter set)")
        if isinstance(value, bool) or not isinstance(value, int) or value < 0:
            raise SspError(f"{label} = {value!r} is not an array size (an integer >= 0)")
        dims[index] = value
    return replace(connector, dimensions=tuple(dims))


def _has_structure(tree: Tree) -> bool:
    """True if an FMU has a structural parameter or a connector is a structural parameter, a constant or sized
    by a sizeConnector."""
    if any(var.causality is Causality.STRUCTURAL_PARAMETER for node in tree.components
           for var in node.info.variables.values()):
        return True
    return any(c.kind in _STRUCTURE_KINDS or c.size_connectors
               for node in tree.nodes.values() for c in node.element.connectors)


def configure(tree: Tree, base_dir: Path, root: Optional[Path], parameter_set: Optional[ParameterSet],
              overrides: Sequence[Override] = ()) -> Tree:
    """``tree`` with the structural parameters' values applied to the array sizes (module doc): every
    component's variables at the sizes they make, every connector's ``sizeConnector`` resolved.
    ``overrides``: the ``--set`` values of structural parameters, already parsed."""
    if not _has_structure(tree):  # nothing to size (every SSP 1.0 system): no second reading of the sets
        return tree
    view = _structural_view(tree)
    structural, systems = _structural_values(view, base_dir, root, parameter_set, overrides)
    nodes: Dict[str, Node] = {}
    for path, node in tree.nodes.items():
        fmu = node.fmu
        given = structural.get(path, {})
        if fmu is not None and given:
            try:
                fmu = replace(fmu, variables=variables_of(model_description(fmu.path), given))
            except SspError as exc:
                raise SspError(f"{_origin(tree)}: component {path!r}: {exc}") from None
        element = node.element
        sized: List[Connector] = [_sized(tree, node, c, given, systems) for c in element.connectors]
        if isinstance(element, (Component, System)):
            element = replace(element, connectors=tuple(sized))
        nodes[path] = replace(node, fmu=fmu, element=element)
    return replace(tree, nodes=nodes)
