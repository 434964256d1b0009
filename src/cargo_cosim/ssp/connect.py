"""Check every connection against the FMUs' model descriptions, then flatten them into FMU-to-FMU connections.

Checks (all problems are collected and raised together in one :class:`SspConnectionError`, before any FMU is
instantiated): the element and the connector exist; a component connector names an FMU variable whose
causality matches the connector kind and whose type matches the connector type (SSP 1.0: a differing type is an
error); the connector's unit agrees with the FMU variable's; a connection runs from a source side (FMU
output/calculatedParameter, a system's own input/parameter seen from inside, a subsystem's output) to a target
side (FMU input, a system's own output, a subsystem's input/parameter); both ends have the same type; the
transformation fits the type; units convert; every target has at most one source (through any of its names:
FMI aliases are one variable).

Arrays (SSP 2.0): a connection of array connectors joins them element by element (same dimensions on both ends,
row-major); ``startIndices``/``endIndices`` restrict an end to one element, one 1-based index per dimension
(:class:`cargo_cosim.ssp.model.Connection`), so an element connects to a scalar or to another element. Each
element is a variable of its own from here on (``x[2]``, :func:`cargo_cosim.ssp.flat.element_names`): "one
source" holds per element, and chains through system connectors are followed element by element.

Flattening: chains through system-level connectors of nested systems are followed back to the FMU output that
drives them. Along the chain each hop converts units (unless ``suppressUnitConversion``; a connector without a
unit takes the unit of what flows into it) and then applies its LinearTransformation (SSP 1.0: the source is
converted to the target unit first, then ``target = factor * source + offset``); the hops compose into one
``factor``/``offset``. Mapping transformations compose as tables; values not in a table pass unchanged.
A chain that starts at an undriven system connector (a system parameter) is returned as a *feed*: the value bound
to that system connector is later written, transformed, into the target's start value.

Signal dictionaries (:mod:`cargo_cosim.ssp.signal_dictionary`): every connector of a SignalDictionaryReference that
names one entry is replaced by the one endpoint that stands for the entry (``Tree.signals``), so a reader's chain
runs back through the entry to its writer like any chain (the two legs' conversions and transformations compose);
an entry with two writers, or read but never written, is a problem naming the entry and its dictionary.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Dict, List, Mapping, Optional, Tuple, cast

from ..errors import SspConnectionError
from ..variables import Causality, Variability
from .flat import INTEGER_RANGES, FlatConnection, ScalarValue, VariableRef, VariableType, element_names
from .model import Connection, ConnectorKind, LinearTransformation, MappingTransformation, Unit
from .tree import Signal, Tree, join
from .units import Affine, compose, conversion, equivalent, maybe_unit

__all__ = ["Endpoint", "Feed", "FlattenResult", "flatten_connections"]

Endpoint = Tuple[str, str]  # (owner path, connector name)
_SSP1_NAME = {"Float64": "Real", "Int32": "Integer"}  # FMI 2.0 types that carry the FMI 3.0 ones exactly

# value types of different master types that a connection carries exactly (cargo_cosim.master.validate)
_WIDENING = {(VariableType.INTEGER, VariableType.INT64)}


def _dims(shape: Tuple[int, ...]) -> str:
    """``3``, ``2x3``, or ``scalar``."""
    return "x".join(map(str, shape)) if shape else "scalar"


def _narrows(source: str, target: str) -> Optional[str]:
    """Why an integer connection ``source`` -> ``target`` (FMI type names) is not exact, or None: every value of
    the source type must fit the target type (``INTEGER_RANGES``), else a value would wrap silently."""
    src, dst = INTEGER_RANGES.get(source), INTEGER_RANGES.get(target)
    if src is None or dst is None or (dst[0] <= src[0] and src[1] <= dst[1]):
        return None
    return (f"type mismatch {source} -> {target}: {source} values outside [{dst[0]}, {dst[1]}] do not fit "
            f"{target} (connect types whose range contains the source's)")


_KIND_FOR_CAUSALITY = {Causality.INPUT: ConnectorKind.INPUT, Causality.OUTPUT: ConnectorKind.OUTPUT,
                       Causality.PARAMETER: ConnectorKind.PARAMETER,
                       Causality.CALCULATED_PARAMETER: ConnectorKind.CALCULATED_PARAMETER,
                       Causality.STRUCTURAL_PARAMETER: ConnectorKind.STRUCTURAL_PARAMETER,
                       Causality.LOCAL: ConnectorKind.LOCAL}

_K = ConnectorKind
#: The SSP 2.0 kinds (5___ssd.adoc, Connector "kind"); a connection with one of them at either end must be one
#: of the "Allowed Connections" of SSP 2.0 (:data:`_ALLOWED`). Connections of the SSP 1.0 kinds keep the SSP 1.0
#: per-end rules of ``_Checker._end``.
_SSP2_KINDS = (_K.STRUCTURAL_PARAMETER, _K.CONSTANT, _K.LOCAL)
#: SSP 2.0 5___ssd.adoc "Allowed Connections": (source is the system's own connector, source kind, destination
#: is the system's own connector, destination kind), "System" rows as True, "Element" rows as False
_ALLOWED = frozenset(
    [(True, _K.STRUCTURAL_PARAMETER, True, k) for k in (_K.CALCULATED_PARAMETER, _K.OUTPUT, _K.LOCAL)]
    + [(True, _K.STRUCTURAL_PARAMETER, False, k) for k in (_K.STRUCTURAL_PARAMETER, _K.PARAMETER, _K.INPUT, _K.INOUT)]
    + [(True, _K.PARAMETER, True, k) for k in (_K.CALCULATED_PARAMETER, _K.OUTPUT, _K.LOCAL)]
    + [(True, _K.PARAMETER, False, k) for k in (_K.PARAMETER, _K.INPUT, _K.INOUT)]
    + [(True, _K.INPUT, True, k) for k in (_K.OUTPUT, _K.LOCAL)]
    + [(True, _K.INPUT, False, k) for k in (_K.INPUT, _K.INOUT)]
    + [(False, _K.CONSTANT, False, k) for k in (_K.STRUCTURAL_PARAMETER, _K.PARAMETER, _K.INPUT, _K.INOUT)]
    + [(False, _K.CONSTANT, True, k) for k in (_K.CONSTANT, _K.CALCULATED_PARAMETER, _K.OUTPUT, _K.LOCAL)]
    + [(False, _K.CALCULATED_PARAMETER, False, k) for k in (_K.PARAMETER, _K.INPUT, _K.INOUT)]
    + [(False, k, True, d) for k in (_K.CALCULATED_PARAMETER,) for d in (_K.CALCULATED_PARAMETER, _K.OUTPUT, _K.LOCAL)]
    + [(False, k, False, d) for k in (_K.OUTPUT, _K.LOCAL) for d in (_K.INPUT, _K.INOUT)]
    + [(False, _K.INOUT, False, _K.INPUT)]
    + [(False, k, True, d) for k in (_K.OUTPUT, _K.LOCAL, _K.INOUT) for d in (_K.OUTPUT, _K.LOCAL)]
)


@dataclass(frozen=True)
class _Hop:
    """One element of one connection: ``start``/``end`` the connectors (their type, unit, kind), ``start_key``/
    ``end_key`` the variables it joins, (owner, element name as :func:`element_names` writes it; the connector
    name for a scalar)."""

    start: Endpoint
    end: Endpoint
    connection: Connection
    where: str
    start_key: Endpoint
    end_key: Endpoint


@dataclass(frozen=True)
class Feed:
    """A component variable fed from an undriven system connector: start value = affine/mapping of its value."""

    system_connector: Endpoint
    target: VariableRef
    type: VariableType
    affine: Affine = (1.0, 0.0)
    mapping: Optional[Dict[ScalarValue, ScalarValue]] = None
    #: True: ``system_connector`` is an element's constant (component path, FMU variable), whose start value
    #: feeds the target (SSP 2.0 "Element constant -> Element structuralParameter / parameter / input")
    from_constant: bool = False


@dataclass(frozen=True)
class FlattenResult:
    connections: Tuple[FlatConnection, ...]
    feeds: Tuple[Feed, ...]


class _Checker:
    def __init__(self, tree: Tree) -> None:
        self.tree = tree
        self.problems: List[str] = []
        self.origin = str(tree.ssd.source_file or "<ssd>")

    def problem(self, text: str) -> None:
        self.problems.append(text)

    # ---- endpoint properties -------------------------------------------------------------------------------
    def etype(self, ep: Endpoint) -> Optional[VariableType]:
        conn = self.tree.connector(*ep)
        if conn is not None and conn.type is not None:
            return conn.type
        var = self.tree.fmu_variable(*ep)
        return var.type if var is not None else None

    def type_name(self, ep: Endpoint, vtype: VariableType) -> str:
        """The endpoint's type as the files name it (SSP 2.0 / FMI 3.0 "Float32", else "Real")."""
        conn = self.tree.connector(*ep)
        if conn is not None and conn.declared_type is not None:
            return conn.declared_type
        var = self.tree.fmu_variable(*ep)
        return (var.fmi_type if var is not None and var.fmi_type else None) or vtype.value

    def eshape(self, ep: Endpoint) -> Tuple[int, ...]:
        """The endpoint's array dimensions: the connector's ``ssc:Dimension`` sizes, else the FMU variable's."""
        conn = self.tree.connector(*ep)
        if conn is not None and conn.dimensions:
            return conn.dimensions
        var = self.tree.fmu_variable(*ep)
        return var.shape if var is not None else ()

    def eunit(self, ep: Endpoint) -> Optional[Unit]:
        conn = self.tree.connector(*ep)
        if conn is not None and conn.unit is not None:
            return self.tree.units.get(conn.unit, Unit(conn.unit))
        var = self.tree.fmu_variable(*ep)
        if var is not None and var.unit is not None:
            return maybe_unit(var.unit, self.tree.nodes[ep[0]].info.units)
        return None

    def enum_items(self, ep: Endpoint) -> Dict[str, int]:
        var = self.tree.fmu_variable(*ep)
        if var is not None and var.enum_items:
            return dict(var.enum_items)
        conn = self.tree.connector(*ep)
        if conn is not None and conn.enumeration:
            for e in self.tree.ssd.enumerations:
                if e.name == conn.enumeration:
                    return dict(e.items)
        return {}

    # ---- connectors ----------------------------------------------------------------------------------------
    def check_component_connectors(self) -> None:
        for node in self.tree.components:
            for c in node.element.connectors:
                where = f"{self.origin}: connector {join(node.path, c.name)!r}"
                var = node.info.variables.get(c.name)
                if var is None:
                    self.problem(f"{where}: FMU {node.info.path.name} has no variable {c.name!r}")
                    continue
                if c.dimensions != var.shape:  # SSP 2.0: no ssc:Dimension = a scalar connector
                    self.problem(f"{where}: array size mismatch: the connector has dimensions "
                                 f"{_dims(c.dimensions)}, the FMU variable {_dims(var.shape)}")
                if c.kind is ConnectorKind.CONSTANT:  # SSP 2.0: a constant is an FMI variability, not a causality
                    if var.variability is not Variability.CONSTANT:
                        self.problem(f"{where}: kind 'constant' needs an FMU variable of variability 'constant', "
                                     f"not {var.variability.value!r} (causality {var.causality.value!r})")
                elif _KIND_FOR_CAUSALITY.get(var.causality) is not c.kind:
                    self.problem(f"{where}: kind {c.kind.value!r} does not match the FMU variable's causality "
                                 f"{var.causality.value!r}")
                if c.type is not None and c.type is not var.type:
                    self.problem(f"{where}: type {c.declared_type or c.type.value} does not match the FMU "
                                 f"variable's type {var.fmi_type or var.type.value}")
                elif c.declared_type is not None and var.fmi_type != c.declared_type and not (
                        var.fmi_type == _SSP1_NAME.get(c.declared_type)):
                    # SSP 2.0: a connector type that differs from the FMU variable's is an error (Float32 on a
                    # Float64 variable); the FMI 2.0 Real/Integer carry Float64/Int32 exactly, so those pair up
                    self.problem(f"{where}: type {c.declared_type} does not match the FMU variable's type "
                                 f"{var.fmi_type}")
                if c.unit is not None:
                    if c.unit not in self.tree.units:
                        self.problem(f"{where}: unit {c.unit!r} is not defined in the SSD's Units")
                    elif var.unit is not None:
                        fmu_unit = maybe_unit(var.unit, node.info.units)
                        if not equivalent(self.tree.units[c.unit], fmu_unit):
                            self.problem(f"{where}: unit {c.unit!r} differs from the FMU variable's unit "
                                         f"{var.unit!r}")

    # ---- connections ---------------------------------------------------------------------------------------
    def _end(self, system_path: str, element: Optional[str], connector: str, where: str,
             as_start: bool) -> Optional[Endpoint]:
        system = self.tree.nodes[system_path].system
        if element and system.element(element) is None:
            self.problem(f"{where}: unknown element {element!r} in system {system.name!r}")
            return None
        owner = join(system_path, element)
        node = self.tree.nodes[owner]
        conn = node.element.connector(connector)
        if conn is None:
            self.problem(f"{where}: element {element or system.name!r} has no connector {connector!r}")
            return None
        inner = not element  # the system's own connector, seen from inside
        if node.is_component and conn.name not in node.info.variables:
            return None  # reported by check_component_connectors
        kind = conn.kind
        if as_start:  # the SSP 2.0 kinds: the pair is checked against SSP 2.0's table (_allowed)
            ok = kind in ((_K.INPUT, _K.PARAMETER, _K.INOUT, _K.STRUCTURAL_PARAMETER) if inner else
                          (_K.OUTPUT, _K.CALCULATED_PARAMETER, _K.INOUT, _K.CONSTANT, _K.LOCAL))
        else:
            ok = kind in ((_K.OUTPUT, _K.INOUT, _K.LOCAL, _K.CONSTANT) if inner else
                          (_K.INPUT, _K.PARAMETER, _K.INOUT, _K.STRUCTURAL_PARAMETER))
        if not ok:
            side = "start" if as_start else "end"
            self.problem(f"{where}: connector {join(owner, connector)!r} of kind {kind.value!r} cannot be the "
                         f"{side} of a connection")
            return None
        return (owner, connector)

    def _allowed(self, system_path: str, start: Endpoint, end: Endpoint, where: str) -> bool:
        """A connection with an SSP 2.0 kind at either end is one of SSP 2.0's "Allowed Connections"
        (:data:`_ALLOWED`); a problem naming both ends otherwise. A structural parameter takes its value from a
        system structuralParameter connector (bound by a parameter set) or from an element's constant only: the
        value must be known before the FMU leaves Configuration Mode, before any output has a value."""
        sc, ec = self.tree.connector(*start), self.tree.connector(*end)
        if sc is None or ec is None or (sc.kind not in _SSP2_KINDS and ec.kind not in _SSP2_KINDS):
            return True
        s_inner, e_inner = start[0] == system_path, end[0] == system_path
        if (s_inner, sc.kind, e_inner, ec.kind) in _ALLOWED:
            return True
        if ec.kind is _K.STRUCTURAL_PARAMETER:
            self.problem(f"{where}: {join(*start)!r} (kind {sc.kind.value!r}) cannot drive the structural "
                         f"parameter {join(*end)!r}: its value must be known in Configuration Mode, before "
                         "initialization (connect an element's constant or a system structuralParameter connector)")
        else:
            owner = {True: "system", False: "element"}
            self.problem(f"{where}: a connection from the {owner[s_inner]} connector {join(*start)!r} of kind "
                         f"{sc.kind.value!r} to the {owner[e_inner]} connector {join(*end)!r} of kind "
                         f"{ec.kind.value!r} is not one of SSP 2.0's allowed connections")
        return False

    def collect_hops(self) -> List[_Hop]:
        hops: List[_Hop] = []
        for path in self.tree.order:
            node = self.tree.nodes[path]
            if not node.is_system:
                continue
            for c in node.system.connections:
                where = f"{self.origin}: connection {c.describe()} in system {node.element.name!r}"
                start = self._end(path, c.start_element, c.start_connector, where, True)
                end = self._end(path, c.end_element, c.end_connector, where, False)
                if start is None or end is None or not self._allowed(path, start, end, where):
                    continue
                ts, te = self.etype(start), self.etype(end)
                if ts is not None and te is not None and ts is not te and (ts, te) not in _WIDENING:
                    self.problem(f"{where}: type mismatch {self.type_name(start, ts)} -> {self.type_name(end, te)}")
                    continue
                start_names = self.elements(start, c.start_indices, "startIndices", where)
                end_names = self.elements(end, c.end_indices, "endIndices", where)
                if start_names is None or end_names is None:
                    continue
                start_shape = () if c.start_indices else self.eshape(start)
                end_shape = () if c.end_indices else self.eshape(end)
                if start_shape != end_shape:
                    self.problem(f"{where}: array size mismatch {_dims(start_shape)} -> {_dims(end_shape)}")
                    continue
                if ts is not None and te is not None:
                    narrows = _narrows(self.type_name(start, ts), self.type_name(end, te))
                    if narrows:
                        self.problem(f"{where}: {narrows}")
                        continue
                t = te or ts
                tr = c.transformation
                if isinstance(tr, LinearTransformation) and t is not None and t is not VariableType.REAL:
                    self.problem(f"{where}: LinearTransformation needs Real connectors, not {t.value}")
                    continue
                if isinstance(tr, MappingTransformation) and t is not None and not (
                        tr.type is t or (tr.type is VariableType.INTEGER and t is VariableType.ENUMERATION)):
                    self.problem(f"{where}: {tr.type.value}MappingTransformation does not fit {t.value} "
                                 "connectors")
                    continue
                # an array connection is one hop per element, in row-major order on both sides
                hops += [_Hop(start, end, c, where, (start[0], a), (end[0], b)) for a, b in zip(start_names, end_names)]
        return hops

    def elements(self, ep: Endpoint, indices: Tuple[int, ...], attribute: str, where: str) -> Optional[List[str]]:
        """The variable names a connection end joins: every element of the connector, or the one element its
        SSP 2.0 ``startIndices``/``endIndices`` select (one 1-based index per dimension, :class:`Connection`);
        None after a problem naming the index."""
        shape = self.eshape(ep)
        if not indices:
            return element_names(ep[1], shape)
        written = " ".join(map(str, indices))
        if len(indices) != len(shape):
            self.problem(f"{where}: {attribute}={written!r} gives {len(indices)} index(es) for connector "
                         f"{join(*ep)!r} of dimensions {_dims(shape)}: one index per dimension selects one "
                         "element (SSP 2.0; connect each element of a subset in a connection of its own)")
            return None
        for index, size in zip(indices, shape):
            if not 1 <= index <= size:
                self.problem(f"{where}: {attribute}={written!r}: index {index} is outside 1..{size} of connector "
                             f"{join(*ep)!r} (dimensions {_dims(shape)}; indices are 1-based, as in FMI 3.0)")
                return None
        return [f"{ep[1]}[{','.join(map(str, indices))}]"]

    def mapping_of(self, hop: _Hop) -> Dict[ScalarValue, ScalarValue]:
        tr = hop.connection.transformation
        assert isinstance(tr, MappingTransformation)  # only hops with a mapping get here
        if tr.type is not VariableType.ENUMERATION:
            return dict(tr.entries)
        src, dst = self.enum_items(hop.start), self.enum_items(hop.end)
        out: Dict[ScalarValue, ScalarValue] = {}
        for s, t in tr.entries:
            if s not in src or t not in dst:
                bad = s if s not in src else t
                self.problem(f"{hop.where}: enumeration item {bad!r} is not an item of the connected variable")
                continue
            out[src[s]] = dst[t]
        return out

    def chain_maps(self, chain: List[_Hop], vtype: Optional[VariableType],
                   ) -> Tuple[Affine, Optional[Dict[ScalarValue, ScalarValue]]]:
        affine: Affine = (1.0, 0.0)
        mapping: Optional[Dict[ScalarValue, ScalarValue]] = None
        unit = self.eunit(chain[0].start)
        for hop in chain:
            nxt = self.eunit(hop.end)
            if vtype is VariableType.REAL:
                if not hop.connection.suppress_unit_conversion and unit is not None and nxt is not None:
                    try:
                        affine = compose(affine, conversion(unit, nxt))
                    except ValueError as exc:
                        self.problem(f"{hop.where}: {exc}")
                tr = hop.connection.transformation
                if isinstance(tr, LinearTransformation):
                    affine = compose(affine, (tr.factor, tr.offset))
            elif isinstance(hop.connection.transformation, MappingTransformation):
                table = self.mapping_of(hop)
                if mapping is None:
                    mapping = table
                else:
                    keys = list(mapping) + [k for k in table if k not in mapping]
                    mapping = {k: table.get(mapping.get(k, k), mapping.get(k, k)) for k in keys}
            unit = nxt if nxt is not None else unit
        return affine, mapping


