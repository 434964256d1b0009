"""The per-step *program* of a run: a flat list of operations, built once from the exchange plan.

One macro step is written down as operations for the plan at hand: FMI calls with their status checks
(:class:`Call`), element copies ``in_c[i] = out_p[j] * factor + offset`` (:class:`CopyReal`) or through a value
mapping (:class:`CopyOther`), the input extrapolation (:class:`Extrapolate`), and blocks that run only on the
last macro step before an output row (:class:`IfRecord`). Two backends run the same program with the same
arithmetic, so their rows are bit-identical (tested): the Python interpreter of :mod:`cargo_cosim.master.loops`
(the readable reference) and the C interpreter of :mod:`cargo_cosim.master.native`. Both import this module and
not each other's internals. A status above ``Status.WARNING`` raises :class:`CallFailed`.

Per step and component the plan is reduced beforehand to at most one set call per FMI type, one doStep, one get
call per FMI type, the Integer/Boolean copies and the extrapolated copies.

Late record reads (:mod:`cargo_cosim.master.exchange`): at an output point a component whose recorded outputs
depend on inputs that are stale at its coupling read gets those inputs set to the sources' values of that time
(exactly, no extrapolation estimate) and then one more get of its recorded variables. Jacobi: right after its
regular set (which already holds those values), or, when it has extrapolated inputs, an extra exact set before
the late get and the regular (estimated) set. Gauss-Seidel: after every component has stepped, an exact set of
the component's inputs and the late get (its regular set of the next step overwrites them before it steps).
Extra FMI calls therefore happen at output points only, and only for such components.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass
from typing import Any, Callable, List, Mapping, Optional, Sequence, Tuple, Union

from .component import VariableInfo
from .exchange import ComponentExchange, ExtrapolatedCopy


class CallFailed(Exception):
    """A bound call returned discard/error/fatal (or a status outside the standard's values): which component
    (index), which call, which status, at which time."""

    def __init__(self, component: int, call: str, status: int, time_s: float) -> None:
        super().__init__(call)
        self.component, self.call, self.status, self.time_s = component, call, status, time_s


class CallKind(enum.Enum):
    """``STEP``: a doStep, called ``bound(t, hk, 1)``; ``IO``: a batched get or set, called ``bound()``."""

    STEP = "step"
    IO = "io"


class ExtrapolateMode(enum.Enum):
    """Which value an :class:`Extrapolate` sets (:class:`~cargo_cosim.master.exchange.ExtrapolatedCopy`):
    ``RUN`` the step's estimate (``run``), ``END`` the estimate at the step's end t_k+1 (``run_end``), ``EXACT``
    the source's current value (``run_exact``, for a late record read)."""

    RUN = "run"
    END = "end"
    EXACT = "exact"


@dataclass(frozen=True)
class Call:
    """An FMI call (:class:`CallKind`). A status above warning fails the run at ``t`` (``at_end`` False) or at
    ``t + hk`` (the call follows the step's doStep), naming component ``component`` and the call ``what``."""

    kind: CallKind
    bound: Callable[..., int]
    component: int
    what: str
    at_end: bool


@dataclass(frozen=True)
class CopyReal:
    """``dst[di] = src[si] * factor + offset``; the multiplication is skipped for a factor of 1 and the addition
    for an offset of 0 (so -0.0 stays -0.0), in both backends."""

    dst: Any  # the consumer's write buffer (ctypes array)
    di: int
    src: Any  # the producer's read buffer (ctypes array)
    si: int
    factor: float
    offset: float


@dataclass(frozen=True)
class CopyOther:
    """An Integer/Boolean/String copy, through ``mapping`` (``mapping.get(v, v)``) when the connection has one."""

    dst: Any
    di: int
    src: Any
    si: int
    mapping: Optional[Mapping[int, int]]


@dataclass(frozen=True)
class Extrapolate:
    """Set an extrapolated input (:class:`ExtrapolateMode`)."""

    op: ExtrapolatedCopy
    mode: ExtrapolateMode


@dataclass(frozen=True)
class IfRecord:
    """``body`` runs on the last macro step before an output row, ``orelse`` on every other step."""

    body: Tuple[Operation, ...]
    orelse: Tuple[Operation, ...] = ()


Operation = Union[Call, CopyReal, CopyOther, Extrapolate, IfRecord]


def _copies(plan: ComponentExchange, mode: ExtrapolateMode) -> List[Operation]:
    """The copies that fill a consumer's write buffers (the extrapolated ones in ``mode``)."""
    ops: List[Operation] = [CopyReal(*c) for c in plan.real_copies]
    ops += [CopyOther(*c) for c in plan.other_copies]
    ops += [Extrapolate(op, mode) for op in plan.extrapolated]
    return ops


def _io(calls: Sequence[Callable[[], int]], ci: int, what: str, at_end: bool) -> List[Operation]:
    return [Call(CallKind.IO, call, ci, what, at_end) for call in calls]


def _end_correction(plan: ComponentExchange, ci: int) -> List[Operation]:
    """For a consumer with extrapolated inputs whose outputs are read after doStep: set those inputs to their
    t_k+1 estimate (the operations, in an :class:`IfRecord` when only the output points need them).

    Needed when a value read by the regular get depends (ModelStructure) on an extrapolated input: every step if
    it is a coupling value, only at output points if it is recorded only. Recorded values read late (after the
    exact inputs of the output point are set) never need it.
    """
    ops = plan.extrapolated
    if not ops or not plan.sets():
        return []
    extrapolated_inputs = {op.target for op in ops}

    def depends(infos: Sequence[VariableInfo]) -> bool:
        return any(info.depends_on is None or bool(extrapolated_inputs & set(info.depends_on)) for info in infos)

    coupling = [info for rs in plan.reads.values() for info in rs.infos[:rs.n_coupling]]
    recorded = [info for rs in plan.reads.values() if rs.get_late is None for info in rs.infos[rs.record_start:]]
    if depends(coupling):
        at_record_only = False
    elif depends(recorded):
        at_record_only = True
    else:
        return []  # no output read after doStep depends on an extrapolated input: nothing to fix
    fix = [Extrapolate(op, ExtrapolateMode.END) for op in ops] + _io(plan.sets(), ci, "fmi2Set", True)
    return [IfRecord(tuple(fix))] if at_record_only else fix


def _get(plan: ComponentExchange, ci: int) -> List[Operation]:
    """The coupling reads after doStep; at output points the reads that take the recorded values along."""
    plain, rec = plan.gets(False), plan.gets(True)
    if plain == rec:
        return _io(plain, ci, "fmi2Get", True)
    return [IfRecord(tuple(_io(rec, ci, "fmi2Get", True)), tuple(_io(plain, ci, "fmi2Get", True)))]


def _late(plan: ComponentExchange, ci: int, exact_set: bool) -> List[Operation]:
    """``if record:`` [exact copies and set], the late get(s) of the recorded values (nothing if none)."""
    late = plan.late_gets()
    if not late:
        return []
    body: List[Operation] = []
    if exact_set and plan.sets():
        body += _copies(plan, ExtrapolateMode.EXACT) + _io(plan.sets(), ci, "fmi2Set", True)
    body += _io(late, ci, "fmi2Get", True)
    return [IfRecord(tuple(body))]


def build_program(jacobi: bool, order: Sequence[int], plans: Sequence[ComponentExchange],
                  do_steps: Sequence[Callable[[float, float, int], int]]) -> Tuple[Operation, ...]:
    """The operations of one macro step.

    Jacobi, per step: every doStep(t_k, h) (system order); every get; every consumer's copies and set (the inputs
    for t_k+1). Gauss-Seidel, per step, component by component in ``order``: copies and set from the latest
    producer values, doStep, get. Components whose recorded outputs depend on stale inputs read them late (module
    doc), before the row is stored.
    """
    ops: List[Operation] = []
    if jacobi:
        ops += [Call(CallKind.STEP, do_steps[ci], ci, "fmi2DoStep", False) for ci in range(len(plans))]
        for ci, plan in enumerate(plans):
            ops += _end_correction(plan, ci)
        for ci, plan in enumerate(plans):
            ops += _get(plan, ci)
        for ci, plan in enumerate(plans):
            if plan.extrapolated:  # the regular set holds estimates: read late after an exact set, then set those
                ops += _late(plan, ci, exact_set=True)
            if plan.sets():
                ops += _copies(plan, ExtrapolateMode.RUN) + _io(plan.sets(), ci, "fmi2Set", True)
            if not plan.extrapolated:
                ops += _late(plan, ci, exact_set=False)
    else:
        for ci in order:
            plan = plans[ci]
            if plan.sets():
                ops += _copies(plan, ExtrapolateMode.RUN) + _io(plan.sets(), ci, "fmi2Set", False)
            ops.append(Call(CallKind.STEP, do_steps[ci], ci, "fmi2DoStep", False))
            ops += _end_correction(plan, ci) + _get(plan, ci)
        for ci in order:
            ops += _late(plans[ci], ci, exact_set=True)
    return tuple(ops)


def listing(program: Sequence[Operation], depth: int = 0) -> List[str]:
    """The program as text, one line per operation (what a benchmark or a reader looks at)."""
    lines: List[str] = []
    pad = "  " * depth
    for op in program:
        if isinstance(op, Call):
            lines.append(f"{pad}{op.what}  component {op.component}" + ("" if op.kind is CallKind.IO else
                                                                         "  (t, hk)"))
        elif isinstance(op, CopyReal):
            lines.append(f"{pad}copy real  [{op.di}] = [{op.si}] * {op.factor!r} + {op.offset!r}")
        elif isinstance(op, CopyOther):
            mapped = f"mapping {dict(op.mapping)!r} of " if op.mapping is not None else ""
            lines.append(f"{pad}copy  [{op.di}] = {mapped}[{op.si}]")
        elif isinstance(op, Extrapolate):
            lines.append(f"{pad}extrapolate {op.mode.value}  {op.op.target}")
        else:
            lines.append(f"{pad}if output point:")
            lines += listing(op.body, depth + 1)
            if op.orelse:
                lines.append(f"{pad}else:")
                lines += listing(op.orelse, depth + 1)
    return lines


__all__ = ["Call", "CallFailed", "CallKind", "CopyOther", "CopyReal", "Extrapolate", "ExtrapolateMode",
           "IfRecord", "Operation", "build_program", "listing"]
