"""Signal dictionaries (SSP 1.0 / 2.0 ``ssd:SignalDictionaries``, ``ssd:SignalDictionaryReference`` and .ssb files)
resolved onto the element tree, so that :func:`cargo_cosim.ssp.connect.flatten_connections` turns them into the
system's ordinary connections.

What the standard says (SSP 2.0 sections "SignalDictionaries", "SignalDictionaryReference", "SSB"): a dictionary
is a collection of signals, its ``DictionaryEntry`` elements; a system declares it inline or by an .ssb ``source``
(relative to the SSD). A ``SignalDictionaryReference`` element stands for the dictionary in a system; each of its
connectors names an entry. The reference's ``dictionary`` is looked up in the system that holds the reference, then
in the systems above it, so references in a subsystem and in the systems around it reach the same dictionary.

How it runs: an entry is one signal with one writer and any number of readers. A connection into a reference's
connector (kind ``input`` or ``inout``: the connector is the end of the data flow) writes the entry; a connection
out of a reference's connector (``output`` or ``inout``) reads it, in any system that references the same
dictionary. So every (reference, connector) naming one entry is replaced by one endpoint that stands for the entry
(:attr:`cargo_cosim.ssp.tree.Tree.signals`), and the flattening follows a reader back through the entry to the
writer as it follows any chain through system connectors: writer -> entry -> reader becomes one FMU-to-FMU
connection.

Units and transformations on both legs compose as along any chain: the writer's connection converts the writer's
unit to the entry's unit (unless ``suppressUnitConversion``) and then applies its LinearTransformation
``(a1, b1)``; the reader's connection converts the entry's unit to the reader's and applies ``(a2, b2)``. With
unit conversions ``x -> c1 x + d1`` and ``x -> c2 x + d2`` the reader gets
``a2 (c2 (a1 (c1 y + d1) + b1) + d2) + b2`` of the writer's value ``y``, one ``factor``/``offset``
(:func:`cargo_cosim.ssp.units.compose`); mapping transformations compose as tables. An entry without a unit passes
the writer's unit on (as a system connector without a unit does).

Checked, every problem gathered into one :class:`SspConnectionError`, each a line naming the SSD, the reference
or dictionary, the connector and the entry: a dictionary not found in any enclosing system; an .ssb source that is
missing or does not validate; a connector that names no entry; a connector whose type, array size or unit differs
from its entry's; a connector kind other than input, output or inout; an entry unit the dictionary does not
declare, or a unit a dictionary defines differently from the SSD or another dictionary. Two writers of one entry
and a read entry without a writer are found by the flattening (:mod:`cargo_cosim.ssp.connect`).
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from typing import Dict, List, Optional, Tuple

from ..errors import SspConnectionError, SspError
from .model import Connector, ConnectorKind, DictionaryEntry, SignalDictionary, SignalDictionaryReference, Unit
from .reader import read_ssb
from .tree import Node, Signal, Tree, join, resolve_source

__all__ = ["resolve_signal_dictionaries"]

_Key = Tuple[str, str]  # (path of the system that defines the dictionary, dictionary name)
_KINDS = (ConnectorKind.INPUT, ConnectorKind.OUTPUT, ConnectorKind.INOUT)
# SSP 1.0 type names and the SSP 2.0 ones that carry exactly the same values (as cargo_cosim.ssp.connect pairs them)
_SAME_TYPE = ({"Real", "Float64"}, {"Integer", "Int32"})


def _type_name(declared: Optional[str], vtype_value: str) -> str:
    return declared or vtype_value


def _dims(shape: Tuple[int, ...]) -> str:
    """``3``, ``2x3``, or ``scalar`` (as :mod:`cargo_cosim.ssp.connect` writes them)."""
    return "x".join(map(str, shape)) if shape else "scalar"


class _Resolver:
    def __init__(self, tree: Tree, base_dir: Path, root: Optional[Path]) -> None:
        self.tree = tree
        self.base_dir, self.root = base_dir, root
        self.origin = str(tree.ssd.source_file or "<ssd>")
        self.problems: List[str] = []
        self.dictionaries: Dict[_Key, SignalDictionary] = {}
        self.parent: Dict[str, str] = {}  # element path -> path of the system holding it
        for path in tree.order:
            node = tree.nodes[path]
            if node.is_system:
                for element in node.system.elements:
                    self.parent[join(path, element.name)] = path

    def system_label(self, path: str) -> str:
        return repr(path or self.tree.ssd.system.name)

    def dictionary_label(self, key: _Key) -> str:
        return f"signal dictionary {key[1]!r} of system {self.system_label(key[0])}"

    def load(self) -> None:
        """Every dictionary the systems define: inline, or read and validated from its .ssb ``source``."""
        for path in self.tree.order:
            node = self.tree.nodes[path]
            if not node.is_system:
                continue
            for d in node.system.signal_dictionaries:
                where = f"{self.origin}: {self.dictionary_label((path, d.name))}"
                if d.inline is not None:
                    self.dictionaries[(path, d.name)] = d.inline
                    continue
                try:
                    source = resolve_source(d.source or "", self.base_dir, self.root, where)
                    if not source.is_file():
                        self.problems.append(f"{where}: source {d.source!r} not found ({source})")
                        continue
                    self.dictionaries[(path, d.name)] = read_ssb(source)
                except SspError as exc:
                    self.problems.append(str(exc))

    def lookup(self, path: str, name: str) -> Optional[_Key]:
        """The dictionary ``name`` seen from the element ``path``: its own system first, then the ones above."""
        scope: Optional[str] = self.parent[path]
        while scope is not None:
            if self.tree.nodes[scope].system.signal_dictionary(name) is not None:
                return (scope, name)
            scope = self.parent.get(scope) if scope else None
        return None

    def connector(self, where: str, c: Connector, entry: DictionaryEntry, dictionary: SignalDictionary,
                  label: str) -> Connector:
        """``c`` typed as its entry (what the flattening sees), after checking that what it declares agrees."""
        where = f"{where}: connector {c.name!r} (entry {entry.name!r} of {label})"
        if c.kind not in _KINDS:
            self.problem(f"{where}: kind {c.kind.value!r}; a signal dictionary reference's connector is input, "
                         "output or inout")
        if c.type is not None:
            mine = _type_name(c.declared_type, c.type.value)
            theirs = _type_name(entry.declared_type, entry.type.value)
            if mine != theirs and {mine, theirs} not in _SAME_TYPE:
                self.problem(f"{where}: type mismatch: the connector is {mine}, the entry {theirs}")
        if c.dimensions and c.dimensions != entry.dimensions:
            self.problem(f"{where}: array size mismatch: the connector has dimensions {_dims(c.dimensions)}, the "
                         f"entry {_dims(entry.dimensions)}")
        if c.unit is not None:
            if entry.unit is None:
                self.problem(f"{where}: the connector has unit {c.unit!r}, the entry has none")
            elif c.unit != entry.unit:
                mine_u = self.tree.units.get(c.unit)
                theirs_u = next((u for u in dictionary.units if u.name == entry.unit), None)
                if mine_u is None or theirs_u is None or mine_u.base_unit is None \
                        or mine_u.base_unit != theirs_u.base_unit:
                    self.problem(f"{where}: unit {c.unit!r} differs from the entry's unit {entry.unit!r}")
        return replace(c, type=entry.type, unit=entry.unit, enumeration=entry.enumeration,
                       declared_type=entry.declared_type, dimensions=entry.dimensions)

    def problem(self, text: str) -> None:
        self.problems.append(text)

    def units(self) -> Dict[str, Unit]:
        """The SSD's units and every dictionary's: an entry's unit must be declared by its dictionary (SSB:
        "Any enumerations or units used in the DictionaryEntry elements MUST be declared within ... the
        SignalDictionary"); one name means one unit across the SSD and its dictionaries."""
        units = dict(self.tree.units)
        owner: Dict[str, str] = {name: "the SSD" for name in units}
        for key, dictionary in self.dictionaries.items():
            label = self.dictionary_label(key)
            declared = {u.name for u in dictionary.units}
            for entry in dictionary.entries:
                if entry.unit is not None and entry.unit not in declared:
                    self.problem(f"{self.origin}: {label}: entry {entry.name!r}: unit {entry.unit!r} is not declared "
                                 "in the dictionary's Units")
            for u in dictionary.units:
                known = units.get(u.name)
                if known is not None and known.base_unit != u.base_unit:
                    self.problem(f"{self.origin}: {label}: unit {u.name!r} is defined differently in "
                                 f"{owner[u.name]} ({known.base_unit} vs {u.base_unit})")
                    continue
                units.setdefault(u.name, u)
                owner.setdefault(u.name, label)
        return units

    def resolve(self) -> Tree:
        self.load()
        nodes = dict(self.tree.nodes)
        signals: Dict[Tuple[str, str], Signal] = {}
        standing: Dict[Tuple[_Key, str], Tuple[str, str]] = {}  # (dictionary, entry) -> its endpoint
        for path in self.tree.order:
            node = self.tree.nodes[path]
            if not isinstance(node.element, SignalDictionaryReference):
                continue
            ref = node.element
            where = f"{self.origin}: signal dictionary reference {path!r}"
            key = self.lookup(path, ref.dictionary)
            if key is None:
                self.problem(f"{where}: dictionary {ref.dictionary!r} not found in system "
                             f"{self.system_label(self.parent[path])} or any system above it")
                continue
            dictionary = self.dictionaries.get(key)
            if dictionary is None:  # its source failed to load: reported by load()
                continue
            label = self.dictionary_label(key)
            resolved = []
            for c in ref.connectors:
                entry = dictionary.entry(c.name)
                if entry is None:
                    known = ", ".join(e.name for e in dictionary.entries) or "none"
                    self.problem(f"{where}: connector {c.name!r} names no entry of {label} (entries: {known})")
                    resolved.append(c)
                    continue
                resolved.append(self.connector(where, c, entry, dictionary, label))
                endpoint = standing.setdefault((key, entry.name), (path, c.name))
                signals[(path, c.name)] = Signal(endpoint, f"entry {entry.name!r} of {label}")
            nodes[path] = Node(node.path, replace(ref, connectors=tuple(resolved)), node.depth, node.fmu)
        units = self.units()
        if self.problems:
            err = SspConnectionError(f"{len(self.problems)} signal dictionary problem(s): " + " | ".join(self.problems))
            err.problems = tuple(self.problems)
            raise err
        return replace(self.tree, nodes=nodes, units=units, signals=signals)


def resolve_signal_dictionaries(tree: Tree, base_dir: Path, root: Optional[Path] = None) -> Tree:
    """``tree`` with every signal dictionary reference's connectors typed as their entries, the dictionaries' units
    added to its units and :attr:`Tree.signals` filled (see the module doc). ``base_dir``/``root``: where .ssb
    sources resolve (the SSD's folder; the unpacked archive, which they must not leave)."""
    return _Resolver(tree, base_dir, root).resolve()
