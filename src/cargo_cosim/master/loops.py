"""The stepping loops (Jacobi, Gauss-Seidel): the program of :mod:`cargo_cosim.master.program`, run by one of
two backends.

- ``native`` (:mod:`cargo_cosim.master.native`): the C interpreter built at install time, which calls the FMUs'
  function pointers itself: no ctypes call and no Python per step. Used when every call declares its C form
  (:class:`~cargo_cosim.master.component.NativeCall`), every copy is between double/int buffers, no String is
  recorded, and the extension is there. A system with String copies or recorded Strings runs in the Python
  interpreter (``SteppingLoop.fallback_reason`` says so): a ``fmi2GetString`` result is a pointer the FMU owns
  only until its next call, so the text must be copied at once, which ctypes' ``c_char_p`` does.
- ``python``: :func:`python_loop`, a plain interpreter of the same operations, the readable reference of what a
  step does and the fallback (fakes, Python-only calls, no compiler at install time).

Both run the same operations in the same order with the same arithmetic, so their results are bit-identical
(tested). A status above warning raises :class:`~cargo_cosim.master.program.CallFailed`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, List, Sequence, Tuple

from .component import NativeCall, PythonCall, Status
from .exchange import ComponentExchange
from .native import NativeUnavailable, native_loop
from .program import (
    Call,
    CallFailed,
    CallKind,
    CopyOther,
    CopyReal,
    Extrapolate,
    ExtrapolateMode,
    Operation,
    build_program,
    listing,
)
from .settings import LoopBackend, TimeGrid

RowRunner = Callable[[float, float, int, float, int, int, int, int, List[int]], None]
"""``run(t0, h, n, h_last, stride, row_begin, row_end, row_base, state)``: see :func:`compile_loop`."""

RecordPair = Tuple[Any, Any]
"""(row block: array rows x columns, numpy view of the recorded part of a read buffer). The block is float64,
or int64 / uint64 for Int64 / UInt64 values (exact; their reads are Python calls, so only this interpreter fills
such a block)."""

StringStore = Callable[[int], None]
"""``store(row)`` keeps the recorded String values of a row (text copied out of the FMU's buffers)."""


@dataclass(frozen=True, eq=False)
class SteppingLoop:
    """A compiled stepping loop: which backend runs it, its program (and the program as text), why an ``auto``
    loop is not native (empty otherwise), and ``run`` (:data:`RowRunner`)."""

    backend: LoopBackend
    program: Tuple[Operation, ...]
    listing: str
    fallback_reason: str
    run: RowRunner


# ------------------------------------------------------------------------------------------ python backend
_WARNING = int(Status.WARNING)

# The interpreter's form of an operation: a tuple whose first item says what it is, the bound calls unwrapped to
# what they call (a NativeCall's ctypes partial, so a call costs what calling the FMI function from Python costs)
# and the extrapolation resolved to its bound method. An IfRecord is resolved when the program is lowered: the
# program is lowered twice, once for the steps that end on an output row (bodies) and once for the others (else
# parts), so a step runs one flat tuple of operations in program order.
_CALL_IO, _CALL_STEP, _COPY_REAL, _COPY, _COPY_MAPPED, _EXTRAPOLATE = range(6)
_Lowered = Tuple[Any, ...]


def _callable(bound: Callable[..., int]) -> Callable[..., int]:
    return bound.call if isinstance(bound, (NativeCall, PythonCall)) else bound


def _lower(program: Sequence[Operation], record: bool) -> List[_Lowered]:
    out: List[_Lowered] = []
    for op in program:
        if isinstance(op, Call):
            kind = _CALL_STEP if op.kind is CallKind.STEP else _CALL_IO
            out.append((kind, _callable(op.bound), op.component, op.what, op.at_end))
        elif isinstance(op, CopyReal):
            out.append((_COPY_REAL, op.dst, op.di, op.src, op.si, float(op.factor), float(op.offset),
                        op.factor != 1.0, op.offset != 0.0))
        elif isinstance(op, CopyOther):
            if op.mapping is None:
                out.append((_COPY, op.dst, op.di, op.src, op.si))
            else:
                out.append((_COPY_MAPPED, op.dst, op.di, op.src, op.si, dict(op.mapping)))
        elif isinstance(op, Extrapolate):
            method = {ExtrapolateMode.RUN: op.op.run, ExtrapolateMode.END: op.op.run_end,
                      ExtrapolateMode.EXACT: op.op.run_exact}[op.mode]
            out.append((_EXTRAPOLATE, method))
        else:  # IfRecord
            out += _lower(op.body if record else op.orelse, record)
    return out


def _step(ops: Tuple[_Lowered, ...], t: float, hk: float) -> None:
    """One macro step [t, t + hk] of a lowered program."""
    for op in ops:
        code = op[0]
        if code == _CALL_IO:
            status = op[1]()
            if status > _WARNING:
                raise CallFailed(op[2], op[3], status, t + hk if op[4] else t)
        elif code == _COPY_REAL:
            _, dst, di, src, si, factor, offset, scale, shift = op
            value = src[si]
            if scale:
                value = value * factor
            if shift:
                value = value + offset
            dst[di] = value
        elif code == _EXTRAPOLATE:
            op[1]()
        elif code == _CALL_STEP:
            status = op[1](t, hk, 1)
            if status > _WARNING:
                raise CallFailed(op[2], op[3], status, t)
        elif code == _COPY:
            op[1][op[2]] = op[3][op[4]]
        else:  # _COPY_MAPPED
            value = op[3][op[4]]
            op[1][op[2]] = op[5].get(value, value)


def python_loop(program: Sequence[Operation], record_pairs: Sequence[RecordPair] = (),
                string_stores: Sequence[StringStore] = ()) -> RowRunner:
    """The program run by the Python interpreter (:data:`RowRunner`, semantics as :func:`compile_loop`'s)."""
    at_rows, between_rows = tuple(_lower(program, True)), tuple(_lower(program, False))
    pairs = tuple(record_pairs)
    stores = tuple(string_stores)

    def run(t0: float, h: float, n: int, h_last: float, stride: int, row_begin: int, row_end: int, row_base: int,
            state: List[int]) -> None:
        k = state[0]
        try:
            for row in range(row_begin, row_end):
                k_end = row * stride if row * stride < n else n
                while k < k_end:
                    t = t0 + k * h
                    hk = h if k != n - 1 else h_last
                    k += 1
                    _step(at_rows if k == k_end else between_rows, t, hk)
                for block, view in pairs:
                    block[row - row_base] = view
                for store in stores:
                    store(row - row_base)
                state[1] = row + 1
        finally:
            state[0] = k

    return run


def compile_loop(jacobi: bool, order: Sequence[int], plans: Sequence[ComponentExchange],
                 do_steps: Sequence[Callable[[float, float, int], int]], record_pairs: Sequence[RecordPair] = (),
                 backend: LoopBackend = LoopBackend.AUTO,
                 string_stores: Sequence[StringStore] = ()) -> SteppingLoop:
    """The stepping loop for this plan; its ``run(t0, h, n, h_last, stride, row_begin, row_end, row_base,
    state)`` computes the rows ``row_begin .. row_end - 1`` of the grid.

    Row r ends on macro step ``min(r stride, n)``; the loop continues from macro step ``state[0]``. ``record``
    (the last step before an output row) selects the operations that read the recorded variables; after it,
    ``block[row - row_base] = view`` for every (row buffer, numpy view of the recorded part of a read buffer) in
    ``record_pairs`` stores the row (and every string store is called with ``row - row_base``), and ``state``
    becomes ``[k, row + 1]`` (macro steps done, next row); after a failing call (:class:`CallFailed`) ``state[1]``
    is the row that failed. ``backend``: AUTO (native when possible, module doc), NATIVE (raise
    :class:`~cargo_cosim.master.native.NativeUnavailable` with the reason if not possible) or PYTHON.
    ``string_stores`` keep recorded Strings (the Python interpreter only: text must be copied out of the FMU's
    buffers, which is Python's job here).
    """
    program = build_program(jacobi, order, plans, do_steps)
    text = "\n".join(listing(program)) + "\n"
    reason = ""
    if backend is not LoopBackend.PYTHON:
        try:
            if string_stores:
                raise NativeUnavailable("recorded String variables (the C loop stores numbers only)")
            native = native_loop(program, record_pairs)
            return SteppingLoop(LoopBackend.NATIVE, program, native.listing, "", native.run)
        except NativeUnavailable as exc:
            if backend is LoopBackend.NATIVE:
                raise
            reason = str(exc)
    return SteppingLoop(LoopBackend.PYTHON, program, text, reason,
                        python_loop(program, record_pairs, string_stores))


def run_loop(loop: SteppingLoop, grid: TimeGrid, row_begin: int, row_end: int, row_base: int,
             state: List[int]) -> None:
    """Run a compiled loop over the rows ``row_begin .. row_end - 1`` of the grid (t_k = t_start + k h, the last
    step ending on t_stop)."""
    n = grid.n_steps
    loop.run(grid.start_time_s, grid.step_size_s, n, grid.stop_time_s - grid.time(n - 1), grid.stride, row_begin,
             row_end, row_base, state)
