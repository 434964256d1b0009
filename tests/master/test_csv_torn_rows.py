"""A CSV ``.partial`` cut anywhere (what a kill -9 inside the write of a block leaves: Linux stops a buffered write
at a page boundary, master/csv_sink.py) reads as the header and whole rows, equal to the first rows of the whole
file: :func:`whole_rows` drops the cut row, which never ends with a newline."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from cargo_cosim.master.csv_sink import CsvSink, whole_rows
from cargo_cosim.master.partial_file import partial_path
from cargo_cosim.master.sinks import Column, Outcome


def test_a_partial_cut_at_any_byte_reads_as_whole_rows_of_the_uncut_file(tmp_path: Path) -> None:
    columns = (Column("a.x", "Real", "m"), Column("a.n", "Integer"), Column("b.y", "Real"))
    target = tmp_path / "r.csv"
    sink = CsvSink(target)
    sink.open(columns)
    rng = np.random.default_rng(5)
    for b in range(3):
        t = (np.arange(12) + 12 * b) * 1e-3
        sink.write(t, np.column_stack([rng.standard_normal(12), rng.integers(-9, 9, 12), rng.standard_normal(12)]))
    data = partial_path(target).read_bytes()
    lines = data.decode().splitlines(keepends=True)
    assert len(lines) == 37
    cut_rows = 0
    for cut in range(len(lines[0]), len(data) + 1):
        kept = whole_rows(data[:cut]).decode().splitlines(keepends=True)
        assert kept == lines[: len(kept)], cut  # a prefix of whole rows of the uncut file
        assert all(len(line.split(",")) == 4 and line.endswith("\n") for line in kept[1:]), cut
        whole = sum(len(line) for line in kept)
        assert cut - whole < max(len(line) for line in lines[1:]), cut  # at most one row lost
        cut_rows += whole != cut
    assert cut_rows == len(data) - len(lines[0]) + 1 - len(lines)  # every cut not at a row end drops the cut row
    sink.close(Outcome(36))
    assert target.read_bytes() == data and whole_rows(data) == data
