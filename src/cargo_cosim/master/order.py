"""The Gauss-Seidel stepping order from the connection graph.

Edges run producer -> consumer for every connection whose value changes during stepping. The order is a
topological order of the graph's strongly connected components (Tarjan), so every producer outside a loop steps
before its consumers. Inside a loop (e.g. vehicle <-> cargo) the rule that breaks it is: repeatedly take the
member with the fewest connections coming from members not yet placed (those become one-step-delayed inputs);
ties go to the component declared first. For vehicle <-> cargo (cargo reads z_platform and v_platform, the vehicle
reads F_cargo) the vehicle goes first: one delayed connection instead of two.
"""

from __future__ import annotations

import heapq
from typing import Dict, List, Sequence, Set, Tuple


def strongly_connected_components(n: int, edges: Dict[int, Set[int]]) -> List[List[int]]:
    """Tarjan's algorithm (iterative); components come out in reverse topological order."""
    index: Dict[int, int] = {}
    low: Dict[int, int] = {}
    on_stack: Set[int] = set()
    stack: List[int] = []
    result: List[List[int]] = []
    counter = 0
    for root in range(n):
        if root in index:
            continue
        work = [(root, iter(sorted(edges.get(root, ()))))]
        index[root] = low[root] = counter
        counter += 1
        stack.append(root)
        on_stack.add(root)
        while work:
            node, children = work[-1]
            advanced = False
            for child in children:
                if child not in index:
                    index[child] = low[child] = counter
                    counter += 1
                    stack.append(child)
                    on_stack.add(child)
                    work.append((child, iter(sorted(edges.get(child, ())))))
                    advanced = True
                    break
                if child in on_stack:
                    low[node] = min(low[node], index[child])
            if advanced:
                continue
            work.pop()
            if work:
                parent = work[-1][0]
                low[parent] = min(low[parent], low[node])
            if low[node] == index[node]:
                comp = []
                while True:
                    member = stack.pop()
                    on_stack.discard(member)
                    comp.append(member)
                    if member == node:
                        break
                result.append(sorted(comp))
    return result


def step_order(n: int, connections: Sequence[Tuple[int, int]]) -> List[int]:
    """Component indices in Gauss-Seidel order; ``connections`` lists (producer, consumer) index pairs (repeats
    count: two connections from A to B weigh two)."""
    edges: Dict[int, Set[int]] = {}
    weight: Dict[Tuple[int, int], int] = {}
    for src, dst in connections:
        if src == dst:
            continue  # a component feeding itself is always "delayed"; it does not constrain the order
        edges.setdefault(src, set()).add(dst)
        weight[(src, dst)] = weight.get((src, dst), 0) + 1
    sccs = strongly_connected_components(n, edges)
    scc_of = {member: i for i, comp in enumerate(sccs) for member in comp}
    # Kahn's algorithm on the condensation; among ready components the one declared first goes first.
    succ: Dict[int, Set[int]] = {}
    indegree = [0] * len(sccs)
    for (src, dst) in weight:
        a, b = scc_of[src], scc_of[dst]
        if a != b and b not in succ.setdefault(a, set()):
            succ[a].add(b)
            indegree[b] += 1
    ready = [(min(comp), i) for i, comp in enumerate(sccs) if indegree[i] == 0]
    heapq.heapify(ready)
    order: List[int] = []
    while ready:
        _, ci = heapq.heappop(ready)
        remaining = list(sccs[ci])
        while remaining:
            def delayed_inputs(member: int) -> int:
                return sum(weight.get((other, member), 0) for other in remaining if other != member)  # noqa: B023

            best = min(remaining, key=lambda m: (delayed_inputs(m), m))
            order.append(best)
            remaining.remove(best)
        for nxt in succ.get(ci, ()):
            indegree[nxt] -= 1
            if indegree[nxt] == 0:
                heapq.heappush(ready, (min(sccs[nxt]), nxt))
    return order
