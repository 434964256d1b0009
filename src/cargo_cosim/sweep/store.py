"""The sweep's output folder: ``sweep.json`` (the options), ``cases.csv`` (one row per finished case).

Rows are appended and flushed as cases finish, so an interrupted sweep keeps what it did; a rerun with the same
options skips the case identifiers already in ``cases.csv``. A folder holding a sweep made with other options is
refused rather than mixed.
"""

from __future__ import annotations

import csv
import json
import os
from pathlib import Path
from typing import Dict, Iterable, List, Sequence

from ..errors import OptionError
from .worker import CASE_FIELDS

OPTIONS_FILE = "sweep.json"
CASES_FILE = "cases.csv"


class CaseStore:
    """Append-only CSV of finished cases in ``out_dir``, bound to one set of sweep options."""

    def __init__(self, out_dir: Path, options: Dict[str, object]) -> None:
        self.out_dir = Path(out_dir)
        self.out_dir.mkdir(parents=True, exist_ok=True)
        options_path = self.out_dir / OPTIONS_FILE
        if options_path.exists():
            previous = json.loads(options_path.read_text())
            if previous != options:
                changed = sorted(k for k in set(previous) | set(options) if previous.get(k) != options.get(k))
                raise OptionError(
                    f"{options_path}: this folder holds a sweep made with other options ({', '.join(changed)} "
                    "differ); choose another --out or delete the folder"
                )
        else:
            options_path.write_text(json.dumps(options, indent=2, sort_keys=True) + "\n")
        self.path = self.out_dir / CASES_FILE

    def done_ids(self) -> set:
        return {row["case_id"] for row in self.rows()}

    def rows(self) -> List[Dict[str, str]]:
        if not self.path.exists():
            return []
        with self.path.open(newline="") as f:
            return [row for row in csv.DictReader(f) if row.get("case_id")]

    def append(self, row: Dict[str, object]) -> None:
        new_file = not self.path.exists()
        with self.path.open("a", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=CASE_FIELDS, quoting=csv.QUOTE_MINIMAL)
            if new_file:
                writer.writeheader()
            writer.writerow({k: row.get(k, "") for k in CASE_FIELDS})
            f.flush()
            os.fsync(f.fileno())

    def rewrite_sorted(self, order: Sequence[str]) -> None:
        """Rewrite ``cases.csv`` in case order (atomic replace), so the file does not depend on who finished first."""
        rank = {case_id: i for i, case_id in enumerate(order)}
        rows = sorted(self.rows(), key=lambda r: rank.get(r["case_id"], len(rank)))
        tmp = self.path.with_suffix(".csv.tmp")
        write_csv(tmp, CASE_FIELDS, rows)
        os.replace(tmp, self.path)


def write_csv(path: Path, fields: Sequence[str], rows: Iterable[Dict[str, object]]) -> None:
    with Path(path).open("w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(fields))
        writer.writeheader()
        for row in rows:
            writer.writerow({k: row.get(k, "") for k in fields})
