"""The native backend of the stepping loop: the program of :mod:`cargo_cosim.master.loops` run by a small C
interpreter (``native/step_loop.c``) that calls the FMUs' FMI functions directly.

The library is compiled on first use with ``$CC`` (default ``cc``; ``-O2 -ffp-contract=off``: no fused
multiply-add, so the arithmetic is that of the Python backend bit for bit) into
``<cache>/native/<sha256 of source and flags>/`` (the cache of :mod:`cargo_cosim.cache`; atomic
rename, so concurrent runs are safe) and loaded with ``ctypes.PyDLL``: the loop holds the GIL, so the
``PyGILState_Ensure`` that a Python-implemented FMU (pythonfmu) does in every FMI function is cheap; C FMUs do not
care. Other Python threads wait for the end of a call (the engine asks for at most a block of rows per call).

:class:`NativeUnavailable` (with the reason) when the program cannot run natively: a call that is not a raw FMI
function pointer (``.native`` on the bound call, see :mod:`cargo_cosim.master.fmu2`), a String copy (the C loop
would pass on a pointer the FMU owns only until its next call), a record block that is not contiguous float64, no C
compiler, or ``CARGO_COSIM_NATIVE_LOOP=0``.
"""

from __future__ import annotations

import ctypes
import functools
import hashlib
import os
import subprocess
import tempfile
from pathlib import Path
from typing import Callable, Dict, List, Optional, Sequence

import numpy as np

from .. import cache
from .loops import Call, CallFailed, CopyOther, CopyReal, Extrapolate, IfRecord, Operation

SOURCE = Path(__file__).resolve().parent / "native" / "step_loop.c"
_FLAGS = ("-O2", "-shared", "-fPIC", "-ffp-contract=off", "-fno-fast-math")

OP_STEP, OP_GETSET, OP_COPY_REAL, OP_COPY_INT, OP_EXTRAP_RUN, OP_EXTRAP_END, OP_EXTRAP_EXACT, OP_IF_RECORD, \
    OP_JUMP, OP_COPY_MAPPED, OP_STEP3, OP_GETSET3 = range(1, 13)
_GETSET3_MODE_FLAGS = {0: 0, 1: 2, 2: 4}  # fmu3 native3 mode (0 direct, 1 bool get, 2 bool set) -> C flags
_EXTRAP_CODES = {"run": OP_EXTRAP_RUN, "end": OP_EXTRAP_END, "exact": OP_EXTRAP_EXACT}


class NativeUnavailable(Exception):
    """The program cannot run in the native backend (the message says why); the Python backend can."""


class _Op(ctypes.Structure):
    _fields_ = [("code", ctypes.c_int32), ("flags", ctypes.c_int32), ("n", ctypes.c_int64), ("jump", ctypes.c_int64),
                ("fn", ctypes.c_void_p), ("inst", ctypes.c_void_p), ("vr", ctypes.c_void_p),
                ("dst", ctypes.c_void_p), ("src", ctypes.c_void_p), ("factor", ctypes.c_double),
                ("offset", ctypes.c_double)]


class _Extrap(ctypes.Structure):
    _fields_ = [("dst", ctypes.c_void_p), ("src", ctypes.c_void_p), ("factor", ctypes.c_double),
                ("offset", ctypes.c_double), ("forward", ctypes.c_int32), ("quadratic", ctypes.c_int32),
                ("start", ctypes.c_int32), ("n_hist", ctypes.c_int32), ("hist", ctypes.c_double * 3)]


class _Store(ctypes.Structure):
    _fields_ = [("block", ctypes.c_void_p), ("view", ctypes.c_void_p), ("n_cols", ctypes.c_int64),
                ("is_int", ctypes.c_int64)]


class _Failure(ctypes.Structure):
    _fields_ = [("op", ctypes.c_int64), ("status", ctypes.c_int64), ("time_s", ctypes.c_double),
                ("k", ctypes.c_int64)]


