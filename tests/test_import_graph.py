"""The imports of ``src/cargo_cosim`` flow one way: no module imports itself back, and no layer does either.

The graph is built from the source's AST, top-level *and* function-local imports (a lazy import only hides a
cycle: it does not remove it). An edge ``a -> b`` means module ``a`` has an ``import`` naming module ``b``; for
``from p import x`` that is ``p.x`` when ``x`` is a module, else ``p``. Two graphs are checked:

- modules (``cargo_cosim.master.loops``, ...): no strongly connected component with more than one module;
- layers (the first name under ``cargo_cosim``: ``physics``, ``fmi``, ``ssp``, ``master``, ``report``,
  ``verification``, ``sweep``, ``cargo``, ``commands``, and the top-level modules ``errors``, ``cache``,
  ``cli``): no cycle either, e.g. ``report`` <-> ``verification``.

A failure names the cycle as a path ``a -> b -> ... -> a``. A package importing its own submodule (its
``__init__``) is an edge like any other.

And the generic co-simulation core knows no product: no module of :data:`GENERIC_LAYERS` imports a module of
:data:`PRODUCT_LAYERS` (a product plugs in through registries, e.g. ``report/postprocess.py``).
"""

from __future__ import annotations

import ast
from pathlib import Path
from typing import Dict, FrozenSet, List, Optional, Set, Tuple

import pytest

PACKAGE = "cargo_cosim"
PACKAGE_DIR = Path(__file__).resolve().parents[1] / "src" / PACKAGE

#: Module pairs allowed to import each other for now: none (master.loops <-> master.native went with issue 14:
#: the operations live in master.program, which both backends import).
ALLOWED_MODULE_CYCLES: FrozenSet[FrozenSet[str]] = frozenset()

#: the generic layers (any SSP system, any FMU) and the product built on them (the cargo-securing system)
GENERIC_LAYERS = frozenset({"physics", "fmi", "ssp", "master", "report", "errors", "cache"})
PRODUCT_LAYERS = frozenset({"cargo"})

Graph = Dict[str, Set[str]]


def _modules(package_dir: Path) -> Dict[str, Tuple[Path, bool]]:
    """``{dotted module name: (file, is a package __init__)}`` of every .py under ``package_dir``."""
    out: Dict[str, Tuple[Path, bool]] = {}
    for path in sorted(package_dir.rglob("*.py")):
        parts = list(path.relative_to(package_dir.parent).with_suffix("").parts)
        is_package = parts[-1] == "__init__"
        if is_package:
            parts = parts[:-1]
        out[".".join(parts)] = (path, is_package)
    return out


def _known(name: str, modules: Dict[str, Tuple[Path, bool]]) -> Optional[str]:
    """The longest prefix of ``name`` that is a module of the package (None outside it)."""
    while name and name not in modules:
        name = name.rpartition(".")[0]
    return name or None


def _imported(tree: ast.AST, module: str, is_package: bool, modules: Dict[str, Tuple[Path, bool]]) -> Set[str]:
    package = module if is_package else module.rpartition(".")[0]
    out: Set[str] = set()
    for node in ast.walk(tree):  # every import, at any depth (function-local ones included)
        if isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name == PACKAGE or alias.name.startswith(PACKAGE + "."):
                    hit = _known(alias.name, modules)
                    if hit is not None:
                        out.add(hit)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - (node.level - 1)]
                source = ".".join(base + ([node.module] if node.module else []))
            else:
                source = node.module or ""
            if source != PACKAGE and not source.startswith(PACKAGE + "."):
                continue
            for alias in node.names:
                candidate = f"{source}.{alias.name}"
                hit = candidate if candidate in modules else _known(source, modules)
                if hit is not None:
                    out.add(hit)
    out.discard(module)
    return out


def module_graph(package_dir: Path = PACKAGE_DIR) -> Graph:
    """``{module: modules it imports}`` over the package (module doc)."""
    modules = _modules(package_dir)
    graph: Graph = {}
    for name, (path, is_package) in modules.items():
        tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
        graph[name] = _imported(tree, name, is_package, modules)
    return graph


