"""The exchange plan: which values move between components, in which buffers, with which calls. Built once.

Per component and FMI type there is at most one read (``fmi2GetReal`` of every output that some consumer reads,
plus, at output points only, the recorded variables in the same call) and one write (``fmi2SetReal`` of every
input fed by a changing source). Inputs fed by constants or parameters are written during initialization only.
A connection copies ``target = factor * source + offset`` (Real) or ``mapping.get(source, source)``
(Integer/Boolean/Enumeration) from the producer's read buffer into the consumer's write buffer.

Read buffer layout per component and type: ``[coupling-only | coupling-and-recorded | recorded-only]``, so the
coupling part (read every step) and the recorded part (copied into the result at output points) are each one
contiguous slice of the same ctypes array.

Late record reads (DESIGN.md "Master semantics": a row holds the values *as at that time*). A recorded output
with direct feedthrough (ModelStructure: it depends on an input; no dependency list = depends on everything) is
only "as at t_k" once the inputs of t_k are set. The coupling read of an output point happens before that (after
doStep, with the inputs of the step just done still set), so for a component whose recorded variables depend on
an input that is *stale* at that moment -- every dynamic input under Jacobi, the delayed ones (source later in the
order) under Gauss-Seidel -- the recorded slice is read by a second call ``get_late`` into its own buffer
``late_buffer`` after the inputs of t_k have been set (their exact values, no extrapolation estimate; see
:mod:`cargo_cosim.master.loops`). Its coupling buffer is left alone, so the coupling (and thus the dynamics) does
not depend on the output interval.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Dict, List, Mapping, Optional, Sequence, Set, Tuple

import numpy as np

from ..errors import OptionError
from ..ssp.flat import VariableType
from .component import BoundCall, Component, VariableInfo, buffer_type, fmi_type
from .settings import Extrapolation
from .validate import Endpoint, ResolvedConnection

_TYPES = (VariableType.REAL, VariableType.INTEGER, VariableType.BOOLEAN, VariableType.STRING, VariableType.INT64,
          VariableType.UINT64, VariableType.BINARY)
# numpy view of a recorded read buffer per value type (the others hold int: Integer, Enumeration, Boolean)
_RECORD_DTYPES: Dict[VariableType, Any] = {VariableType.REAL: np.float64, VariableType.INT64: np.int64,
                                           VariableType.UINT64: np.uint64}


@dataclass
class ReadSet:
    """Reads of one component for one FMI type."""

    var_type: VariableType
    infos: List[VariableInfo] = field(default_factory=list)
    n_coupling: int = 0  # infos[:n_coupling] are read every step
    record_start: int = 0  # infos[record_start:] are recorded
    buffer: Any = None  # a ctypes array of buffer_type(var_type)
    get_coupling: Optional[BoundCall] = None  # None when no coupling values
    get_all: Optional[BoundCall] = None  # coupling + recorded, None when nothing at all
    late_buffer: Any = None  # the recorded values read after the inputs of t_k are set (see module doc)
    get_late: Optional[BoundCall] = None  # None unless the recorded part is read late

    def slot(self, name: str) -> int:
        for i, info in enumerate(self.infos):
            if info.name == name:
                return i
        raise KeyError(name)


@dataclass
class WriteSet:
    var_type: VariableType
    infos: List[VariableInfo] = field(default_factory=list)
    buffer: Any = None  # a ctypes array of buffer_type(var_type)
    set_call: Optional[BoundCall] = None


class ExtrapolatedCopy:
    """A Real connection whose input is set to the source's estimated value at the step midpoint.

    ``forward`` = the source has already stepped to t_k+1 when the copy runs (Gauss-Seidel, producer first):
    interpolate between u_k and u_k+1; otherwise extrapolate from u_k, u_k-1 (, u_k-2). See
    :class:`cargo_cosim.master.settings.Extrapolation` for the formulas.
    """

    __slots__ = ("dst", "di", "src", "si", "factor", "offset", "forward", "quadratic", "start", "history", "target")

    def __init__(self, dst: Any, di: int, src: Any, si: int, factor: float, offset: float, forward: bool,
                 quadratic: bool, target: str = "", start: bool = False) -> None:
        self.dst, self.di, self.src, self.si, self.target, self.start = dst, di, src, si, target, start
        self.factor, self.offset = factor, offset
        self.forward, self.quadratic = forward, quadratic
        self.history: List[float] = []  # the last three source samples on the grid, newest last

    def prime(self, first_run_sees_u0: bool) -> None:
        """Set the input to the source value at t_start and start the history there.

        ``first_run_sees_u0``: the first :meth:`run` will see u_0 again (a Gauss-Seidel delayed connection), so
        u_0 must not be in the history yet.
        """
        u0 = self.src[self.si]
        self.dst[self.di] = u0 * self.factor + self.offset
        self.history = [] if first_run_sees_u0 else [u0]

    def run(self) -> None:
        u = self.src[self.si]
        h = self.history
        if self.start:  # the value at the step's start t_k (the FMU moves the input inside the step itself)
            est = h[-1] if (self.forward and h) else u
        elif self.forward:
            if not h:
                est = u
            elif self.quadratic and len(h) >= 2:
                est = (3.0 * u + 6.0 * h[-1] - h[-2]) * 0.125
            else:
                est = 0.5 * (u + h[-1])
        else:
            if not h:
                est = u
            elif self.quadratic and len(h) >= 2:
                est = (15.0 * u - 10.0 * h[-1] + 3.0 * h[-2]) * 0.125
            else:
                est = u + 0.5 * (u - h[-1])
        h.append(u)
        if len(h) > 3:
            del h[0]
        self.dst[self.di] = est * self.factor + self.offset

    def run_exact(self) -> None:
        """Set the input to the source's current value itself (for a late record read; the history is untouched)."""
        self.dst[self.di] = self.src[self.si] * self.factor + self.offset

    def run_end(self) -> None:
        """Set the input to its estimate at the step's end t_k+1 (after doStep, before the outputs are read).

        Forward: u_k+1 itself. Delayed: linear ``2 u_k - u_k-1``, quadratic ``3 u_k - 3 u_k-1 + u_k-2``.
        """
        h = self.history
        if self.forward or len(h) < 2:
            est = h[-1]
        elif self.quadratic and len(h) >= 3:
            est = 3.0 * h[-1] - 3.0 * h[-2] + h[-3]
        else:
            est = 2.0 * h[-1] - h[-2]
        self.dst[self.di] = est * self.factor + self.offset


