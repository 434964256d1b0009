"""Check a FlatSystem's connections and names against the components' variables, all problems at once.

A connection is accepted when both ends exist, the target is an input (FMI 2.0 co-simulation lets a master set
inputs during stepping), the source is an output, parameter or calculated parameter, both ends have the same FMI
type family (Enumeration travels as Integer; an Integer may feed an Int64, which holds it exactly) and no input
has two sources, also through two names of one variable (an FMI 3.0 ``<Alias>``, an FMI 2.0 alias set:
:attr:`cargo_cosim.variables.Variable.alias_of`; the master would set it twice a step, the last set winning).
Real connections carry factor/offset,
Integer/Boolean/Enumeration connections an optional mapping.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Dict, List, Optional, Sequence, Set, Tuple

from ..errors import OptionError, SspConnectionError
from ..ssp.flat import FlatConnection, FlatSystem, VariableRef, VariableType
from .component import Causality, Component, VariableInfo, fmi_type

# a local is connected as an output (SSP 2.0 connector kind 'local'; FMI 3.0 lets a master get it)
_SOURCE_CAUSALITIES = (Causality.OUTPUT, Causality.PARAMETER, Causality.CALCULATED_PARAMETER, Causality.LOCAL)


@dataclass(frozen=True)
class Endpoint:
    """A resolved variable: index of the component in system order and its :class:`VariableInfo`."""

    component: int
    info: VariableInfo


@dataclass(frozen=True)
class ResolvedConnection:
    source: Endpoint
    target: Endpoint
    connection: FlatConnection

    @property
    def target_name(self) -> str:
        return str(self.connection.target)


def resolve_connections(system: FlatSystem, components: Sequence[Component]) -> List[ResolvedConnection]:
    """Resolve every connection; raise one :class:`SspConnectionError` listing every problem."""
    index = {comp.name: i for i, comp in enumerate(components)}
    problems: List[str] = []
    resolved: List[ResolvedConnection] = []
    # (component, the variable itself) -> (the target's name, its source): an alias is the variable's other name
    seen_targets: Dict[Tuple[str, str], Tuple[str, str]] = {}

    def lookup(ref: VariableRef, role: str) -> Optional[Endpoint]:
        ci = index.get(ref.component)
        if ci is None:
            problems.append(f"{role} {ref}: no component {ref.component!r}")
            return None
        info = components[ci].variables.get(ref.variable)
        if info is None:
            problems.append(f"{role} {ref}: component {ref.component!r} has no variable {ref.variable!r}")
            return None
        return Endpoint(ci, info)

    for conn in system.connections:
        src = lookup(conn.source, "connection source")
        dst = lookup(conn.target, "connection target")
        if src is None or dst is None:
            continue
        where = f"connection {conn.source} -> {conn.target}"
        ok = True
        if dst.info.causality is not Causality.INPUT:
            problems.append(f"{where}: target causality is {dst.info.causality.value!r}, expected 'input'")
            ok = False
        if src.info.causality not in _SOURCE_CAUSALITIES:
            problems.append(
                f"{where}: source causality is {src.info.causality.value!r}, expected output, parameter, "
                "calculatedParameter or local"
            )
            ok = False
        if not _carries(fmi_type(src.info.type), fmi_type(dst.info.type)):
            problems.append(f"{where}: type mismatch, source is {src.info.type.value}, target {dst.info.type.value}")
            ok = False
        elif not _carries(fmi_type(conn.type), fmi_type(dst.info.type)):
            problems.append(f"{where}: connection type {conn.type.value} but the variables are {dst.info.type.value}")
            ok = False
        if conn.mapping is not None and fmi_type(dst.info.type) in (VariableType.REAL, VariableType.STRING,
                                                                    VariableType.BINARY):
            problems.append(f"{where}: a value mapping is only allowed on integer, Boolean and Enumeration connections")
            ok = False
        if (conn.factor != 1.0 or conn.offset != 0.0) and fmi_type(dst.info.type) is not VariableType.REAL:
            problems.append(f"{where}: factor/offset are only allowed on Real connections")
            ok = False
        key = (conn.target.component, dst.info.base_name)
        if key in seen_targets:
            first_target, first_source = seen_targets[key]
            if first_target == str(conn.target):
                problems.append(f"input {conn.target} has two sources: {first_source} and {conn.source}")
            else:
                problems.append(
                    f"connections {first_source} -> {first_target} and {conn.source} -> {conn.target} set one "
                    f"input: {first_target} and {conn.target} are aliases of one variable "
                    f"({conn.target.component}.{dst.info.base_name}), which takes one source")
            ok = False
        else:
            seen_targets[key] = (str(conn.target), str(conn.source))
        if ok:
            resolved.append(ResolvedConnection(src, dst, conn))
    if problems:
        raise SspConnectionError(f"{len(problems)} connection problem(s): " + "; ".join(problems))
    return resolved


# (source, target) value types of different master types that a connection carries exactly: every 32-bit Integer
# is an Int64 (FMI 2.0 Integer or FMI 3.0 Int32/Int16/... into an FMI 3.0 Int64/UInt32's buffer)
_WIDENING = {(VariableType.INTEGER, VariableType.INT64)}


def _carries(source: VariableType, target: VariableType) -> bool:
    return source is target or (source, target) in _WIDENING


def resolve_names(names: Sequence[str], components: Sequence[Component], what: str) -> List[Endpoint]:
    """Resolve ``component.variable`` names (component names may themselves contain dots); one error for all."""
    out: List[Endpoint] = []
    unknown: List[str] = []
    for name in names:
        hit = _split_name(name, components)
        if hit is None:
            unknown.append(name)
        else:
            out.append(hit)
    if unknown:
        known = ", ".join(c.name for c in components)
        raise OptionError(
            f"{what}: unknown variable(s) {', '.join(repr(u) for u in unknown)} "
            f"(expected component.variable with component one of: {known})"
        )
    return out


def _split_name(name: str, components: Sequence[Component]) -> Optional[Endpoint]:
    for ci, comp in enumerate(components):
        prefix = comp.name + "."
        if name.startswith(prefix):
            info = comp.variables.get(name[len(prefix):])
            if info is not None:
                return Endpoint(ci, info)
    return None


def default_record(components: Sequence[Component]) -> List[Endpoint]:
    """Every output of every component, in system and model order, except Binary ones (no result column holds
    bytes: :func:`cargo_cosim.master.exchange.build_exchange`), each value once: an alias
    (:attr:`cargo_cosim.variables.Variable.alias_of`) is the same value, recorded only when asked for by name.
    The name is the variable's own (FMPy lists FMI 3.0 aliases after every variable; an FMI 2.0 alias set's base
    is its first member), or the first output name of a value whose own name is no output (an FMI 2.0 output
    in the alias set of a local: the output is still recorded)."""
    out: List[Endpoint] = []
    for ci, comp in enumerate(components):
        recorded: Set[str] = set()  # the variables themselves (base names) recorded so far
        for info in comp.variables.values():
            if (info.causality is Causality.OUTPUT and info.type is not VariableType.BINARY
                    and info.base_name not in recorded):
                recorded.add(info.base_name)
                out.append(Endpoint(ci, info))
    return out