def layer_of(module: str) -> str:
    """``cargo_cosim.master.engine`` -> ``master``; the root package is its own layer."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else parts[0]


def layer_graph(modules: Graph) -> Graph:
    graph: Graph = {layer_of(m): set() for m in modules}
    for source, targets in modules.items():
        for target in targets:
            if layer_of(source) != layer_of(target):
                graph[layer_of(source)].add(layer_of(target))
    return graph


def strongly_connected(graph: Graph) -> List[List[str]]:
    """The strongly connected components with more than one node (Tarjan's algorithm, iterative)."""
    index: Dict[str, int] = {}
    low: Dict[str, int] = {}
    stack: List[str] = []
    on_stack: Set[str] = set()
    found: List[List[str]] = []
    counter = 0
    for root in sorted(graph):
        if root in index:
            continue
        work: List[Tuple[str, List[str]]] = [(root, sorted(graph.get(root, ())))]
        index[root] = low[root] = counter
        counter += 1
        stack.append(root)
        on_stack.add(root)
        while work:
            node, pending = work[-1]
            if pending:
                nxt = pending.pop(0)
                if nxt not in index:
                    index[nxt] = low[nxt] = counter
                    counter += 1
                    stack.append(nxt)
                    on_stack.add(nxt)
                    work.append((nxt, sorted(graph.get(nxt, ()))))
                elif nxt in on_stack:
                    low[node] = min(low[node], index[nxt])
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[node])
            if low[node] == index[node]:
                component: List[str] = []
                while True:
                    member = stack.pop()
                    on_stack.discard(member)
                    component.append(member)
                    if member == node:
                        break
                if len(component) > 1:
                    found.append(sorted(component))
    return found


def cycle_path(graph: Graph, component: List[str]) -> List[str]:
    """One cycle through ``component``'s first node, as ``[a, b, ..., a]`` (breadth-first: a shortest one)."""
    members = set(component)
    start = component[0]
    previous: Dict[str, str] = {}
    frontier = [start]
    while frontier:
        nxt: List[str] = []
        for node in frontier:
            for target in sorted(graph.get(node, ())):
                if target not in members:
                    continue
                if target == start:
                    path = [node]
                    while path[-1] != start:
                        path.append(previous[path[-1]])
                    return path[::-1] + [start]
                if target not in previous:
                    previous[target] = node
                    nxt.append(target)
        frontier = nxt
    return component + [start]  # pragma: no cover - a strongly connected component always has a cycle


def _without_allowed(graph: Graph) -> Graph:
    out = {source: set(targets) for source, targets in graph.items()}
    for pair in ALLOWED_MODULE_CYCLES:
        a, b = sorted(pair)
        out.get(a, set()).discard(b)
        out.get(b, set()).discard(a)
    return out


def _describe(graph: Graph, components: List[List[str]]) -> str:
    return "; ".join(" -> ".join(cycle_path(graph, c)) for c in components)


def test_the_graph_sees_top_level_and_function_local_imports() -> None:
    graph = module_graph()
    # top level: engine imports its settings; function-local: the run command imports the master inside run()
    assert f"{PACKAGE}.master.settings" in graph[f"{PACKAGE}.master.engine"]
    assert f"{PACKAGE}.master" in graph[f"{PACKAGE}.commands.run_ssp"]


def test_a_cycle_is_found_and_named() -> None:
    graph: Graph = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}
    components = strongly_connected(graph)
    assert components == [["a", "b", "c"]]
    assert _describe(graph, components) == "a -> b -> c -> a"


def test_the_allowed_pair_is_still_a_cycle() -> None:
    """The allowance is for a cycle that exists; when it is gone, remove it from ALLOWED_MODULE_CYCLES."""
    graph = module_graph()
    for pair in ALLOWED_MODULE_CYCLES:
        a, b = sorted(pair)
        if not (b in graph.get(a, set()) and a in graph.get(b, set())):
            pytest.fail(f"{a} <-> {b} no longer import each other: drop the pair from ALLOWED_MODULE_CYCLES")


def test_no_module_cycle() -> None:
    graph = _without_allowed(module_graph())
    components = strongly_connected(graph)
    assert not components, f"import cycle(s) between modules: {_describe(graph, components)}"


def test_no_layer_cycle() -> None:
    graph = layer_graph(_without_allowed(module_graph()))
    components = strongly_connected(graph)
    assert not components, f"import cycle(s) between layers: {_describe(graph, components)}"


def test_the_generic_core_imports_no_product() -> None:
    graph = module_graph()
    leaks = sorted(f"{source} -> {target}" for source, targets in graph.items() for target in targets
                   if layer_of(source) in GENERIC_LAYERS and layer_of(target) in PRODUCT_LAYERS)
    assert not leaks, "generic modules importing the product: " + "; ".join(leaks)
