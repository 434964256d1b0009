"""Write the verification report: ``DIR/report.md`` with one table per check and the figures beside it.

Table columns (issue 6): tool, quantity, value, reference, error, tolerance, pass. ``error`` is relative ("rel"),
absolute in the row's unit ("abs"), relative to the reference signal's range ("range"), a difference of orders
("order") or a yes/no ("status"); the kind is printed with the error. Figures are linked by relative path so
the folder can be moved as a whole. The header also says how each host records direct-feedthrough outputs
(:data:`FEEDTHROUGH_TEXT`), which decides what the third-party rows compare with.
"""

from __future__ import annotations

import math
import os
import platform
import sys
from datetime import datetime, timezone
from pathlib import Path
from typing import Iterable, List, Protocol, Sequence


class ReportRow(Protocol):
    """What a table row needs (``cargo_cosim.verification.rows.CheckRow`` is one): plain fields, so the report
    layer does not import the checks that produce them (only ``verification`` imports ``report``)."""

    @property
    def tool(self) -> str: ...
    @property
    def quantity(self) -> str: ...
    @property
    def value(self) -> float: ...
    @property
    def reference(self) -> float: ...
    @property
    def error(self) -> float: ...
    @property
    def tolerance(self) -> float: ...
    @property
    def passed(self) -> bool: ...
    @property
    def unit(self) -> str: ...
    @property
    def error_kind(self) -> str: ...
    @property
    def note(self) -> str: ...

#: How the hosts record an output with direct feedthrough (the header of every report; see
#: :mod:`cargo_cosim.verification.feedthrough`).
FEEDTHROUGH_TEXT = (
    "Outputs with direct feedthrough (`cargo.F_platform`, `tension_*`, `length_*`, `tension_max`, `utilization`, "
    "`vehicle.a_platform`): a row at t_k of run_ssp holds them as at t_k, read after the inputs of t_k are set; "
    "ecos records them the same way (after its connection transfer), libcosim and FMPy's simulate_ssp right "
    "after doStep, with the inputs of t_(k-1) still set. The coupling is the same in all of them. ecos is "
    "therefore compared with our raw rows, libcosim and FMPy with our rows rebuilt as stale from our own states "
    "(`verification.feedthrough.stale_feedthrough`), at the same tolerance; each such row's note says which."
)
KIND_TEXT = {"rel": "rel", "abs": "abs", "range": "/range", "order": "|dp|", "status": ""}


def _num(value: float) -> str:
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "-"
    if isinstance(value, float) and math.isinf(value):
        return "inf"
    return f"{value:.6g}"


def _escape(text: str) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def rows_table(rows: Sequence[ReportRow]) -> List[str]:
    """Markdown table lines for ``rows``."""
    lines = ["| tool | quantity | value | reference | error | tolerance | pass | note |",
             "|---|---|---:|---:|---:|---:|:---:|---|"]
    for r in rows:
        unit = f" {r.unit}" if r.unit and r.error_kind in ("abs",) else ""
        value_unit = f" {r.unit}" if r.unit and r.error_kind in ("abs", "rel") else ""
        kind = KIND_TEXT.get(r.error_kind, r.error_kind)
        error = "-" if r.error_kind == "status" else f"{_num(r.error)}{unit} {kind}".strip()
        tolerance = "-" if r.error_kind == "status" else f"{_num(r.tolerance)}{unit}"
        lines.append(f"| {_escape(r.tool)} | {_escape(r.quantity)} | {_num(r.value)}{value_unit} | "
                     f"{_num(r.reference)}{value_unit} | {error} | {tolerance} | "
                     f"{'pass' if r.passed else '**FAIL**'} | {_escape(r.note)} |")
    return lines


def write_report(out_dir: Path, sections: Iterable, ssp_path: Path, command: str) -> Path:
    """Write ``out_dir/report.md`` for ``sections`` (objects with key, title, description, rows, figures,
    details, wall_time_s) and return its path."""
    out_dir = Path(out_dir)
    sections = list(sections)
    rows = [r for s in sections for r in s.rows]
    n_fail = sum(not r.passed for r in rows)
    verdict = "ALL CHECKS PASS" if rows and n_fail == 0 else f"{n_fail} of {len(rows)} rows FAIL"
    lines = [
        "# cargo-cosim cross-tool verification report",
        "",
        f"- verdict: **{verdict}** ({len(rows)} rows in {len(sections)} sections)",
        f"- system: `{ssp_path}`",
        f"- command: `{command}`",
        f"- generated: {datetime.now(timezone.utc).strftime('%Y-%m-%d %H:%M:%S UTC')} on {platform.platform()}, "
        f"Python {sys.version.split()[0]}",
        "",
        "Error kinds: `rel` = |value - reference| / |reference|; `abs` = |value - reference| in the row's unit; "
        "`/range` = max |theirs - ours| / (max - min of the reference series), value = max |diff|, reference = "
        "range; `|dp|` = |fitted order - expected|.",
        "",
        FEEDTHROUGH_TEXT,
        "",
        "| section | rows | pass | fail | time |",
        "|---|---:|---:|---:|---:|",
    ]
    for s in sections:
        fails = sum(not r.passed for r in s.rows)
        lines.append(f"| {s.title} | {len(s.rows)} | {len(s.rows) - fails} | {fails} | {s.wall_time_s:.0f} s |")
    for s in sections:
        lines += ["", f"## {s.title}", "", s.description, ""]
        lines += rows_table(s.rows)
        if s.details:
            lines += [""] + [f"- {d}" if not d.startswith("```") else d for d in s.details]
        for key, path in sorted(s.figures.items()):
            rel = os.path.relpath(Path(path), out_dir)
            lines += ["", f"![{key}]({rel})"]
    lines.append("")
    report = out_dir / "report.md"
    report.write_text("\n".join(lines), encoding="utf-8")
    return report
