"""The element tree of one SSD with every component's FMU located and its model description read.

Element paths are dotted from the top-level system (which itself has path ``""``): ``road``, ``sub.road``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Dict, List, Mapping, Optional, Tuple
from urllib.parse import unquote, urlparse

from ..errors import SspError
from .fmuinfo import FmuInfo, FmuVariable, read_fmu_info
from .model import Component, Connector, Element, System, SystemStructure, Unit

__all__ = ["Node", "Signal", "Tree", "build_tree", "join"]

_FMU_TYPES = ("application/x-fmu-sharedlibrary",)


def join(path: str, name: Optional[str]) -> str:
    if not name:
        return path
    return f"{path}.{name}" if path else name


@dataclass(frozen=True)
class Node:
    path: str
    element: Element
    depth: int
    fmu: Optional[FmuInfo] = None

    @property
    def is_component(self) -> bool:
        return isinstance(self.element, Component)

    @property
    def is_system(self) -> bool:
        return isinstance(self.element, System)

    @property
    def info(self) -> FmuInfo:
        """A component node's FMU (build_tree reads it for every component, or refuses the tree)."""
        if self.fmu is None:
            raise SspError(f"element {self.path!r} has no FMU (it is not a component)")
        return self.fmu

    @property
    def system(self) -> System:
        """A system node's element."""
        if not isinstance(self.element, System):
            raise SspError(f"element {self.path!r} is not a system")
        return self.element


@dataclass(frozen=True)
class Signal:
    """A signal dictionary entry as the flattening sees it (:mod:`cargo_cosim.ssp.signal_dictionary`):
    ``endpoint`` is the one (reference path, connector) that stands for the entry in every system that references
    its dictionary; ``label`` names the entry and its dictionary in messages."""

    endpoint: Tuple[str, str]
    label: str


@dataclass(frozen=True)
class Tree:
    ssd: SystemStructure
    nodes: Dict[str, Node]
    order: Tuple[str, ...]
    units: Dict[str, Unit]
    #: (signal dictionary reference path, connector) -> the entry it names; filled by
    #: :func:`cargo_cosim.ssp.signal_dictionary.resolve_signal_dictionaries`
    signals: Mapping[Tuple[str, str], Signal] = field(default_factory=dict)

    @property
    def components(self) -> List[Node]:
        return [self.nodes[p] for p in self.order if self.nodes[p].is_component]

    def connector(self, owner: str, name: str) -> Optional[Connector]:
        node = self.nodes.get(owner)
        return None if node is None else node.element.connector(name)

    def fmu_variable(self, owner: str, name: str) -> Optional[FmuVariable]:
        node = self.nodes.get(owner)
        if node is None or node.fmu is None:
            return None
        return node.fmu.variables.get(name)


def resolve_source(source: str, base_dir: Path, root: Optional[Path], where: str) -> Path:
    """Resolve a component ``source`` URI relative to the SSD's folder; inside ``root`` when given (archives)."""
    parsed = urlparse(source)
    if parsed.scheme in ("", "file"):
        rel = unquote(parsed.path if parsed.scheme else source)
    else:
        raise SspError(f"{where}: source {source!r}: URI scheme {parsed.scheme!r} is not supported "
                       "(relative paths and file: only)")
    path = Path(rel) if Path(rel).is_absolute() else base_dir / rel
    path = path.resolve()
    if root is not None:
        r = root.resolve()
        if path != r and r not in path.parents:
            raise SspError(f"{where}: source {source!r} points outside the SSP archive")
    return path


def build_tree(ssd: SystemStructure, base_dir: Path, root: Optional[Path] = None) -> Tree:
    """Index the elements of ``ssd`` and read every component's model description.

    Raises one :class:`SspError` listing every component whose source is missing or unreadable.
    """
    nodes: Dict[str, Node] = {}
    order: List[str] = []
    problems: List[str] = []
    origin = ssd.source_file or "<ssd>"

    def visit(element: Element, path: str, depth: int) -> None:
        fmu = None
        if isinstance(element, Component):
            where = f"{origin}: component {path!r}"
            if element.type not in _FMU_TYPES:
                problems.append(f"{where}: type {element.type!r} is not supported (FMUs only)")
            elif element.implementation not in ("any", "CoSimulation"):
                problems.append(f"{where}: implementation {element.implementation!r} is not supported "
                                "(CoSimulation only)")
            else:
                try:
                    fmu_path = resolve_source(element.source, base_dir, root, where)
                    if not fmu_path.is_file():
                        problems.append(f"{where}: source {element.source!r} not found ({fmu_path})")
                    else:
                        fmu = read_fmu_info(fmu_path)
                        if not fmu.co_simulation:
                            has = (f" (it has {' and '.join(fmu.other_interfaces)} only"
                                   + ("; clocks and scheduled execution are not supported"
                                      if "ScheduledExecution" in fmu.other_interfaces else "") + ")"
                                   if fmu.other_interfaces else "")
                            problems.append(f"{where}: FMU {element.source!r} has no CoSimulation interface{has}")
                        elif fmu.fmi_version not in ("2.0", "3.0"):
                            problems.append(f"{where}: FMU {element.source!r} is FMI {fmu.fmi_version}, "
                                            "only FMI 2.0 and 3.0 are supported")
                except SspError as exc:
                    problems.append(str(exc))
        nodes[path] = Node(path, element, depth, fmu)
        order.append(path)
        if isinstance(element, System):
            for child in element.elements:
                visit(child, join(path, child.name), depth + 1)

    visit(ssd.system, "", 0)
    if problems:
        raise SspError(f"{len(problems)} component problem(s): " + " | ".join(problems))
    return Tree(ssd, nodes, tuple(order), {u.name: u for u in ssd.units})