def _onto_signal(endpoint: Endpoint, key: Endpoint, signals: Mapping[Endpoint, Signal]) -> Tuple[Endpoint, Endpoint]:
    """(endpoint, key) of one hop end, a signal dictionary reference's connector replaced by its entry's endpoint;
    an element of an array connector keeps its subscript on the entry (``bus.v[2]`` -> ``<entry>[2]``)."""
    signal = signals.get(endpoint)
    if signal is None:
        return endpoint, key
    owner, entry = signal.endpoint
    return signal.endpoint, (owner, entry + key[1][len(endpoint[1]):])


def _onto_signals(hop: _Hop, signals: Mapping[Endpoint, Signal]) -> _Hop:
    """``hop`` with a signal dictionary reference's connector at either end replaced by its entry's endpoint."""
    start, start_key = _onto_signal(hop.start, hop.start_key, signals)
    end, end_key = _onto_signal(hop.end, hop.end_key, signals)
    if (start, end) == (hop.start, hop.end):
        return hop
    return replace(hop, start=start, end=end, start_key=start_key, end_key=end_key)


def _check_signals(ck: _Checker, hops: List[_Hop], incoming: Dict[Endpoint, List[_Hop]]) -> Dict[Endpoint, Signal]:
    """One writer per dictionary entry (per element of an array entry), and one for every entry that is read; the
    entries by their endpoint. ``incoming`` holds the hops by the variable (element) they drive."""
    entries = {s.endpoint: s for s in ck.tree.signals.values()}
    for key, writers in incoming.items():
        endpoint = writers[0].end
        if endpoint in entries and len(writers) > 1:
            sources = ", ".join(sorted(join(*h.start_key) for h in writers))
            element = key[1][len(endpoint[1]):]  # "" for a scalar entry, "[2]" for an element
            ck.problem(f"{ck.origin}: {entries[endpoint].label}{element} has {len(writers)} writers ({sources}); an "
                       "entry takes one writer")
    read_by: Dict[Endpoint, List[str]] = {}
    for h in hops:
        if h.start in entries and h.start_key not in incoming:
            read_by.setdefault(h.start, []).append(join(*h.end_key))
    for endpoint, readers in read_by.items():
        ck.problem(f"{ck.origin}: {entries[endpoint].label} is read by {', '.join(sorted(set(readers)))} but has no "
                   "writer (connect an output to a reference's connector of that entry)")
    return entries


