"""A streaming ASAM MDF 4.10 writer: every block but the data written when the file is opened, fixed-size
records appended to one DTBLOCK as they come, the counts patched in place when the file is finalized.

Why not asammdf's writer (``MDF.append``/``extend``/``save``): it keeps the rows in a temporary file and writes
the measurement file only at ``save``, so a run killed with SIGKILL leaves nothing, and its extend + save path
costs several times more per row (benchmarks/bench_streaming.py measures both in one run). Here a block of rows
is a few 2-D ``numpy`` copies into a packed record array (one per run of neighbouring channels of one type) and
one ``write``; and the file is a readable MDF 4 file at every moment after its header. asammdf remains the
independent reader of everything written here (tests/master/test_mdf4_writer.py).

The layout, one sorted data group (ASAM MDF 4.1.1; block and field names as in the standard):

``IDBLOCK`` (64 bytes at offset 0, no block header): ``id_file`` ``"UnFinMF "`` while the file is written,
``"MDF     "`` once finalized; ``id_vers`` ``"4.10    "``, ``id_ver`` 410; ``id_unfin_flags`` (the standard's
flags for an unfinalized MDF, section 5.5.2 "Unfinalized MDF" of 4.1.1 as quoted by open implementations: bit 0
"update of cycle counters for CG/CA blocks required", bit 2 "update of length for last DT block required") =
0x0005 while unfinalized, 0 when finalized.

``HDBLOCK`` at 64 (links: first DG, first FH, ``hd_md_comment`` an MDBLOCK ``<HDcomment><TX>..</TX>``), start
time in ns since 1970 UTC; ``FHBLOCK`` (the file history the standard requires, with the tool in its
``<FHcomment>``); TXBLOCKs (UTF-8, zero terminated, padded to 8 bytes) for the channel names, units and
descriptions (one block per distinct text: links may share a block); ``DGBLOCK`` (``dg_rec_id_size`` 0: one
channel group, no record ids); ``CGBLOCK`` (``cg_cycle_count``, ``cg_data_bytes`` = the record size,
``cg_inval_bytes`` 0); ``CNBLOCK`` per channel: the time first as master channel (``cn_type`` 2, ``cn_sync_type``
1 time, unit s), then one fixed-length channel per column (``cn_type`` 0), ``cn_data_type`` 0 (unsigned LE),
2 (signed LE) or 4 (IEEE 754 LE) at ``cn_byte_offset`` in the packed record; ``DTBLOCK`` last, its data the
records back to back. Every block starts at an offset that is a multiple of 8.

While the run goes on every block of rows is one ``write`` at the end of the file, so the file holds the header
and the records handed over so far; ``sync_counts`` (at every flush) also stores the DT length and the cycle
count of the whole records written, for a reader that ignores the flags. After a SIGKILL the file is an
unfinalized MDF 4 file whose flags tell a reader to take the DT length from the file size and the cycle count
from that length divided by the record size, rounded down: a kill inside one large ``write`` can leave the
last record cut (Linux stops a write at a page boundary on a fatal signal), and rounding down drops it. asammdf
finalizes such a file when it opens it (``MDF4._finalize``: the last DT's length from the next block or the end
of the file; cycles = data length // record size). ``finalize`` patches the DT length and the cycle count and
then the IDBLOCK (the standard's order: DT/RD lengths before the other steps, the identification last).
"""

from __future__ import annotations

import os
import struct
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

ID_UNFINALIZED = b"UnFinMF "
ID_FINALIZED = b"MDF     "
#: id_unfin_flags bit 0: update of the cycle counters of CG/CA blocks required
UNFIN_CYCLE_COUNTERS = 0x0001
#: id_unfin_flags bit 2: update of the length of the last DT block required
UNFIN_LAST_DT_LENGTH = 0x0004
#: what a file that is being written (or was killed) needs to be finalized
UNFIN_FLAGS = UNFIN_CYCLE_COUNTERS | UNFIN_LAST_DT_LENGTH

_VERSION = b"4.10    "
_VERSION_NUMBER = 410
_PROGRAM = b"cargocos"
_ID = struct.Struct("<8s8s8s4sH30sHH")  # IDBLOCK: 64 bytes
_HEADER = struct.Struct("<4sIQQ")  # block header: id, reserved, length, link count
_ID_FLAGS_OFFSET = 60  # id_unfin_flags within the IDBLOCK
_CG_CYCLE_COUNT_OFFSET = 24 + 6 * 8 + 8  # header, 6 links, cg_record_id
_DT_LENGTH_OFFSET = 8  # block_len within the DT block header

#: cn_data_type by numpy kind: 0 unsigned integer LE, 2 signed integer LE, 4 IEEE 754 floating point LE
_DATA_TYPE = {"u": 0, "i": 2, "f": 4}


@dataclass(frozen=True)
class Channel:
    """One recorded channel: its name, numpy type (little-endian integer or float), unit and description."""

    name: str
    dtype: np.dtype
    unit: str = ""
    description: str = ""