@dataclass
class ComponentExchange:
    reads: Dict[VariableType, ReadSet]
    writes: Dict[VariableType, WriteSet]
    # (dst, di, src, si, factor, offset)
    real_copies: List[Tuple[Any, int, Any, int, float, float]] = field(default_factory=list)
    # (dst, di, src, si, mapping | None)
    other_copies: List[Tuple[Any, int, Any, int, Optional[Dict[int, int]]]] = field(default_factory=list)
    extrapolated: List[ExtrapolatedCopy] = field(default_factory=list)

    def gets(self, with_record: bool) -> Tuple[BoundCall, ...]:
        """The coupling reads; ``with_record``: also the recorded values that are read together with them."""
        calls = []
        for rs in self.reads.values():
            call = rs.get_all if with_record and rs.get_late is None else rs.get_coupling
            if call is not None:
                calls.append(call)
        return tuple(calls)

    def late_gets(self) -> Tuple[BoundCall, ...]:
        """The reads of recorded values that must wait until the inputs of the output point are set."""
        return tuple(rs.get_late for rs in self.reads.values() if rs.get_late is not None)

    def sets(self) -> Tuple[BoundCall, ...]:
        return tuple(ws.set_call for ws in self.writes.values() if ws.set_call is not None)


def _normalize_mapping(var_type: VariableType, mapping: Optional[Mapping[Any, Any]]) -> Optional[Dict[int, int]]:
    if mapping is None:
        return None
    if fmi_type(var_type) is VariableType.BOOLEAN:
        return {int(bool(k)): int(bool(v)) for k, v in mapping.items()}
    return {int(k): int(v) for k, v in mapping.items()}


