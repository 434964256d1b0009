"""The sweep's output folder: ``sweep.json`` (the options and the archive's content hash), ``cases.csv`` (one row
per finished case).

Integrity:

- A row is appended with one ``write`` of the whole line to a file opened for appending, then fsync'ed: a crash
  can leave at most the last line torn. Reading takes only complete lines with every field; a torn last line is
  cut off (the file is truncated to the last whole line) and its case runs again.
- Resume: a rerun with the same options skips the cases whose row says ``ok``; failed cases run again by default
  (their old row is replaced), ``--keep-failed`` keeps them as they are.
- ``sweep.json`` records the options and the SHA-256 of the system's archive (or of its files): a folder of a
  sweep made with other options or another archive is refused (exit 2, one line), unless ``--restart`` starts a
  new sweep there (the old ``cases.csv`` is moved to ``cases.csv.old``).
- A ``sweep.json`` that is not valid JSON, an ``--out`` that is a file, a folder that cannot be written: one line,
  exit 2.
"""

from __future__ import annotations

import csv
import hashlib
import io
import json
import os
from pathlib import Path
from typing import Dict, Iterable, List, Sequence

from ..errors import OptionError
from .worker import CASE_FIELDS

OPTIONS_FILE = "sweep.json"
CASES_FILE = "cases.csv"


def content_hash(path: Path) -> str:
    """SHA-256 of the system: the archive's bytes, or of every file under a folder (names and bytes)."""
    path = Path(path)
    digest = hashlib.sha256()
    files = [path] if path.is_file() else sorted(p for p in path.rglob("*") if p.is_file())
    for f in files:
        if path.is_dir():
            digest.update(f.relative_to(path).as_posix().encode() + b"\0")
        with f.open("rb") as handle:
            for chunk in iter(lambda: handle.read(1 << 20), b""):
                digest.update(chunk)
    return digest.hexdigest()


class CaseStore:
    """Append-only CSV of finished cases in ``out_dir``, bound to one set of sweep options."""

    def __init__(self, out_dir: Path, options: Dict[str, object], restart: bool = False) -> None:
        self.out_dir = Path(out_dir)
        if self.out_dir.exists() and not self.out_dir.is_dir():
            raise OptionError(f"--out {self.out_dir}: is a file, expected a folder")
        try:
            self.out_dir.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise OptionError(f"--out {self.out_dir}: cannot create the folder: {exc.strerror}") from None
        self.path = self.out_dir / CASES_FILE
        options_path = self.out_dir / OPTIONS_FILE
        if options_path.exists() and not restart:
            try:
                previous = json.loads(options_path.read_text())
            except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
                raise OptionError(f"{options_path}: not a readable sweep description ({exc}); use --restart to "
                                  f"start a new sweep in this folder") from None
            if previous != options:
                changed = sorted(k for k in set(previous) | set(options) if previous.get(k) != options.get(k))
                what = "another archive (its content changed)" if changed == ["system_sha256"] else (
                    f"other options ({', '.join(changed)} differ)")
                raise OptionError(f"{options_path}: this folder holds a sweep made with {what}; choose another "
                                  f"--out, or --restart to start a new sweep here")
        else:
            if restart and self.path.exists():
                os.replace(self.path, self.path.with_name(CASES_FILE + ".old"))
            self._write_atomic(options_path, json.dumps(options, indent=2, sort_keys=True) + "\n")
        self._cut_torn_tail()

    @staticmethod
    def _write_atomic(path: Path, text: str) -> None:
        tmp = path.with_name(path.name + ".tmp")
        try:
            tmp.write_text(text)
            os.replace(tmp, path)
        except OSError as exc:
            raise OptionError(f"{path}: cannot write: {exc.strerror}") from None

    def _cut_torn_tail(self) -> None:
        """Truncate ``cases.csv`` after its last whole row (a crash midway through an append)."""
        if not self.path.exists():
            return
        data = self.path.read_bytes()
        keep = len(data)
        if data and not data.endswith(b"\n"):
            keep = data.rfind(b"\n") + 1
        lines = data[:keep].splitlines(keepends=True)
        if lines and len(next(csv.reader([lines[-1].decode("utf-8", "replace")]), [])) != len(CASE_FIELDS):
            keep -= len(lines[-1])  # a last line cut at a newline inside a quoted field, or otherwise short
        if keep != len(data):
            with self.path.open("r+b") as handle:
                handle.truncate(keep)

    def rows(self) -> List[Dict[str, str]]:
        """The whole rows of ``cases.csv`` (a later row of the same case replaces an earlier one)."""
        if not self.path.exists():
            return []
        try:
            text = self.path.read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as exc:
            raise OptionError(f"{self.path}: cannot read: {exc}") from None
        by_id: Dict[str, Dict[str, str]] = {}
        reader = csv.reader(io.StringIO(text))
        header = next(reader, None)
        if header is not None and tuple(header) != CASE_FIELDS:
            raise OptionError(f"{self.path}: unexpected header (another program's file?); use --restart")
        for fields in reader:
            if len(fields) == len(CASE_FIELDS) and fields[0]:
                by_id[fields[0]] = dict(zip(CASE_FIELDS, fields))
        return list(by_id.values())

    def done_ids(self, retry_failed: bool = True) -> set:
        """Cases not to run again: those with a row, only the successful ones when ``retry_failed``."""
        return {r["case_id"] for r in self.rows() if r["status"] == "ok" or not retry_failed}

    def append(self, row: Dict[str, object]) -> None:
        buffer = io.StringIO()
        writer = csv.writer(buffer, quoting=csv.QUOTE_MINIMAL, lineterminator="\n")
        new_file = not self.path.exists() or self.path.stat().st_size == 0
        if new_file:
            writer.writerow(CASE_FIELDS)
        writer.writerow([row.get(k, "") for k in CASE_FIELDS])
        data = buffer.getvalue().encode("utf-8")
        fd = os.open(self.path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o666)
        try:
            view = memoryview(data)
            while view:
                view = view[os.write(fd, view):]
            os.fsync(fd)
        finally:
            os.close(fd)

    def rewrite_sorted(self, order: Sequence[str]) -> None:
        """Rewrite ``cases.csv`` in case order, one row per case (atomic replace), so the file does not depend on
        who finished first or on earlier failed attempts."""
        rank = {case_id: i for i, case_id in enumerate(order)}
        rows = sorted(self.rows(), key=lambda r: rank.get(r["case_id"], len(rank)))
        tmp = self.path.with_suffix(".csv.tmp")
        write_csv(tmp, CASE_FIELDS, rows)
        os.replace(tmp, self.path)


def write_csv(path: Path, fields: Sequence[str], rows: Iterable[Dict[str, object]]) -> None:
    try:
        with Path(path).open("w", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=list(fields))
            writer.writeheader()
            for row in rows:
                writer.writerow({k: row.get(k, "") for k in fields})
    except OSError as exc:
        raise OptionError(f"{path}: cannot write: {exc.strerror}") from None