def record_dtype(channels: Sequence[Channel]) -> np.dtype:
    """The packed record: the time (float64, field ``t``), then one field ``c<j>`` per channel, no padding."""
    fields: list[tuple[str, str]] = [("t", "<f8")]
    fields += [(f"c{j}", np.dtype(c.dtype).newbyteorder("<").str) for j, c in enumerate(channels)]
    return np.dtype(fields, align=False)


def _block(kind: bytes, links: Sequence[int], data: bytes) -> bytes:
    return _HEADER.pack(b"##" + kind, 0, 24 + 8 * len(links) + len(data), len(links)) + struct.pack(
        f"<{len(links)}Q", *links) + data


def _text(kind: bytes, text: str) -> bytes:
    """A TXBLOCK or MDBLOCK: UTF-8, zero terminated, padded with zeros to a multiple of 8 bytes."""
    raw = text.encode("utf-8") + b"\0"
    return _block(kind, (), raw + b"\0" * (-len(raw) % 8))


def _xml(text: str) -> str:
    return text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")


@dataclass(frozen=True)
class Layout:
    """The bytes before the first record and where the fields patched later are."""

    header: bytes
    cg_offset: int
    dt_offset: int
    record_size: int


def layout(channels: Sequence[Channel], comment: str, start_time_ns: int, tool_version: str) -> Layout:
    """Every block of the file up to the DT block's header (module doc), as ``id_file`` ``"UnFinMF "``."""
    rec = record_dtype(channels)
    blocks: list[bytes] = []
    end = 64 + 104  # after the IDBLOCK and the HDBLOCK
    texts: dict[tuple[bytes, str], int] = {}

    def text(kind: bytes, value: str) -> int:
        if not value:
            return 0  # NIL
        key = (kind, value)
        if key not in texts:
            nonlocal end
            block = _text(kind, value)
            texts[key] = end
            blocks.append(block)
            end += len(block)
        return texts[key]

    hd_comment = text(b"MD", f"<HDcomment><TX>{_xml(comment or 'cargo-cosim run')}</TX></HDcomment>")
    fh_comment = text(b"MD", "<FHcomment><TX>written while the run went on</TX><tool_id>cargo-cosim</tool_id>"
                      f"<tool_vendor>cargo-cosim</tool_vendor><tool_version>{_xml(tool_version)}</tool_version>"
                      "</FHcomment>")
    all_channels = [Channel("time", np.dtype("<f8"), "s", "simulation time")] + list(channels)
    names = [text(b"TX", c.name) for c in all_channels]
    units = [text(b"TX", c.unit) for c in all_channels]
    descriptions = [text(b"TX", c.description) for c in all_channels]
    fh = end
    dg = fh + 56
    cg = dg + 64
    cn0 = cg + 104
    dt = cn0 + 160 * len(all_channels)

    hd = _block(b"HD", (dg, fh, 0, 0, 0, hd_comment), struct.pack("<Qhh4B2d", start_time_ns, 0, 0, 0, 0, 0, 0, 0, 0))
    fh_block = _block(b"FH", (0, fh_comment), struct.pack("<Qhh4B", start_time_ns, 0, 0, 0, 0, 0, 0))
    dg_block = _block(b"DG", (0, cg, dt, 0), bytes(8))
    cg_block = _block(b"CG", (0, cn0, 0, 0, 0, 0), struct.pack("<QQHHIII", 0, 0, 0, 0, 0, rec.itemsize, 0))
    fields: Mapping[str, tuple[Any, ...]] = rec.fields or {}
    offsets = [int(fields["t" if j == 0 else f"c{j - 1}"][1]) for j in range(len(all_channels))]
    cns = []
    for j, c in enumerate(all_channels):
        dtype = np.dtype(c.dtype)
        offset = offsets[j]
        nxt = cn0 + 160 * (j + 1) if j + 1 < len(all_channels) else 0
        links = (nxt, 0, names[j], 0, 0, 0, units[j], descriptions[j])
        # cn_type (2 master, 0 fixed length), cn_sync_type (1 time), cn_data_type, cn_bit_offset, cn_byte_offset,
        # cn_bit_count, cn_flags, cn_inval_bit_pos, cn_precision, reserved, cn_attachment_count, 6 ranges/limits
        data = struct.pack("<4B4I2BH6d", 2 if j == 0 else 0, 1 if j == 0 else 0, _DATA_TYPE[dtype.kind], 0, offset,
                           8 * dtype.itemsize, 0, 0, 0, 0, 0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
        cns.append(_block(b"CN", links, data))
    dt_header = _HEADER.pack(b"##DT", 0, 24, 0)
    ident = _ID.pack(ID_UNFINALIZED, _VERSION, _PROGRAM, bytes(4), _VERSION_NUMBER, bytes(30), UNFIN_FLAGS, 0)
    header = b"".join([ident, hd, *blocks, fh_block, dg_block, cg_block, *cns, dt_header])
    if len(header) != dt + 24:  # pragma: no cover - the arithmetic above is the layout; a mismatch is a bug
        raise AssertionError(f"mdf4: layout of {len(header)} bytes, expected {dt + 24}")
    return Layout(header, cg, dt, rec.itemsize)


class Mdf4Writer:
    """Writes the MDF 4 file open for writing at file descriptor ``fd`` (positioned at its start, e.g. a
    :class:`~cargo_cosim.master.partial_file.PartialFile`'s): the header (:func:`layout`) at once, then the
    records of every :meth:`append` with one unbuffered ``write``."""

    def __init__(self, fd: int, channels: Sequence[Channel], comment: str = "", tool_version: str = "") -> None:
        self.fd = fd
        self.channels = tuple(channels)
        self.dtype = record_dtype(self.channels)
        self.layout = layout(self.channels, comment, time.time_ns(), tool_version)
        self.n_records = 0
        self.finalized = False
        self._records = np.empty(0, dtype=self.dtype)
        self._run_list = self._runs()
        self._write_all(self.layout.header)

    def _write_all(self, data: bytes | memoryview) -> None:
        view = memoryview(data)
        while view:
            view = view[os.write(self.fd, view):]

    def _patch(self, offset: int, data: bytes) -> None:
        """Overwrite ``data`` at ``offset`` (the file position, at the end, is kept)."""
        if hasattr(os, "pwrite"):
            if os.pwrite(self.fd, data, offset) != len(data):  # pragma: no cover - a few bytes inside the file
                raise OSError(f"mdf4: short write of {len(data)} bytes at {offset}")
            return
        end = os.lseek(self.fd, 0, os.SEEK_CUR)  # pragma: no cover - Windows (no pwrite)
        os.lseek(self.fd, offset, os.SEEK_SET)
        self._write_all(data)
        os.lseek(self.fd, end, os.SEEK_SET)

    def _runs(self) -> list[tuple[int, np.dtype, int, int]]:
        """The channels as runs of neighbours of one type: (byte offset in the record, type, first column,
        columns); 25 Reals and 2 Booleans are 2 runs, so a block is filled with a few 2-D copies, not one per
        column."""
        fields: Mapping[str, tuple[Any, ...]] = self.dtype.fields or {}
        runs: list[tuple[int, np.dtype, int, int]] = []
        for j, c in enumerate(self.channels):
            dtype, offset = np.dtype(c.dtype).newbyteorder("<"), int(fields[f"c{j}"][1])
            if runs and runs[-1][1] == dtype and runs[-1][0] + runs[-1][3] * dtype.itemsize == offset:
                runs[-1] = (runs[-1][0], dtype, runs[-1][2], runs[-1][3] + 1)
            else:
                runs.append((offset, dtype, j, 1))
        return runs

    def append(self, time_s: np.ndarray, values: np.ndarray, integers: Mapping[int, np.ndarray] | None = None) -> None:
        """Records of ``time_s`` (n,) and ``values`` (n, channels) float64, converted to the channels' types
        (whole floats to integers), written with one ``write``; the channels in ``integers`` (channel index ->
        n values, e.g. int64 / uint64) are taken from there instead, exactly (a double holds only 53 bits)."""
        n = len(time_s)
        if n == 0:
            return
        if len(self._records) < n:
            self._records = np.empty(n, dtype=self.dtype)
        rec = self._records[:n]
        size = self.layout.record_size
        rec["t"] = time_s
        with np.errstate(invalid="ignore"):  # (a non-finite Integer/Boolean value ends the run: divergence.py)
            for offset, dtype, first, count in self._run_list:
                view = np.ndarray((n, count), dtype=dtype, buffer=rec, offset=offset,
                                  strides=(size, dtype.itemsize))
                np.copyto(view, values[:, first:first + count], casting="unsafe")
        for j, exact in (integers or {}).items():  # (over the rounded copy: one more copy of those columns only)
            rec[f"c{j}"] = exact
        self._write_all(rec.view(np.uint8).data)
        self.n_records += n

    def sync_counts(self) -> None:
        """Store the DT length and the cycle count of the records written so far (the flags stay set)."""
        self._patch(self.layout.dt_offset + _DT_LENGTH_OFFSET,
                    struct.pack("<Q", 24 + self.n_records * self.layout.record_size))
        self._patch(self.layout.cg_offset + _CG_CYCLE_COUNT_OFFSET, struct.pack("<Q", self.n_records))

    def finalize(self) -> None:
        """The counts, then the IDBLOCK: ``"MDF     "`` with no unfinalized flags."""
        self.sync_counts()
        self._patch(_ID_FLAGS_OFFSET, struct.pack("<HH", 0, 0))
        self._patch(0, ID_FINALIZED)
        self.finalized = True