def _check_aliases(ck: _Checker, incoming: Dict[Endpoint, List[_Hop]]) -> None:
    """One input driven through two of its names (FMI 3.0 ``<Alias>``, FMI 2.0 alias set:
    :attr:`cargo_cosim.variables.Variable.alias_of`) has two sources too: the master would set it twice a step."""
    by_variable: Dict[Endpoint, List[Tuple[Endpoint, _Hop]]] = {}
    for end, hs in incoming.items():
        node = ck.tree.nodes[end[0]]
        variable = node.info.variables.get(end[1]) if node.is_component else None
        if variable is not None and len(hs) == 1:  # more than one source is reported above
            by_variable.setdefault((end[0], variable.base_name), []).append((end, hs[0]))
    for (owner, base), ends in by_variable.items():
        if len(ends) > 1:
            (first, a), (second, b) = ends[:2]
            ck.problem(f"{ck.origin}: connections {join(*a.start_key)} -> {join(*first)} and {join(*b.start_key)} "
                       f"-> {join(*second)} set one input: {join(*first)} and {join(*second)} are aliases of one "
                       f"variable ({join(owner, base)}), which takes one source")


def flatten_connections(tree: Tree) -> FlattenResult:
    """Check all connectors and connections of ``tree`` and flatten them (see the module docstring)."""
    ck = _Checker(tree)
    ck.check_component_connectors()
    hops = [_onto_signals(hop, tree.signals) for hop in ck.collect_hops()]
    incoming: Dict[Endpoint, List[_Hop]] = {}  # by the variable (element) a hop drives
    for hop in hops:
        incoming.setdefault(hop.end_key, []).append(hop)
    entries = _check_signals(ck, hops, incoming)
    for end, hs in incoming.items():
        if len(hs) > 1 and hs[0].end not in entries:
            sources = ", ".join(join(*h.start_key) for h in hs)
            ck.problem(f"{ck.origin}: {join(*end)!r} has {len(hs)} sources ({sources}); one input takes one source")
    _check_aliases(ck, incoming)

    connections: List[FlatConnection] = []
    feeds: List[Feed] = []
    for end, hs in incoming.items():
        if len(hs) != 1 or not tree.nodes[end[0]].is_component:
            continue
        chain = [hs[0]]
        seen = {end}
        while not tree.nodes[chain[0].start[0]].is_component:
            up = incoming.get(chain[0].start_key)
            if not up or len(up) != 1 or chain[0].start_key in seen:
                break
            seen.add(chain[0].start_key)
            chain.insert(0, up[0])
        source, source_key = chain[0].start, chain[0].start_key
        if source in entries:  # a read entry without a writer (reported by _check_signals)
            continue
        # None only when neither end declares a type: passed on unchanged, as before the annotation
        vtype = cast(VariableType, ck.etype(chain[-1].end) or ck.etype(source))
        affine, mapping = ck.chain_maps(chain, vtype)
        target = VariableRef(*end)
        target_var = tree.fmu_variable(*end)
        source_connector = tree.connector(*source)
        if (source_connector is not None and source_connector.kind is ConnectorKind.CONSTANT
                and tree.nodes[source[0]].is_component):
            # known before instantiation (an FMU constant's start value): a start value of the target, never a
            # connection the master copies (cargo_cosim.ssp.structural.constant_values); an undriven system
            # constant is a system connector like the others (its value bound by a parameter set: a feed below)
            feeds.append(Feed(source_key, target, vtype, affine, mapping, from_constant=True))
            continue
        if tree.nodes[source[0]].is_component:
            if target_var is not None and target_var.causality is Causality.PARAMETER:
                ck.problem(f"{chain[-1].where}: FMU output {join(*source)!r} cannot drive parameter "
                           f"{join(*chain[-1].end)!r} (only inputs can be connected to outputs)")
                continue
            connections.append(FlatConnection(VariableRef(*source_key), target, vtype, affine[0], affine[1], mapping))
        elif ck.eshape(source):
            ck.problem(f"{chain[-1].where}: the array system connector {join(*source)!r} holds no value to feed "
                       f"{join(*chain[-1].end)!r} (array values through system parameters are not supported)")
        else:
            feeds.append(Feed(source, target, vtype, affine, mapping))
    if ck.problems:
        problems = list(dict.fromkeys(ck.problems))  # an array connection's elements share a problem: say it once
        err = SspConnectionError(f"{len(problems)} connection problem(s): " + " | ".join(problems))
        err.problems = tuple(problems)
        raise err
    return FlattenResult(tuple(connections), tuple(feeds))
