"""The streaming MDF 4 writer (master/mdf4_writer.py) read back by asammdf, the independent reader: finalized files,
unfinalized files as a kill -9 leaves them (counts stale, the last record cut), empty runs, and the bytes the
standard fixes (IDBLOCK identification and flags, block alignment, DT length and cycle count)."""

from __future__ import annotations

import shutil
import struct
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from cargo_cosim.master.mdf4_writer import (
    ID_FINALIZED,
    ID_UNFINALIZED,
    UNFIN_FLAGS,
    Channel,
    layout,
    record_dtype,
)
from cargo_cosim.master.mdf_sink import Mdf4Sink
from cargo_cosim.master.partial_file import partial_path
from cargo_cosim.master.sinks import Column, Outcome

COLUMNS = (Column("a.x", "Real", "m", "position of a"), Column("a.n", "Integer", None, "count"),
           Column("a.on", "Boolean", None, ""), Column("b.f", "Real", "N", "force & <more>"))


Block = tuple[np.ndarray, np.ndarray]


def _blocks(n_blocks: int, rows: int = 100, seed: int = 3) -> list[Block]:
    rng = np.random.default_rng(seed)
    out: list[Block] = []
    for b in range(n_blocks):
        t = (np.arange(rows) + rows * b) * 1e-3
        v = np.column_stack([rng.standard_normal(rows) * 1e3, rng.integers(-2**40, 2**40, rows),
                             rng.integers(0, 2, rows), rng.standard_normal(rows) / 7])
        out.append((t, v.astype(float)))
    return out


def _read(path: Path) -> tuple[dict[str, Any], bytes]:
    from asammdf import MDF

    with MDF(path) as mdf:
        signals = {c.name: mdf.get(c.name) for c in COLUMNS}
        ident = mdf.identification.file_identification
    return signals, ident


def _assert_rows(signals: dict[str, Any], blocks: list[Block], n_rows: int | None = None) -> None:
    t = np.concatenate([b[0] for b in blocks])[:n_rows]
    v = np.concatenate([b[1] for b in blocks])[:n_rows]
    for j, c in enumerate(COLUMNS):
        s = signals[c.name]
        assert np.array_equal(s.timestamps, t), c.name
        assert np.array_equal(s.samples.astype(float), v[:, j]), c.name  # bit for bit (integers exact below 2**53)


def test_a_finalized_file_has_every_row_unit_description_and_type(tmp_path: Path) -> None:
    target = tmp_path / "r.mf4"
    sink = Mdf4Sink(target, comment="run of <system> & co")
    sink.open(COLUMNS)
    blocks = _blocks(5)
    for t, v in blocks:
        sink.write(t, v)
        sink.flush()
    sink.close(Outcome(500))
    assert not partial_path(target).exists() and sink.n_rows == 500
    signals, ident = _read(target)
    _assert_rows(signals, blocks)
    assert signals["a.x"].unit == "m" and signals["a.x"].comment == "position of a"
    assert signals["b.f"].unit == "N" and signals["b.f"].comment == "force & <more>"
    assert signals["a.n"].samples.dtype == np.int64 and signals["a.on"].samples.dtype == np.uint8
    assert signals["a.on"].unit == "" and signals["a.on"].comment == ""
    data = target.read_bytes()
    assert data[:8] == ID_FINALIZED == ident and struct.unpack_from("<HH", data, 60) == (0, 0)
    from asammdf import MDF

    with MDF(target) as mdf:
        assert "run of &lt;system&gt; &amp; co" in mdf.header.comment and mdf.version == "4.10"
        assert mdf.groups[0].channel_group.cycles_nr == 500


