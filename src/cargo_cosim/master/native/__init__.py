"""The native backend of the stepping loop: a program of :mod:`cargo_cosim.master.program` run by the C
interpreter of ``native/step_loop.c``, which calls the FMUs' FMI functions directly.

The interpreter is the extension module ``cargo_cosim.master.native._step_loop`` beside this file, built by
``pip install`` from ``step_loop.c``, ``step_loop_module.c`` and the header that defines its data layout once,
``step_loop.h`` (setup.py: ``-ffp-contract=off``, no fused multiply-add, so the arithmetic is that of the
Python interpreter bit for bit). Python fills the C arrays through the module's ``Program`` with plain numbers and
addresses (:class:`_Encoder`); the codes (operations, flags, statuses) are the module's constants. The module runs
the loop holding the GIL, so the ``PyGILState_Ensure`` that a Python-implemented FMU (pythonfmu) does in every FMI
function is cheap; C FMUs do not care. Other Python threads wait for the end of a call (the engine asks for at
most a block of rows per call).

:class:`NativeUnavailable` (with the reason) when the program cannot run natively: a call that does not declare
its C form (a :class:`~cargo_cosim.master.component.NativeCall`), a String copy (the C loop would pass on a
pointer the FMU owns only until its next call), a record block that is not contiguous float64, the extension not
built (no C compiler when the package was installed) or built from other sources than the installed ones, or
the environment override ``CARGO_COSIM_NATIVE_LOOP=0`` (:func:`available`).
"""

from __future__ import annotations

import ctypes
import functools
import hashlib
import os
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple

import numpy as np

from ..component import (
    Fmi2DoStepAddress,
    Fmi2GetSetAddress,
    Fmi3Conversion,
    Fmi3DoStepAddress,
    Fmi3GetSetAddress,
    NativeCall,
    PythonCall,
)
from ..exchange import ExtrapolatedCopy
from ..program import Call, CallFailed, CallKind, CopyOther, CopyReal, Extrapolate, ExtrapolateMode, Operation

SOURCES = tuple(Path(__file__).resolve().parent / name for name in ("step_loop.h", "step_loop.c", "step_loop_module.c"))

_BUILT: Optional[ModuleType] = None  # the extension; None when it was not built (the reason in _NOT_BUILT)
_NOT_BUILT = ""
try:
    from . import _step_loop as _built
except ImportError as _exc:  # optional at install time (setup.py): the Python interpreter runs instead
    _NOT_BUILT = (f"the native stepping loop was not built when cargo-cosim was installed (no C compiler then? "
                  f"install one and run pip install again): {_exc}")
else:
    _BUILT = _built


class NativeUnavailable(Exception):
    """The program cannot run in the native backend (the message says why); the Python interpreter can."""


def sources_digest() -> str:
    """SHA-256 of the native loop's sources as installed (the extension is compiled with it, setup.py)."""
    digest = hashlib.sha256()
    for path in SOURCES:
        digest.update(path.read_bytes())
    return digest.hexdigest()


@functools.lru_cache(maxsize=1)
def _extension() -> Tuple[Optional[ModuleType], str]:
    """The extension module, or None and the reason why it cannot be used."""
    # the environment override (read here only): every loop of the process in Python, as
    # SimulationSettings(loop=LoopBackend.PYTHON) does for one run
    if os.environ.get("CARGO_COSIM_NATIVE_LOOP", "1") == "0":
        return None, "switched off by CARGO_COSIM_NATIVE_LOOP=0"
    lib = _BUILT
    if lib is None:
        return None, _NOT_BUILT
    try:
        current = sources_digest()
    except OSError as exc:  # pragma: no cover - the sources are package data
        return None, f"cannot read the native loop's sources: {exc}"
    if lib.SOURCES_DIGEST != current:
        return None, (f"{lib.__file__} was built from other sources than {SOURCES[0].parent}: run pip install "
                      "again (an editable install builds the extension once, at install time)")
    return lib, ""


def available() -> str:
    """"" when the native backend can be used, else the reason."""
    return _extension()[1]


@functools.lru_cache(maxsize=1)
def csv_interleave() -> Optional[Callable[..., int]]:
    """``cc_csv_interleave`` of the extension (step_loop.h) as a ctypes function, or None without the extension."""
    module, _ = _extension()
    if module is None or module.__file__ is None:
        return None
    fn = ctypes.CDLL(module.__file__).cc_csv_interleave
    fn.restype = ctypes.c_int64
    fn.argtypes = [ctypes.POINTER(ctypes.c_char_p), ctypes.POINTER(ctypes.c_int64), ctypes.POINTER(ctypes.c_int64),
                   ctypes.c_int64, ctypes.c_int64, ctypes.c_void_p]
    return fn