@functools.lru_cache(maxsize=1)
def _library():
    """The compiled interpreter (``ctypes.PyDLL``), or the reason why there is none (str)."""
    if os.environ.get("CARGO_COSIM_NATIVE_LOOP", "1") == "0":
        return "switched off by CARGO_COSIM_NATIVE_LOOP=0"
    cc = os.environ.get("CC", "cc")
    source = SOURCE.read_bytes()
    digest = hashlib.sha256(source + "\0".join((cc,) + _FLAGS).encode()).hexdigest()[:32]
    try:
        folder = cache.use("native", digest)  # (held until exit: not evicted while loaded)
    except OSError as exc:
        return f"cannot use the cache folder {cache.cache_root()}: {exc}"
    library = folder / "libcargo_cosim_step_loop.so"
    if not library.is_file():
        try:
            folder.mkdir(parents=True, exist_ok=True)
            fd, staging = tempfile.mkstemp(prefix=".build-", suffix=".so", dir=folder)
            os.close(fd)
            done = subprocess.run([cc, *_FLAGS, "-o", staging, str(SOURCE)], capture_output=True, text=True,
                                  timeout=120)
        except (OSError, subprocess.SubprocessError) as exc:
            return f"cannot compile {SOURCE.name} with {cc!r}: {exc}"
        if done.returncode != 0:
            os.unlink(staging)
            return f"compiling {SOURCE.name} with {cc!r} failed: {done.stderr.strip()[-500:]}"
        os.replace(staging, library)
    # PyDLL: the loop runs holding the GIL, so a Python-implemented FMU's PyGILState_Ensure/Release in every FMI
    # call is a counter update instead of a lock handoff (measured: ~12 % of the loop on the cargo system)
    lib = ctypes.PyDLL(str(library))
    fn = lib.cc_run_rows
    fn.restype = ctypes.c_int
    fn.argtypes = [ctypes.POINTER(_Op), ctypes.c_int64, ctypes.POINTER(_Extrap), ctypes.POINTER(_Store),
                   ctypes.c_int64, ctypes.c_double, ctypes.c_double, ctypes.c_int64, ctypes.c_double,
                   ctypes.c_int64, ctypes.c_int64, ctypes.c_int64, ctypes.c_int64, ctypes.POINTER(ctypes.c_int64),
                   ctypes.POINTER(ctypes.c_int64), ctypes.POINTER(_Failure)]
    fn = lib.cc_csv_interleave
    fn.restype = ctypes.c_int64
    fn.argtypes = [ctypes.POINTER(ctypes.c_char_p), ctypes.POINTER(ctypes.c_int64), ctypes.POINTER(ctypes.c_int64),
                   ctypes.c_int64, ctypes.c_int64, ctypes.c_void_p]
    return lib


def csv_interleave() -> Optional[Callable[..., int]]:
    """The C function that interleaves column texts into CSV rows (``native/step_loop.c``), or None."""
    lib = _library()
    return None if isinstance(lib, str) else lib.cc_csv_interleave


def available() -> str:
    """"" when the native backend can be used, else the reason."""
    lib = _library()
    return lib if isinstance(lib, str) else ""


def _element(buffer, index: int, ctype) -> int:
    if not isinstance(buffer, ctypes.Array) or buffer._type_ is not ctype:
        kind = getattr(getattr(buffer, "_type_", None), "__name__", type(buffer).__name__)
        raise NativeUnavailable(f"a copy between {kind} buffers (the C loop copies doubles and ints, not Strings)")
    return ctypes.addressof(buffer) + int(index) * ctypes.sizeof(ctype)


