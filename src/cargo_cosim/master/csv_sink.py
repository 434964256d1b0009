"""The CSV sink: ``"time","road.z",...`` then one line per row, written block by block to ``<target>.partial``.

Format (as the whole-array writer before it): comma separated, the header's names quoted (``"`` doubled), time
first; Real values in shortest round-trip text (the fewest digits that read back to the same double, the digits
of Python's ``repr``; exponents without padding: ``2.5e-7``), Integer/Enumeration/Boolean values as integers,
String values quoted; not-a-number and infinities as ``nan``, ``inf``, ``-inf``.

Speed: the digits come from ``orjson`` (a Ryu-class shortest round-trip formatter in compiled code, ~0.1 us per
value, against ~0.5 us for ``repr``), column by column over the whole block, then the lines are joined: ~3 us per
row of 27 columns (benchmarks/bench_streaming.py). Columns with a non-finite value take ``repr`` (orjson writes
JSON ``null`` for them).

Durability: every block is one ``write`` to the ``.partial`` (:mod:`cargo_cosim.master.partial_file`), so the
rows handed over are in the operating system's hands at once (a kill -9 loses nothing written); ``close`` renames
the file over the target whatever the outcome, so the rows of a failed or interrupted run are kept.
"""

from __future__ import annotations

from pathlib import Path
from typing import Dict, List, Optional, Sequence

import numpy as np
import orjson

from .partial_file import PartialFile
from .sinks import Column, Outcome

_NUMPY = orjson.OPT_SERIALIZE_NUMPY


def header_line(columns: Sequence[Column]) -> bytes:
    names = ("time",) + tuple(c.name for c in columns)
    return (",".join('"' + n.replace('"', '""') + '"' for n in names) + "\n").encode("utf-8")


def _real_texts(column: np.ndarray) -> List[bytes]:
    if np.isfinite(column).all():
        return orjson.dumps(np.ascontiguousarray(column), option=_NUMPY)[1:-1].split(b",")
    return [repr(v).encode() for v in column.tolist()]


def _whole_texts(column: np.ndarray) -> List[bytes]:
    if np.isfinite(column).all():
        return orjson.dumps(column.astype(np.int64), option=_NUMPY)[1:-1].split(b",")
    return [(repr(v) if v != v or v in (float("inf"), float("-inf")) else str(int(v))).encode()
            for v in column.tolist()]


def _quoted(values: Sequence[str]) -> List[bytes]:
    return [('"' + str(v).replace('"', '""') + '"').encode("utf-8") for v in values]


def format_rows(columns: Sequence[Column], time_s: np.ndarray, values: np.ndarray,
                text: Optional[Dict[int, Sequence[str]]] = None) -> bytes:
    """The CSV lines of a block (without the header). ``text``: column index -> the String values of the block
    (the float block holds no Strings)."""
    if len(time_s) == 0:
        return b""
    transposed = np.ascontiguousarray(values.T)  # one contiguous array per column
    cells = [_real_texts(np.asarray(time_s, dtype=float))]
    for j, col in enumerate(columns):
        if col.type == "String":
            cells.append(_quoted((text or {}).get(j, [""] * len(time_s))))
        elif col.is_whole:
            cells.append(_whole_texts(transposed[j]))
        else:
            cells.append(_real_texts(transposed[j]))
    return b"\n".join(map(b",".join, zip(*cells))) + b"\n"


class CsvSink:
    """Rows to ``<target>.partial``, renamed over ``target`` when the run ends (module doc)."""

    def __init__(self, target: Path) -> None:
        self.target = Path(target)
        self.columns: Sequence[Column] = ()
        self.n_rows = 0
        self._file: Optional[PartialFile] = None

    def open(self, columns: Sequence[Column]) -> None:
        self.columns = tuple(columns)
        self._file = PartialFile(self.target)
        self._file.write(header_line(self.columns))

    def write(self, time_s: np.ndarray, values: np.ndarray, text: Optional[Dict[int, Sequence[str]]] = None) -> None:
        self._file.write(format_rows(self.columns, time_s, values, text))
        self.n_rows += len(time_s)

    def flush(self) -> None:
        pass  # every block is written with one unbuffered write already

    def close(self, outcome: Outcome) -> None:
        if self._file is not None:
            self._file.commit()
            self._file = None