def build_exchange(
    components: Sequence[Component],
    connections: Sequence[ResolvedConnection],
    record: Sequence[Endpoint] = (),
    extrapolation: Optional[Dict[str, Extrapolation]] = None,
    forward: Optional[Dict[str, bool]] = None,
    late_reads: bool = True,
) -> List[ComponentExchange]:
    """Allocate buffers and bind calls for ``connections`` (and ``record`` reads) once; see the module docstring.

    ``extrapolation`` maps target ``component.variable`` -> mode for continuous Real connections; ``forward``
    says per target whether its source steps before it (Gauss-Seidel) -- both only for the stepping exchange.
    ``late_reads`` False: recorded feedthrough outputs are taken from the coupling read (FeedthroughRows.STALE).
    """
    n = len(components)
    coupling: List[Dict[VariableType, List[VariableInfo]]] = [{} for _ in range(n)]
    recorded: List[Dict[VariableType, List[VariableInfo]]] = [{} for _ in range(n)]
    inputs: List[Dict[VariableType, List[VariableInfo]]] = [{} for _ in range(n)]
    for rc in connections:
        t = fmi_type(rc.source.info.type)
        lst = coupling[rc.source.component].setdefault(t, [])
        if rc.source.info not in lst:
            lst.append(rc.source.info)
        inputs[rc.target.component].setdefault(fmi_type(rc.target.info.type), []).append(rc.target.info)
    binary = [ep.info.name for ep in record if ep.info.type is VariableType.BINARY]
    if binary:  # no result column holds bytes (the rows are numbers, Strings kept as text)
        raise OptionError(f"record: Binary variable(s) {', '.join(binary)} cannot be recorded (a result row holds "
                          "numbers and text; a Binary value can still be connected)")
    for ep in record:
        lst = recorded[ep.component].setdefault(fmi_type(ep.info.type), [])
        if ep.info not in lst:
            lst.append(ep.info)

    plans: List[ComponentExchange] = []
    for ci, comp in enumerate(components):
        reads: Dict[VariableType, ReadSet] = {}
        writes: Dict[VariableType, WriteSet] = {}
        for t in _TYPES:
            c_vars = coupling[ci].get(t, [])
            r_vars = recorded[ci].get(t, [])
            if c_vars or r_vars:
                rec_names = {v.name for v in r_vars}
                c_names = {v.name for v in c_vars}
                ordered = [v for v in c_vars if v.name not in rec_names] + [v for v in c_vars if v.name in rec_names]
                ordered += [v for v in r_vars if v.name not in c_names]
                rs = ReadSet(t, ordered, n_coupling=len(c_vars), record_start=len(ordered) - len(r_vars))
                ctype = buffer_type(t)
                rs.buffer = (ctype * len(ordered))()
                vrs = [v.value_reference for v in ordered]
                rs.get_all = comp.bind_get(t, vrs, rs.buffer)
                if len(c_vars) == len(ordered):
                    rs.get_coupling = rs.get_all
                elif c_vars:
                    view = (ctype * len(c_vars)).from_buffer(rs.buffer)
                    rs.get_coupling = comp.bind_get(t, vrs[: len(c_vars)], view)
                reads[t] = rs
            in_vars = inputs[ci].get(t, [])
            if in_vars:
                ws = WriteSet(t, list(in_vars))
                ws.buffer = (buffer_type(t) * len(in_vars))()
                ws.set_call = comp.bind_set(t, [v.value_reference for v in in_vars], ws.buffer)
                writes[t] = ws
        plans.append(ComponentExchange(reads, writes))

    stale: List[Set[str]] = [set() for _ in range(n)]  # per component: inputs not yet at t_k when the coupling is read
    if record and late_reads:
        for rc in connections:
            if not (forward or {}).get(rc.target_name, False):
                stale[rc.target.component].add(rc.target.info.name)
    for ci, comp in enumerate(components):
        for t, rs in plans[ci].reads.items():
            rec = rs.infos[rs.record_start:]
            if rec and any(_reads_stale(info, stale[ci]) for info in rec):
                rs.late_buffer = (buffer_type(t) * len(rec))()
                rs.get_late = comp.bind_get(t, [v.value_reference for v in rec], rs.late_buffer)

    for rc in connections:
        t = fmi_type(rc.target.info.type)
        # the source's own type: an Integer source may feed an Int64 target (validate: exact widening)
        rs = plans[rc.source.component].reads[fmi_type(rc.source.info.type)]
        src_buf = rs.buffer
        si = rs.slot(rc.source.info.name)
        ws = plans[rc.target.component].writes[t]
        di = ws.infos.index(rc.target.info)
        target = rc.target_name
        mode = (extrapolation or {}).get(target, Extrapolation.NONE)
        conn = rc.connection
        if t is VariableType.REAL:
            if mode is not Extrapolation.NONE and rc.source.info.variability.value == "continuous":
                plans[rc.target.component].extrapolated.append(
                    ExtrapolatedCopy(ws.buffer, di, src_buf, si, float(conn.factor), float(conn.offset),
                                     forward=bool((forward or {}).get(target, False)),
                                     quadratic=mode is Extrapolation.QUADRATIC, target=rc.target.info.name,
                                     start=mode is Extrapolation.START)
                )
            else:
                plans[rc.target.component].real_copies.append(
                    (ws.buffer, di, src_buf, si, float(conn.factor), float(conn.offset))
                )
        else:
            plans[rc.target.component].other_copies.append(
                (ws.buffer, di, src_buf, si, _normalize_mapping(t, conn.mapping))
            )
    return plans


