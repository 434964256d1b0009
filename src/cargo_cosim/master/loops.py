"""The stepping loops (Jacobi, Gauss-Seidel), built once per run from the exchange plan.

The per-step work is first written down as a *program*, a flat list of operations for the plan at hand (FMI calls
with their status checks, element copies ``in_c[i] = out_p[j] * factor + offset``, the input extrapolation, and
blocks that run only at output points), and then run by one of two backends:

- ``native`` (:mod:`cargo_cosim.master.native`): a small C interpreter of the program that calls the FMUs'
  function pointers directly: no ctypes call and no Python per step (benchmarks/bench_native.py measures the
  difference). Used when every call is a raw FMI function pointer (``.native`` on the bound call, see
  :mod:`cargo_cosim.master.fmu2`), every copy is between double/int buffers, no String is recorded, and a C
  compiler is available (the library is compiled once and cached). A system with String copies or recorded
  Strings runs in the Python backend (``loop.fallback_reason`` says so): a ``fmi2GetString`` result is a pointer
  the FMU owns only until its next call, so the text must be copied at once, which ctypes' ``c_char_p`` does.
- ``python``: the program written out as straight-line Python -- every bound call, every copy and every status
  check, with the buffers and calls bound as closure variables -- instead of interpreting lists of tuples per
  step. The generated source is kept (``loop.source``); it
  contains only names and numeric literals made here (``repr`` of floats, indices), never text from the system
  or the user.

Both run the same operations in the same order with the same arithmetic, so their results are bit-identical
(tested). A status above warning raises :class:`CallFailed`.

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

from dataclasses import dataclass
from typing import Callable, Dict, List, Optional, Sequence, Tuple, Union

from .exchange import ComponentExchange, ExtrapolatedCopy
from .settings import TimeGrid


class CallFailed(Exception):
    """A bound call returned discard/error/fatal: which component, which call, which status, at which time."""

    def __init__(self, component: int, call: str, status: int, time_s: float) -> None:
        super().__init__(call)
        self.component, self.call, self.status, self.time_s = component, call, status, time_s


# ---------------------------------------------------------------------------------------------------- program
@dataclass(frozen=True)
class Call:
    """An FMI call: ``kind`` "step" (``bound(t, hk, 1)``) or "io" (``bound()``, a get or set). A status above
    warning fails the run at ``t`` (``at_end`` False) or ``t + hk``."""

    kind: str
    bound: Callable
    component: int
    what: str
    at_end: bool


@dataclass(frozen=True)
class CopyReal:
    dst: object
    di: int
    src: object
    si: int
    factor: float
    offset: float


@dataclass(frozen=True)
class CopyOther:
    """An Integer/Boolean/String copy, through ``mapping`` when the connection has one."""

    dst: object
    di: int
    src: object
    si: int
    mapping: Optional[dict]


@dataclass(frozen=True)
class Extrapolate:
    """``op.run()`` ("run": the step's estimate), ``op.run_end()`` ("end") or ``op.run_exact()`` ("exact")."""

    op: ExtrapolatedCopy
    mode: str


@dataclass(frozen=True)
class IfRecord:
    """``body`` runs on the last macro step before an output row, ``orelse`` on every other step."""

    body: Tuple
    orelse: Tuple = ()


Operation = Union[Call, CopyReal, CopyOther, Extrapolate, IfRecord]


def _copies(plan: ComponentExchange) -> List[Operation]:
    """The copies that fill a consumer's write buffers for its next step (extrapolated ones estimate)."""
    ops: List[Operation] = [CopyReal(*c) for c in plan.real_copies]
    ops += [CopyOther(*c) for c in plan.other_copies]
    ops += [Extrapolate(op, "run") for op in plan.extrapolated]
    return ops


def _exact_copies(plan: ComponentExchange) -> List[Operation]:
    """The copies with the sources' current values, extrapolated inputs too (for a late record read)."""
    ops: List[Operation] = [CopyReal(*c) for c in plan.real_copies]
    ops += [CopyOther(*c) for c in plan.other_copies]
    ops += [Extrapolate(op, "exact") for op in plan.extrapolated]
    return ops


def _io(calls: Sequence[Callable], ci: int, what: str, at_end: bool) -> List[Operation]:
    return [Call("io", call, ci, what, at_end) for call in calls]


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

    def depends(infos) -> bool:
        return any(info.depends_on is None or extrapolated_inputs & set(info.depends_on) for info in infos)

    coupling = [info for rs in plan.reads.values() for info in rs.infos[:rs.n_coupling]]
    recorded = [info for rs in plan.reads.values() if rs.get_late is None for info in rs.infos[rs.record_start:]]
    if depends(coupling):
        at_record_only = False
    elif depends(recorded):
        at_record_only = True
    else:
        return []  # no output read after doStep depends on an extrapolated input: nothing to fix
    fix = [Extrapolate(op, "end") for op in ops] + _io(plan.sets(), ci, "fmi2Set", True)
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
        body += _exact_copies(plan) + _io(plan.sets(), ci, "fmi2Set", True)
    body += _io(late, ci, "fmi2Get", True)
    return [IfRecord(tuple(body))]


def build_program(jacobi: bool, order: Sequence[int], plans: Sequence[ComponentExchange],
                  do_steps: Sequence[Callable]) -> List[Operation]:
    """The operations of one macro step.

    Jacobi, per step: every doStep(t_k, h) (system order); every get; every consumer's copies and set (the inputs
    for t_k+1). Gauss-Seidel, per step, component by component in ``order``: copies and set from the latest
    producer values, doStep, get. Components whose recorded outputs depend on stale inputs read them late (module
    doc), before the row is stored.
    """
    ops: List[Operation] = []
    if jacobi:
        ops += [Call("step", do_steps[ci], ci, "fmi2DoStep", False) for ci in range(len(plans))]
        for ci, plan in enumerate(plans):
            ops += _end_correction(plan, ci)
        for ci, plan in enumerate(plans):
            ops += _get(plan, ci)
        for ci, plan in enumerate(plans):
            if plan.extrapolated:  # the regular set holds estimates: read late after an exact set, then set those
                ops += _late(plan, ci, exact_set=True)
            if plan.sets():
                ops += _copies(plan) + _io(plan.sets(), ci, "fmi2Set", True)
            if not plan.extrapolated:
                ops += _late(plan, ci, exact_set=False)
    else:
        for ci in order:
            plan = plans[ci]
            if plan.sets():
                ops += _copies(plan) + _io(plan.sets(), ci, "fmi2Set", False)
            ops.append(Call("step", do_steps[ci], ci, "fmi2DoStep", False))
            ops += _end_correction(plan, ci) + _get(plan, ci)
        for ci in order:
            ops += _late(plans[ci], ci, exact_set=True)
    return ops


# ------------------------------------------------------------------------------------------ python backend
_PASS = object()  # an empty block's "pass"

class _Emitter:
    """Collects closure variables and source lines of the generated loop."""

    def __init__(self) -> None:
        self.ns: Dict[str, object] = {"CallFailed": CallFailed}
        self.lines: List[str] = []
        self._ids: Dict[int, str] = {}

    def name(self, obj: object, prefix: str) -> str:
        key = id(obj)
        if key not in self._ids:
            self._ids[key] = f"{prefix}{len(self._ids)}"
            self.ns[self._ids[key]] = obj
        return self._ids[key]

    def emit(self, indent: int, text: str) -> None:
        self.lines.append("    " * indent + text)

    def operations(self, indent: int, ops: Sequence[Operation]) -> None:
        for op in ops:
            if op is _PASS:
                self.emit(indent, "pass")
            elif isinstance(op, Call):
                args = "t, hk, 1" if op.kind == "step" else ""
                when = "t + hk" if op.at_end else "t"
                self.emit(indent, f"st = {self.name(op.bound, 'call')}({args})")
                self.emit(indent, f"if st > 1: raise CallFailed({op.component}, {op.what!r}, st, {when})")
            elif isinstance(op, CopyReal):
                expr = f"{self.name(op.src, 'buf')}[{int(op.si)}]"
                if op.factor != 1.0:
                    expr += f" * {float(op.factor)!r}"
                if op.offset != 0.0:
                    expr += f" + {float(op.offset)!r}"
                self.emit(indent, f"{self.name(op.dst, 'buf')}[{int(op.di)}] = {expr}")
            elif isinstance(op, CopyOther):
                value = f"{self.name(op.src, 'buf')}[{int(op.si)}]"
                if op.mapping is not None:
                    mapping = self.name(op.mapping, "mapping")
                    value = f"{mapping}.get({value}, {value})"
                self.emit(indent, f"{self.name(op.dst, 'buf')}[{int(op.di)}] = {value}")
            elif isinstance(op, Extrapolate):
                method = {"run": op.op.run, "end": op.op.run_end, "exact": op.op.run_exact}[op.mode]
                self.emit(indent, f"{self.name(method, 'extrap')}()")
            else:
                self.emit(indent, "if record:")
                self.operations(indent + 1, op.body or (_PASS,))
                if op.orelse:
                    self.emit(indent, "else:")
                    self.operations(indent + 1, op.orelse)

    def build(self, record_pairs: Sequence, string_stores: Sequence = ()) -> Callable:
        stores = [f"            {self.name(block, 'block')}[row - row_base] = {self.name(view, 'view')}"
                  for block, view in record_pairs]
        stores += [f"            {self.name(store, 'strings')}(row - row_base)" for store in string_stores]
        header = [
            "def make(" + ", ".join(self.ns) + "):",
            "    def loop(t0, h, n, h_last, stride, row_begin, row_end, row_base, state):",
            "        k = state[0]",
            "        for row in range(row_begin, row_end):",
            "            k_end = row * stride if row * stride < n else n",
            "            while k < k_end:",
            "                t = t0 + k * h",
            "                hk = h if k != n - 1 else h_last",
            "                k += 1",
            "                record = k == k_end",
        ]
        footer = stores + [
            "            state[0] = k",
            "            state[1] = row + 1",
            "    return loop",
        ]
        source = "\n".join(header + ["    " * 4 + line for line in self.lines] + footer) + "\n"
        scope: Dict[str, object] = {}
        exec(compile(source, "<cargo_cosim.master generated loop>", "exec"), scope)  # noqa: S102 -- see module doc
        loop = scope["make"](**self.ns)
        loop.source = source  # type: ignore[attr-defined]
        loop.backend = "python"  # type: ignore[attr-defined]
        return loop


def python_loop(program: Sequence[Operation], record_pairs: Sequence = (), string_stores: Sequence = ()) -> Callable:
    """The program as generated straight-line Python (module doc); ``string_stores``: callables ``store(row)``
    that keep the recorded String values of a row."""
    em = _Emitter()
    em.operations(0, program)
    if not em.lines:
        em.emit(0, "pass")
    return em.build(record_pairs, string_stores)


def compile_loop(jacobi: bool, order: Sequence[int], plans: Sequence[ComponentExchange],
                 do_steps: Sequence[Callable], record_pairs: Sequence = (), backend: str = "auto",
                 string_stores: Sequence = ()) -> Callable:
    """The loop ``loop(t0, h, n, h_last, stride, row_begin, row_end, row_base, state)`` for this plan.

    It computes the rows ``row_begin .. row_end - 1`` of the grid (row r ends on macro step ``min(r stride, n)``),
    continuing from macro step ``state[0]``. ``record`` (the last step before an output row) selects the
    operations that read the recorded variables; after it, ``block[row - row_base] = view`` for every (row
    buffer, numpy view of the recorded part of a read buffer) in ``record_pairs`` stores the row (and every
    string store is called with ``row - row_base``), and ``state`` becomes ``[k, row + 1]`` (macro steps done,
    next row), also when a call fails midway (:class:`CallFailed`). ``backend``: "auto" (native when possible,
    module doc), "native" (raise :class:`NativeUnavailable` with the reason if not possible) or "python". The
    loop says which it is in ``loop.backend`` and shows its program in ``loop.source``; an "auto" loop that could
    not be native says why in ``loop.fallback_reason``. ``string_stores`` keep recorded Strings (the Python
    backend only: text must be copied out of the FMU's buffers, which is Python's job here).
    """
    program = build_program(jacobi, order, plans, do_steps)
    reason = ""
    if backend != "python":
        from . import native  # noqa: PLC0415 - native imports loops (cycle)

        try:
            if string_stores:
                raise native.NativeUnavailable("recorded String variables (the C loop stores numbers only)")
            return native.native_loop(program, record_pairs)
        except native.NativeUnavailable as exc:
            if backend == "native":
                raise
            reason = str(exc)
    loop = python_loop(program, record_pairs, string_stores)
    loop.fallback_reason = reason  # type: ignore[attr-defined]
    return loop


def run_loop(loop: Callable, grid: TimeGrid, row_begin: int, row_end: int, row_base: int, state: List[int]) -> None:
    """Run a compiled loop over the rows ``row_begin .. row_end - 1`` of the grid (t_k = t_start + k h, the last
    step ending on t_stop)."""
    n = grid.n_steps
    loop(grid.start_time_s, grid.step_size_s, n, grid.stop_time_s - grid.time(n - 1), grid.stride, row_begin,
         row_end, row_base, state)