def test_the_layout_is_what_the_standard_fixes() -> None:
    channels = [Channel(c.name, np.dtype(np.float64), c.unit or "", c.description) for c in COLUMNS]
    lay = layout(channels, "x", 0, "0.1.0")
    head = lay.header
    assert head[:8] == ID_UNFINALIZED and head[8:16] == b"4.10    " and struct.unpack_from("<H", head, 28) == (410,)
    assert struct.unpack_from("<H", head, 60) == (UNFIN_FLAGS,) and UNFIN_FLAGS == 0b101  # bits 0 and 2
    assert lay.record_size == 8 * (1 + len(COLUMNS)) == record_dtype(channels).itemsize
    # every block starts at a multiple of 8 and the blocks tile the header: walk them by their lengths
    offset, kinds = 64, []
    while offset < len(head):
        kind, _, length, _ = struct.unpack_from("<4sIQQ", head, offset)
        assert kind.startswith(b"##") and offset % 8 == 0 and length % 8 == 0, (kind, offset, length)
        kinds.append(kind[2:].decode())
        offset += length if kind != b"##DT" else 24
    assert offset == len(head) and lay.dt_offset == len(head) - 24
    assert kinds[0] == "HD" and kinds[-1] == "DT" and kinds.count("CN") == 1 + len(COLUMNS)
    assert {"FH", "DG", "CG", "TX", "MD"} <= set(kinds)


def test_the_partial_of_a_killed_run_opens_with_its_whole_records(tmp_path: Path) -> None:
    """What kill -9 leaves: the file as it is on disk mid-run (IDBLOCK unfinalized), with the counts of the last
    flush or none, and the last record cut short (a kill inside one large write)."""
    target = tmp_path / "r.mf4"
    sink = Mdf4Sink(target)
    sink.open(COLUMNS)
    blocks = _blocks(4)
    for i, (t, v) in enumerate(blocks):
        sink.write(t, v)
        if i == 1:
            sink.flush()  # the counts on disk say 200 rows; 400 are in the file
    partial = partial_path(target)
    data = partial.read_bytes()
    assert data[:8] == ID_UNFINALIZED
    writer = sink._writer  # noqa: SLF001 - white-box: the record size of the file under test
    record = writer.layout.record_size if writer is not None else 0
    cases = {"stale counts": (data, 400), "last record cut": (data[: len(data) - record // 2], 399),
             "cut in the first field": (data[: len(data) - record + 3], 399)}
    for label, (content, rows) in cases.items():
        copy = tmp_path / f"{label.replace(' ', '_')}.mf4"
        copy.write_bytes(content)
        signals, _ = _read(copy)
        _assert_rows(signals, blocks, rows)
        assert copy.read_bytes() == content, "asammdf finalizes a copy, not the file"
    sink.close(Outcome(400))
    signals, _ = _read(target)
    _assert_rows(signals, blocks)


def test_an_empty_run_gives_a_file_with_no_rows(tmp_path: Path) -> None:
    target = tmp_path / "r.mf4"
    sink = Mdf4Sink(target)
    sink.open(COLUMNS)
    shutil.copy(partial_path(target), tmp_path / "killed.mf4")
    sink.close(Outcome(0, error="failed before the first step"))
    for path in (target, tmp_path / "killed.mf4"):
        signals, _ = _read(path)
        assert all(len(s.samples) == 0 for s in signals.values()), path


def test_string_columns_are_refused_before_any_file_is_made(tmp_path: Path) -> None:
    from cargo_cosim.errors import OptionError

    sink = Mdf4Sink(tmp_path / "r.mf4")
    with pytest.raises(OptionError, match="String columns cannot go to MDF 4 here: a.s"):
        sink.open([Column("a.s", "String")])
    assert list(tmp_path.iterdir()) == []


def test_a_failed_or_interrupted_run_is_finalized_and_renamed(tmp_path: Path) -> None:
    for outcome in (Outcome(100, error="diverged"), Outcome(100, interrupted="SIGINT")):
        target = tmp_path / "r.mf4"
        target.write_text("the old file")
        sink = Mdf4Sink(target)
        sink.open(COLUMNS)
        blocks = _blocks(1)
        sink.write(*blocks[0])
        assert target.read_text() == "the old file"  # replaced only when the run ends
        sink.close(outcome)
        assert target.read_bytes()[:8] == ID_FINALIZED and not partial_path(target).exists()
        signals, _ = _read(target)
        _assert_rows(signals, blocks)