def _element(buffer: Any, index: int, ctype: Any) -> int:
    """The address of ``buffer[index]``; NativeUnavailable unless ``buffer`` is a ctypes array of ``ctype``."""
    if not isinstance(buffer, ctypes.Array) or buffer._type_ is not ctype:
        kind = getattr(getattr(buffer, "_type_", None), "__name__", type(buffer).__name__)
        raise NativeUnavailable(f"a copy between {kind} buffers (the C loop copies doubles and ints, not Strings)")
    return ctypes.addressof(buffer) + int(index) * ctypes.sizeof(ctype)


@dataclass(frozen=True)
class _OpFields:
    """One ``Op`` of step_loop.h, as the arguments of ``Program.set_op``."""

    code: int
    flags: int = 0
    n: int = 0
    jump: int = 0
    fn: Optional[int] = None
    inst: Optional[int] = None
    vr: Optional[int] = None
    dst: Optional[int] = None
    src: Optional[int] = None
    factor: float = 0.0
    offset: float = 0.0


class _Encoder:
    """Flattens the program into the C operation array (blocks become jumps)."""

    def __init__(self, lib: ModuleType) -> None:
        self.lib = lib
        self.ops: List[_OpFields] = []
        self.calls: Dict[int, Call] = {}  # op index -> the call (for the failure)
        self.extraps: List[ExtrapolatedCopy] = []  # index = state index
        self._extrap_index: Dict[int, int] = {}
        self.listing: List[str] = []
        self.tables: List[Any] = []  # the value-mapping tables the operations point into
        self._extrap_codes = {ExtrapolateMode.RUN: lib.OP_EXTRAP_RUN, ExtrapolateMode.END: lib.OP_EXTRAP_END,
                              ExtrapolateMode.EXACT: lib.OP_EXTRAP_EXACT}

    def add(self, op: _OpFields, text: str, depth: int) -> int:
        self.ops.append(op)
        self.listing.append(f"{len(self.ops) - 1:4d}  {'  ' * depth}{text}")
        return len(self.ops) - 1

    def jump_here(self, index: int) -> None:
        """Point operation ``index`` (an if-record or a jump) at the next operation to be added."""
        old = self.ops[index]
        self.ops[index] = _OpFields(old.code, jump=len(self.ops))

    def call(self, item: Call, depth: int) -> None:
        lib, bound = self.lib, item.bound
        if not isinstance(bound, NativeCall):
            reason = bound.reason if isinstance(bound, PythonCall) else (
                f"component {item.component}: {item.what} is not a raw FMI call")
            raise NativeUnavailable(reason)
        native = bound.native
        at_end = lib.OP_FLAG_AT_END if item.at_end else 0
        if isinstance(native, Fmi2DoStepAddress) and item.kind is CallKind.STEP:
            op = _OpFields(lib.OP_STEP, fn=native.function, inst=native.instance)
            text = f"fmi2DoStep  component {item.component}"
        elif isinstance(native, Fmi2GetSetAddress) and item.kind is CallKind.IO:
            op = _OpFields(lib.OP_GETSET, at_end, native.n, fn=native.function, inst=native.instance,
                           vr=native.value_references, dst=native.buffer)
            text = f"{item.what}  component {item.component}, {native.n} values"
        elif isinstance(native, Fmi3DoStepAddress) and item.kind is CallKind.STEP:
            op = _OpFields(lib.OP_STEP3, fn=native.function, inst=native.instance, dst=native.outputs)
            text = f"fmi3DoStep  component {item.component}"
        elif isinstance(native, Fmi3GetSetAddress) and item.kind is CallKind.IO:
            conversion = {Fmi3Conversion.DIRECT: 0, Fmi3Conversion.BOOL_GET: lib.OP_FLAG_BOOL_GET,
                          Fmi3Conversion.BOOL_SET: lib.OP_FLAG_BOOL_SET}[native.conversion]
            op = _OpFields(lib.OP_GETSET3, at_end | conversion, native.n, fn=native.function,
                           inst=native.instance, vr=native.value_references, dst=native.buffer,
                           src=native.scratch or None)
            text = f"{item.what} (FMI 3.0)  component {item.component}, {native.n} values"
        else:
            raise NativeUnavailable(f"component {item.component}: {item.what} declares a native form "
                                    f"({type(native).__name__}) that does not fit a {item.kind.value} call")
        self.calls[self.add(op, text, depth)] = item

    def encode(self, program: Sequence[Operation], depth: int = 0) -> None:
        lib = self.lib
        for item in program:
            if isinstance(item, Call):
                self.call(item, depth)
            elif isinstance(item, CopyReal):
                flags = (lib.OP_FLAG_MULTIPLY if item.factor != 1.0 else 0) | (
                    lib.OP_FLAG_ADD if item.offset != 0.0 else 0)
                self.add(_OpFields(lib.OP_COPY_REAL, flags, dst=_element(item.dst, item.di, ctypes.c_double),
                                   src=_element(item.src, item.si, ctypes.c_double), factor=float(item.factor),
                                   offset=float(item.offset)),
                         f"copy real  [{item.di}] = [{item.si}] * {item.factor!r} + {item.offset!r}", depth)
            elif isinstance(item, CopyOther):
                dst, src = _element(item.dst, item.di, ctypes.c_int), _element(item.src, item.si, ctypes.c_int)
                if item.mapping is None:
                    self.add(_OpFields(lib.OP_COPY_INT, dst=dst, src=src), f"copy int  [{item.di}] = [{item.si}]",
                             depth)
                    continue
                pairs = [int(x) for key, value in item.mapping.items() for x in (key, value)]
                table = (ctypes.c_int * max(1, len(pairs)))(*pairs)
                self.tables.append(table)
                self.add(_OpFields(lib.OP_COPY_MAPPED, n=len(item.mapping), vr=ctypes.addressof(table), dst=dst,
                                   src=src),
                         f"copy int  [{item.di}] = mapping {dict(item.mapping)!r} of [{item.si}]", depth)
            elif isinstance(item, Extrapolate):
                state = self._extrap_index.get(id(item.op))
                if state is None:
                    _element(item.op.dst, item.op.di, ctypes.c_double)
                    _element(item.op.src, item.op.si, ctypes.c_double)
                    state = self._extrap_index[id(item.op)] = len(self.extraps)
                    self.extraps.append(item.op)
                self.add(_OpFields(self._extrap_codes[item.mode], jump=state),
                         f"extrapolate {item.mode.value}  {item.op.target}", depth)
            else:
                branch = self.add(_OpFields(lib.OP_IF_RECORD), "if output point:", depth)
                self.encode(item.body, depth + 1)
                if item.orelse:
                    skip = self.add(_OpFields(lib.OP_JUMP), "else:", depth)
                    self.jump_here(branch)
                    self.encode(item.orelse, depth + 1)
                    self.jump_here(skip)
                else:
                    self.jump_here(branch)


