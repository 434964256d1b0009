"""Type stub of the native stepping loop (``native/step_loop_module.c``; layout and codes in ``step_loop.h``)."""

from typing import Optional, Sequence, Tuple

SOURCES_DIGEST: str
STEP3_OUT_LAYOUT: Tuple[int, int, int, int, int]

CC_OK: int
CC_WARNING: int
CC_DISCARD: int
CC_ERROR: int
CC_FATAL: int
CC_PENDING: int

OP_STEP: int
OP_GETSET: int
OP_COPY_REAL: int
OP_COPY_INT: int
OP_EXTRAP_RUN: int
OP_EXTRAP_END: int
OP_EXTRAP_EXACT: int
OP_IF_RECORD: int
OP_JUMP: int
OP_COPY_MAPPED: int
OP_STEP3: int
OP_GETSET3: int

OP_FLAG_AT_END: int
OP_FLAG_MULTIPLY: int
OP_FLAG_ADD: int
OP_FLAG_BOOL_GET: int
OP_FLAG_BOOL_SET: int

class Program:
    def __init__(self, n_ops: int, n_extraps: int, n_stores: int) -> None: ...
    def set_op(self, index: int, code: int, flags: int, n: int, jump: int, fn: Optional[int], inst: Optional[int],
               vr: Optional[int], dst: Optional[int], src: Optional[int], factor: float, offset: float) -> None: ...
    def set_extrap(self, index: int, dst: int, src: int, factor: float, offset: float, forward: bool,
                   quadratic: bool, start: bool, history: Sequence[float]) -> None: ...
    def history(self, index: int) -> Tuple[float, ...]: ...
    def set_store(self, index: int, block: int, view: int, n_cols: int, is_int: bool) -> None: ...
    def run_rows(self, t0: float, h: float, n: int, h_last: float, stride: int, row_begin: int, row_end: int,
                 row_base: int, k: int, rows_done: int) -> Tuple[int, int, int, int, int, float]: ...