class _Encoder:
    """Flattens the program into the C operation array (blocks become jumps)."""

    def __init__(self) -> None:
        self.ops: List[_Op] = []
        self.calls: Dict[int, Call] = {}  # op index -> the call (for the failure message)
        self.extraps: List = []  # ExtrapolatedCopy objects, index = state index
        self._extrap_index: Dict[int, int] = {}
        self.listing: List[str] = []
        self.tables: List = []  # the value-mapping tables the operations point into

    def add(self, op: _Op, text: str, depth: int) -> int:
        self.ops.append(op)
        self.listing.append(f"{len(self.ops) - 1:4d}  {'  ' * depth}{text}")
        return len(self.ops) - 1

    def encode(self, program: Sequence[Operation], depth: int = 0) -> None:
        for item in program:
            if isinstance(item, Call) and hasattr(item.bound, "native3"):  # FMI 3.0 (cargo_cosim.master.fmu3)
                if item.kind == "step":
                    fn, inst, out = item.bound.native3
                    index = self.add(_Op(OP_STEP3, 0, 0, 0, fn, inst, None, out),
                                     f"fmi3DoStep  component {item.component}", depth)
                else:
                    fn, inst, vr, n, buf, scratch, mode = item.bound.native3
                    flags = (1 if item.at_end else 0) | _GETSET3_MODE_FLAGS[mode]
                    index = self.add(_Op(OP_GETSET3, flags, n, 0, fn, inst, vr, buf, scratch or None),
                                     f"{item.what} (FMI 3.0)  component {item.component}, {n} values", depth)
                self.calls[index] = item
            elif isinstance(item, Call):
                native = getattr(item.bound, "native", None)
                if native is None:
                    raise NativeUnavailable(getattr(item.bound, "no_native", None)
                                            or f"component {item.component}: {item.what} is not a raw FMI call")
                if item.kind == "step":
                    fn, inst = native
                    index = self.add(_Op(OP_STEP, 0, 0, 0, fn, inst), f"fmi2DoStep  component {item.component}",
                                     depth)
                else:
                    fn, inst, vr, n, buf = native
                    index = self.add(_Op(OP_GETSET, 1 if item.at_end else 0, n, 0, fn, inst, vr, buf),
                                     f"{item.what}  component {item.component}, {n} values", depth)
                self.calls[index] = item
            elif isinstance(item, CopyReal):
                flags = (1 if item.factor != 1.0 else 0) | (2 if item.offset != 0.0 else 0)
                self.add(_Op(OP_COPY_REAL, flags, 0, 0, None, None, None,
                             _element(item.dst, item.di, ctypes.c_double), _element(item.src, item.si, ctypes.c_double),
                             float(item.factor), float(item.offset)),
                         f"copy real  [{item.di}] = [{item.si}] * {item.factor!r} + {item.offset!r}", depth)
            elif isinstance(item, CopyOther):
                dst, src = _element(item.dst, item.di, ctypes.c_int), _element(item.src, item.si, ctypes.c_int)
                if item.mapping is None:
                    self.add(_Op(OP_COPY_INT, 0, 0, 0, None, None, None, dst, src),
                             f"copy int  [{item.di}] = [{item.si}]", depth)
                    continue
                pairs = [int(x) for key, value in item.mapping.items() for x in (key, value)]
                table = (ctypes.c_int * max(1, len(pairs)))(*pairs)
                self.tables.append(table)
                self.add(_Op(OP_COPY_MAPPED, 0, len(item.mapping), 0, None, None, ctypes.addressof(table), dst, src),
                         f"copy int  [{item.di}] = mapping {item.mapping!r} of [{item.si}]", depth)
            elif isinstance(item, Extrapolate):
                state = self._extrap_index.get(id(item.op))
                if state is None:
                    _element(item.op.dst, item.op.di, ctypes.c_double)
                    _element(item.op.src, item.op.si, ctypes.c_double)
                    state = self._extrap_index[id(item.op)] = len(self.extraps)
                    self.extraps.append(item.op)
                self.add(_Op(_EXTRAP_CODES[item.mode], 0, 0, state), f"extrapolate {item.mode}  {item.op.target}",
                         depth)
            elif isinstance(item, IfRecord):
                branch = self.add(_Op(OP_IF_RECORD), "if output point:", depth)
                self.encode(item.body, depth + 1)
                if item.orelse:
                    skip = self.add(_Op(OP_JUMP), "else:", depth)
                    self.ops[branch].jump = len(self.ops)
                    self.encode(item.orelse, depth + 1)
                    self.ops[skip].jump = len(self.ops)
                else:
                    self.ops[branch].jump = len(self.ops)
            else:  # pragma: no cover - build_program makes only the types above
                raise NativeUnavailable(f"unknown operation {item!r}")


