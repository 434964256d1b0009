"""Check 7, the paper: every row of ``cargo-cosim paper-check`` within its documented tolerance, or documented.

Source: :func:`cargo_cosim.report.paper_check.paper_rows` (the lead's table: quantity, unit, paper, ours,
rel_diff, tolerance, status, note). A row passes when its status is ``reproduced`` (|rel_diff| <= its
tolerance), ``not reproducible`` with a reason in its note, or ``ours only`` (the paper states no number). It
fails when the paper's number is stated, a tolerance is documented, and ours is outside it, or when a "not
reproducible" row gives no reason.
"""

from __future__ import annotations

import math
from typing import List

from .rows import CheckRow

CHECK = "paper"
TOOL = "paper-check"


def paper_check_rows() -> List[CheckRow]:
    from ..report.paper_check import NOT_REPRODUCIBLE, OURS_ONLY, REPRODUCED, paper_rows

    rows: List[CheckRow] = []
    for p in paper_rows():
        status = p.status
        reference = math.nan if p.paper is None else float(p.paper)
        rel = p.rel_diff
        error = abs(rel) if rel is not None else 0.0
        if status == REPRODUCED:
            passed, tolerance, note = True, float(p.tolerance), p.note
        elif status == NOT_REPRODUCIBLE:
            passed, tolerance, note = bool(p.note.strip()), math.nan, f"not reproducible: {p.note}"
        elif status == OURS_ONLY:
            passed, tolerance, note = True, math.nan, f"ours only: {p.note}"
        else:
            passed, tolerance, note = False, float(p.tolerance), f"{status}: {p.note}"
        rows.append(CheckRow(CHECK, TOOL, p.quantity, float(p.ours), reference, error, tolerance, passed, p.unit,
                             "rel", note))
    return rows
