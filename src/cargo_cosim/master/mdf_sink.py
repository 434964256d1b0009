"""The MDF 4 sink (``--output run.mf4``): ASAM MDF 4.10 through ``asammdf``, one channel group with the time as
master channel and one channel per recorded column, with its unit and description (the modelDescription's).

MDF 4 is the measurement format of the automotive tool chain (CANape, CarMaker, asammdf's viewer open it): binary,
so a long run costs neither the text formatting nor the size of a CSV. Real columns are float64, Integer and
Enumeration int64, Boolean uint8.

Blocks of rows go to asammdf in groups of :data:`_EXTEND_ROWS` (``MDF.extend``), which keeps them in its
temporary file, so memory does not grow with the run. The file itself is written when the run ends -- completed,
failed or interrupted -- into
``<target>.partial`` and renamed over the target (:mod:`cargo_cosim.master.partial_file`). Unlike the CSV there
is nothing to read after a kill -9 (the rows were in asammdf's temporary file): use CSV when a run must survive
that.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np

from ..errors import OptionError
from .csv_sink import CsvSink
from .partial_file import partial_path
from .sinks import Column, Outcome

#: rows collected before one ``MDF.extend`` (8192 rows of 27 columns: 1.8 MB)
_EXTEND_ROWS = 8192


def _dtype(column: Column) -> Any:
    if column.type == "Boolean":
        return np.uint8
    if column.is_whole:
        return np.int64
    return np.float64


class Mdf4Sink:
    """Rows to an MDF 4 file at ``target`` (module doc)."""

    def __init__(self, target: Path, comment: str = "") -> None:
        self.target = Path(target)
        self.comment = comment
        self.columns: Sequence[Column] = ()
        self.n_rows = 0
        self._mdf: Any = None  # an asammdf MDF from open() on
        self._dtypes: List[Any] = []
        self._pending: List[Tuple[np.ndarray, np.ndarray]] = []
        self._pending_rows = 0

    def open(self, columns: Sequence[Column]) -> None:
        from asammdf import MDF  # noqa: PLC0415 - asammdf only for .mf4 output

        unsupported = [c.name for c in columns if c.type == "String"]
        if unsupported:  # (String channels would need variable-length signal data blocks)
            raise OptionError(f"--output {self.target}: String columns cannot go to MDF 4 here: "
                              f"{', '.join(unsupported)} (use .csv or --record)")
        self.columns = tuple(columns)
        self._dtypes = [_dtype(c) for c in self.columns]
        self._mdf = MDF(version="4.10")
        # the placeholder file only reserves the name (a run that fails before its first block still leaves one)
        partial_path(self.target).touch()

    def write(self, time_s: np.ndarray, values: np.ndarray, text: Optional[Dict[int, Sequence[str]]] = None) -> None:
        self._pending.append((np.array(time_s, dtype=np.float64), np.array(values, dtype=np.float64)))
        self._pending_rows += len(time_s)
        if self._pending_rows >= _EXTEND_ROWS:
            self._extend()

    def _extend(self) -> None:
        """Hand the pending rows to asammdf in one call (its cost per call is ~1 ms: fewer, larger calls)."""
        if not self._pending:
            return
        from asammdf import Signal  # noqa: PLC0415 - asammdf only for .mf4 output

        times = np.concatenate([t for t, _ in self._pending])
        transposed = np.ascontiguousarray(np.concatenate([v for _, v in self._pending]).T)
        self._pending, self._pending_rows = [], 0
        samples = [transposed[j].astype(dt, copy=False) if dt is not np.float64 else transposed[j]
                   for j, dt in enumerate(self._dtypes)]
        if self.n_rows == 0:
            signals = [Signal(s, times, name=c.name, unit=c.unit or "", comment=c.description or "")
                       for s, c in zip(samples, self.columns)]
            self._mdf.append(signals, comment=self.comment or "cargo-cosim run", common_timebase=True)
        else:
            self._mdf.extend(0, [(times, None)] + [(s, None) for s in samples])
        self.n_rows += len(times)

    def flush(self) -> None:
        pass  # asammdf holds the rows in its temporary file until close (module doc)

    def close(self, outcome: Outcome) -> None:
        if self._mdf is None:
            return
        try:
            self._extend()
        except BaseException:
            self._mdf.close()
            self._mdf = None
            raise
        mdf, self._mdf = self._mdf, None
        partial = partial_path(self.target)
        try:
            if self.n_rows == 0:  # an empty measurement still opens: one group with no samples
                from asammdf import Signal  # noqa: PLC0415 - asammdf only for .mf4 output

                mdf.append([Signal(np.empty(0, dtype=dt), np.empty(0), name=c.name, unit=c.unit or "",
                                   comment=c.description or "") for c, dt in zip(self.columns, self._dtypes)],
                           common_timebase=True)
            with open(partial, "wb+") as handle:
                mdf.save(handle, overwrite=True)
                handle.flush()
        finally:
            mdf.close()
        os.replace(partial, self.target)


def sink_for(target: Path, comment: str = "") -> Mdf4Sink | CsvSink:
    """The sink for ``target`` by its suffix: ``.mf4`` MDF 4, anything else CSV."""
    if Path(target).suffix.lower() == ".mf4":
        return Mdf4Sink(target, comment)
    return CsvSink(target)