def _extrap_states(extraps: Sequence) -> ctypes.Array:
    states = (_Extrap * max(1, len(extraps)))()
    for state, op in zip(states, extraps):
        state.dst = _element(op.dst, op.di, ctypes.c_double)
        state.src = _element(op.src, op.si, ctypes.c_double)
        state.factor, state.offset = float(op.factor), float(op.offset)
        state.forward, state.quadratic, state.start = int(op.forward), int(op.quadratic), int(op.start)
        history = list(op.history)[-3:]
        state.n_hist = len(history)
        for i, value in enumerate(history):
            state.hist[i] = float(value)
    return states


def _stores(record_pairs: Sequence) -> ctypes.Array:
    stores = (_Store * max(1, len(record_pairs)))()
    for store, (block, view) in zip(stores, record_pairs):
        if not (isinstance(block, np.ndarray) and block.dtype == np.float64 and block.flags.c_contiguous
                and block.ndim == 2 and isinstance(view, np.ndarray) and view.flags.c_contiguous
                and view.dtype in (np.float64, np.intc) and view.size == block.shape[1]):
            raise NativeUnavailable("a record block that is not a contiguous float64 array")
        store.block, store.view = block.ctypes.data, view.ctypes.data
        store.n_cols, store.is_int = block.shape[1], int(view.dtype == np.intc)
    return stores


def native_loop(program: Sequence[Operation], record_pairs: Sequence = ()) -> Callable:
    """The program as a loop with the signature of :func:`cargo_cosim.master.loops.python_loop`'s, run in C."""
    lib = _library()
    if isinstance(lib, str):
        raise NativeUnavailable(lib)
    encoder = _Encoder()
    encoder.encode(program)
    ops = (_Op * max(1, len(encoder.ops)))(*encoder.ops)
    n_ops = len(encoder.ops)
    stores = _stores(record_pairs)
    n_stores = len(record_pairs)
    run_rows = lib.cc_run_rows
    keepalive = (program, record_pairs, encoder.tables)

    def loop(t0, h, n, h_last, stride, row_begin, row_end, row_base, state):
        extraps = _extrap_states(encoder.extraps)  # from the histories the engine primed / the last call left
        k, done, failure = ctypes.c_int64(state[0]), ctypes.c_int64(state[1]), _Failure()
        try:
            rc = run_rows(ops, n_ops, extraps, stores, n_stores, t0, h, n, h_last, stride, row_begin, row_end,
                          row_base, ctypes.byref(k), ctypes.byref(done), ctypes.byref(failure))
            state[0], state[1] = k.value, done.value
            if rc:
                call = encoder.calls.get(failure.op)
                if call is None:
                    raise RuntimeError(f"native loop: bad operation {failure.op} (internal error)")
                raise CallFailed(call.component, call.what, int(failure.status), failure.time_s)
        finally:
            for state_, op in zip(extraps, encoder.extraps):  # hand the histories back (as the Python backend)
                op.history = [state_.hist[i] for i in range(state_.n_hist)]

    loop.keepalive = keepalive  # type: ignore[attr-defined]  # the buffers the C operations point into
    loop.source = "native program:\n" + "\n".join(encoder.listing) + "\n"  # type: ignore[attr-defined]
    loop.backend = "native"  # type: ignore[attr-defined]
    return loop