def _reads_stale(info: VariableInfo, stale: Set[str]) -> bool:
    """Whether the value of ``info`` depends on one of the ``stale`` inputs (ModelStructure; unknown = yes)."""
    if not stale:
        return False
    if info.name in stale:  # a recorded input itself
        return True
    if info.causality.value == "input":
        return False
    return info.depends_on is None or not stale.isdisjoint(info.depends_on)


def run_copies(plan: ComponentExchange) -> None:
    """Fill ``plan``'s write buffers from its producers' read buffers (the slow, general path)."""
    _plain_copies(plan)
    for op in plan.extrapolated:
        op.run()


def _plain_copies(plan: ComponentExchange) -> None:
    """The copies without extrapolation: Real with factor/offset, others through their mapping."""
    for dst, di, src, si, factor, offset in plan.real_copies:
        dst[di] = src[si] * factor + offset
    for dst, di, src, si, mapping in plan.other_copies:
        value = src[si]
        dst[di] = value if mapping is None else mapping.get(value, value)


def string_record_reads(plans: Sequence[ComponentExchange]) -> List[Tuple[int, ReadSet, object, int]]:
    """Per String read set with recorded values: (component, read set, buffer holding them, first index)."""
    out = []
    for ci, plan in enumerate(plans):
        rs = plan.reads.get(VariableType.STRING)
        if rs is not None and len(rs.infos) > rs.record_start:
            if rs.get_late is not None:
                out.append((ci, rs, rs.late_buffer, 0))
            else:
                out.append((ci, rs, rs.buffer, rs.record_start))
    return out


def record_views(plans: Sequence[ComponentExchange]) -> List[Tuple[ReadSet, np.ndarray, int]]:
    """Per numeric read set with recorded values: (read set, numpy view of the recorded slice, number of columns).
    Recorded Strings are not in a numeric view: :func:`string_record_reads`."""
    out = []
    for plan in plans:
        for rs in plan.reads.values():
            n_rec = len(rs.infos) - rs.record_start
            if n_rec and rs.var_type is not VariableType.STRING:
                dtype = _RECORD_DTYPES.get(rs.var_type, np.intc)
                if rs.get_late is not None:
                    out.append((rs, np.frombuffer(rs.late_buffer, dtype=dtype), n_rec))
                    continue
                full = np.frombuffer(rs.buffer, dtype=dtype)
                out.append((rs, full[rs.record_start:], n_rec))
    return out