def _check_store(block: Any, view: Any) -> None:
    if not (isinstance(block, np.ndarray) and block.dtype == np.float64 and block.flags.c_contiguous
            and block.ndim == 2 and isinstance(view, np.ndarray) and view.flags.c_contiguous
            and view.dtype in (np.float64, np.intc) and view.size == block.shape[1]):
        raise NativeUnavailable("a record block that is not a contiguous float64 array")


@dataclass(frozen=True, eq=False)
class NativeLoop:
    """A program encoded for the C interpreter: ``run`` (the signature of
    :func:`cargo_cosim.master.loops.python_loop`'s loops), the encoded operations as text (``listing``), and the
    objects the C operations point into (``keepalive``)."""

    run: Callable[[float, float, int, float, int, int, int, int, List[int]], None]
    listing: str
    keepalive: Tuple[object, ...]


def native_loop(program: Sequence[Operation], record_pairs: Sequence[Tuple[Any, Any]] = ()) -> NativeLoop:
    """The program as a loop run in C (NativeUnavailable with the reason when it cannot be)."""
    lib, reason = _extension()
    if lib is None:
        raise NativeUnavailable(reason)
    encoder = _Encoder(lib)
    encoder.encode(program)
    for block, view in record_pairs:
        _check_store(block, view)
    extraps = tuple(encoder.extraps)
    compiled = lib.Program(len(encoder.ops), len(extraps), len(record_pairs))
    for index, op in enumerate(encoder.ops):
        compiled.set_op(index, op.code, op.flags, op.n, op.jump, op.fn, op.inst, op.vr, op.dst, op.src, op.factor,
                        op.offset)
    for index, (block, view) in enumerate(record_pairs):
        compiled.set_store(index, block.ctypes.data, view.ctypes.data, block.shape[1], view.dtype == np.intc)
    calls = dict(encoder.calls)

    def run(t0: float, h: float, n: int, h_last: float, stride: int, row_begin: int, row_end: int, row_base: int,
            state: List[int]) -> None:
        for index, op in enumerate(extraps):  # from the histories the engine primed / the last call left
            compiled.set_extrap(index, _element(op.dst, op.di, ctypes.c_double),
                                _element(op.src, op.si, ctypes.c_double), float(op.factor), float(op.offset),
                                bool(op.forward), bool(op.quadratic), bool(op.start),
                                [float(v) for v in op.history[-3:]])
        try:
            rc, state[0], state[1], failed_op, status, time_s = compiled.run_rows(
                t0, h, n, h_last, stride, row_begin, row_end, row_base, state[0], state[1])
            if rc:
                call = calls.get(failed_op)
                if call is None:  # pragma: no cover - every failing code is a call
                    raise RuntimeError(f"native loop: bad operation {failed_op} (internal error)")
                raise CallFailed(call.component, call.what, status, time_s)
        finally:
            for index, op in enumerate(extraps):  # hand the histories back (as the Python interpreter keeps them)
                op.history = list(compiled.history(index))

    text = "native program:\n" + "\n".join(encoder.listing) + "\n"
    keepalive = (tuple(program), tuple(record_pairs), tuple(encoder.tables), compiled)
    return NativeLoop(run, text, keepalive)
