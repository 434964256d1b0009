"""The MDF 4 sink (``--output run.mf4``): ASAM MDF 4.10, one channel group with the time as master channel and
one channel per recorded column, with its unit and description (the modelDescription's).

MDF 4 is the measurement format of the automotive tool chain (CANape, CarMaker, asammdf's viewer open it): binary,
so a long run costs neither the text formatting nor the size of a CSV. Real columns are float64, Integer and
Enumeration int64, Boolean uint8, FMI 3.0 Int64 (and UInt32) signed and UInt64 unsigned 64-bit integer channels
holding the exact values (the block's ``integers``, :mod:`cargo_cosim.master.sinks`).

The file is written as the run goes (:mod:`cargo_cosim.master.mdf4_writer`, our streaming writer: asammdf's
writer keeps the rows in a temporary file until ``save``, which leaves nothing after a kill -9 and costs more per
row; benchmarks/bench_streaming.py compares them) into ``<target>.partial``: the header when the run starts, every block
of rows with one ``write`` (in the operating system's hands at once, like the CSV's), the counts stored at every
flush. When the run ends -- completed, failed or interrupted -- the file is finalized and renamed over the target
(:mod:`cargo_cosim.master.partial_file`). After a kill -9 the ``.partial`` is an unfinalized MDF 4 file
(``"UnFinMF "``, flags: last DT length and cycle count to be updated) of the whole records written, which
asammdf finalizes when it opens it.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from .. import __version__
from ..errors import OptionError
from .csv_sink import CsvSink
from .mdf4_writer import Channel, Mdf4Writer
from .partial_file import PartialFile
from .sinks import Column, Integers, Outcome


def _dtype(column: Column) -> np.dtype:
    if column.type == "Boolean":
        return np.dtype(np.uint8)
    return column.dtype


class Mdf4Sink:
    """Rows to an MDF 4 file at ``target`` (module doc)."""

    def __init__(self, target: Path, comment: str = "") -> None:
        self.target = Path(target)
        self.comment = comment
        self.columns: Sequence[Column] = ()
        self.n_rows = 0
        self._file: PartialFile | None = None
        self._writer: Mdf4Writer | None = None

    def open(self, columns: Sequence[Column]) -> None:
        unsupported = [c.name for c in columns if c.type == "String"]
        if unsupported:  # (String channels would need variable-length signal data blocks)
            raise OptionError(f"--output {self.target}: String columns cannot go to MDF 4 here: "
                              f"{', '.join(unsupported)} (use .csv or --record)")
        self.columns = tuple(columns)
        self._file = PartialFile(self.target)
        try:
            self._writer = Mdf4Writer(self._file.fd, [Channel(c.name, _dtype(c), c.unit or "", c.description or "")
                                                      for c in self.columns], self.comment, __version__)
        except BaseException:
            self._file.discard()
            self._file = None
            raise

    def write(self, time_s: np.ndarray, values: np.ndarray, text: dict[int, Sequence[str]] | None = None,
              integers: Integers = None) -> None:
        if self._writer is None:
            raise RuntimeError(f"{self.target}: write before open")
        self._writer.append(time_s, values, integers)
        self.n_rows = self._writer.n_records

    def flush(self) -> None:
        if self._writer is not None:  # (the records are in the file already: this is for flag-blind readers)
            self._writer.sync_counts()

    def close(self, outcome: Outcome) -> None:
        if self._file is None or self._writer is None:
            return
        file, writer = self._file, self._writer
        self._file = self._writer = None
        try:
            writer.finalize()
        finally:
            file.commit()  # (finalized or not, the rows go to the target: an unfinalized file still opens)


def sink_for(target: Path, comment: str = "") -> Mdf4Sink | CsvSink:
    """The sink for ``target`` by its suffix: ``.mf4`` MDF 4, anything else CSV."""
    if Path(target).suffix.lower() == ".mf4":
        return Mdf4Sink(target, comment)
    return CsvSink(target)
