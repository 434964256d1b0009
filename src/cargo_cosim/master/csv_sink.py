"""The CSV sink: ``"time","road.z",...`` then one line per row, written block by block to ``<target>.partial``.

Format (as the whole-array writer before it): comma separated, the header's names quoted (``"`` doubled), time
first; Real values in shortest round-trip text (the fewest digits that read back to the same double, the digits
of Python's ``repr``; exponents without padding: ``2.5e-7``), Integer/Enumeration/Boolean values as integers,
Int64/UInt64 values as their exact integers (from the block's ``integers``, :mod:`cargo_cosim.master.sinks`: a
double holds them only up to 2^53), String values quoted; not-a-number and infinities as ``nan``, ``inf``,
``-inf``.

Speed: the digits come from ``orjson`` (a Ryu-class shortest round-trip formatter in compiled code, an order of
magnitude faster than ``repr``), one call per column of the block ("a,b,c,..."); the native library of the
stepping loop (:mod:`cargo_cosim.master.native`) then interleaves the column texts into rows in one pass
(``cc_csv_interleave``), so no Python object is made per value (benchmarks/bench_streaming.py measures it;
splitting the texts and joining them in Python is the fallback without a C compiler). Columns with a non-finite
value take ``repr`` (orjson writes JSON ``null`` for them), String columns are quoted and always take the Python
path.

Durability: every block is one ``write`` to the ``.partial`` (:mod:`cargo_cosim.master.partial_file`), so the
rows handed over are in the operating system's hands at once (a kill -9 loses nothing written); ``close`` renames
the file over the target whatever the outcome, so the rows of a failed or interrupted run are kept.

A kill -9 that lands inside the ``write`` of a block can leave that block cut: Linux stops a buffered write at a
page (folio) boundary once a fatal signal is pending (``generic_perform_write``) and the process dies with the
bytes copied so far in the file (seen on ext4, kernel 6.18: single 256 MB writes killed mid-way kept 4-10 MiB,
multiples of 2 MiB, ending inside a row). No way of appending variable-length rows avoids that (a row that
straddles a page boundary is in two pages), so it is bounded instead: every row ends with ``\n``, the cut is
at most the text after the last ``\n`` (never a whole-looking row: the newline is written last), and the
readers of a ``.partial`` take the lines up to the last newline (:func:`whole_rows`). The window is the time
one block takes to copy (~0.1 ms of every ~20 ms of stepping).
"""

from __future__ import annotations

import ctypes
import math
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np
import orjson

from .partial_file import PartialFile
from .sinks import Column, Integers, Outcome, exact_column

_NUMPY = orjson.OPT_SERIALIZE_NUMPY


def whole_rows(data: bytes) -> bytes:
    """The header and the whole rows of a ``.partial``'s bytes: up to and including the last newline (what
    follows it is a row cut by a kill inside a write; module doc)."""
    return data[: data.rfind(b"\n") + 1]


def header_line(columns: Sequence[Column]) -> bytes:
    names = ("time",) + tuple(c.name for c in columns)
    return (",".join('"' + n.replace('"', '""') + '"' for n in names) + "\n").encode("utf-8")


def _real_text(column: np.ndarray) -> bytes:
    """The column's cells, comma separated."""
    if np.isfinite(column).all():
        return orjson.dumps(np.ascontiguousarray(column), option=_NUMPY)[1:-1]
    return ",".join(map(repr, column.tolist())).encode()


def _whole_text(column: np.ndarray) -> bytes:
    if np.isfinite(column).all():
        return orjson.dumps(column.astype(np.int64), option=_NUMPY)[1:-1]
    return ",".join(repr(v) if not math.isfinite(v) else str(int(v))
                    for v in column.tolist()).encode()


def _exact_text(column: np.ndarray) -> bytes:
    """An int64 / uint64 column's cells (orjson writes every 64-bit integer exactly)."""
    return orjson.dumps(np.ascontiguousarray(column), option=_NUMPY)[1:-1]


def _column_texts(columns: Sequence[Column], values: np.ndarray, integers: Integers) -> list[bytes]:
    """The comma-separated cells of every non-String column (b"" for a String column)."""
    transposed = np.ascontiguousarray(values.T)  # one contiguous array per column
    texts = []
    for j, col in enumerate(columns):
        if col.type == "String":
            texts.append(b"")
        elif col.is_wide:
            texts.append(_exact_text(exact_column(values, integers, j, col)))
        else:
            texts.append((_whole_text if col.is_whole else _real_text)(transposed[j]))
    return texts


def _quoted(values: Sequence[str]) -> list[bytes]:
    return [('"' + str(v).replace('"', '""') + '"').encode("utf-8") for v in values]


def _interleave(texts: Sequence[bytes], n_rows: int) -> bytes:
    """Rows from comma-separated column texts: in C when the native library is there, else in Python."""
    from .native import csv_interleave  # noqa: PLC0415 - native compiles its library on first use

    fn: Callable[..., int] | None = csv_interleave()
    if fn is None:
        return b"\n".join(map(b",".join, zip(*(t.split(b",") for t in texts)))) + b"\n"
    m = len(texts)
    lens = (ctypes.c_int64 * m)(*(len(t) for t in texts))
    out = bytearray(sum(lens) + m)
    done = fn((ctypes.c_char_p * m)(*texts), lens, (ctypes.c_int64 * m)(), m, n_rows,
              ctypes.addressof((ctypes.c_char * len(out)).from_buffer(out)))
    if done != len(out):  # pragma: no cover - the texts are ours; a mismatch is a bug
        raise RuntimeError(f"csv: interleaving {m} columns of {n_rows} rows gave {done} of {len(out)} bytes")
    return bytes(out)


def format_rows(columns: Sequence[Column], time_s: np.ndarray, values: np.ndarray,
                text: dict[int, Sequence[str]] | None = None, integers: Integers = None) -> bytes:
    """The CSV lines of a block (without the header). ``text``: column index -> the String values of the block
    (the float block holds no Strings); ``integers``: column index -> the exact Int64/UInt64 values."""
    n = len(time_s)
    if n == 0:
        return b""
    texts = _column_texts(columns, values, integers)
    if any(col.type == "String" for col in columns):
        cells = [_real_text(np.asarray(time_s, dtype=float)).split(b",")]
        for j, col in enumerate(columns):
            if col.type == "String":
                cells.append(_quoted((text or {}).get(j, [""] * n)))
            else:
                cells.append(texts[j].split(b","))
        return b"\n".join(map(b",".join, zip(*cells))) + b"\n"
    return _interleave([_real_text(np.asarray(time_s, dtype=float))] + texts, n)


class CsvSink:
    """Rows to ``<target>.partial``, renamed over ``target`` when the run ends (module doc)."""

    def __init__(self, target: Path) -> None:
        self.target = Path(target)
        self.columns: Sequence[Column] = ()
        self.n_rows = 0
        self._file: PartialFile | None = None

    def open(self, columns: Sequence[Column]) -> None:
        self.columns = tuple(columns)
        self._file = PartialFile(self.target)
        self._file.write(header_line(self.columns))

    def write(self, time_s: np.ndarray, values: np.ndarray, text: dict[int, Sequence[str]] | None = None,
              integers: Integers = None) -> None:
        if self._file is None:
            raise RuntimeError(f"{self.target}: write before open")
        self._file.write(format_rows(self.columns, time_s, values, text, integers))
        self.n_rows += len(time_s)

    def flush(self) -> None:
        pass  # every block is written with one unbuffered write already

    def close(self, outcome: Outcome) -> None:
        if self._file is not None:
            self._file.commit()
            self._file = None
