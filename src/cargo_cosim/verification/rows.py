"""One row of a verification table: a measured value against its reference, with the error and its tolerance."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Iterable, List, Sequence


@dataclass(frozen=True)
class CheckRow:
    """``passed`` is ``error <= tolerance`` (computed by the constructors below, never set by hand).

    ``error_kind`` says how ``error`` was formed: "abs" |value - reference| (in ``unit``), "rel"
    |value - reference| / |reference|, "range" max |a - b| / (max b - min b) over a series, "order" |p - p_ref|,
    "status" a yes/no check (value 1 = yes). ``note`` cites where the tolerance comes from.
    """

    check: str
    tool: str
    quantity: str
    value: float
    reference: float
    error: float
    tolerance: float
    passed: bool
    unit: str = ""
    error_kind: str = "abs"
    note: str = ""

    def as_dict(self) -> dict:
        return asdict(self)


def _finite_error(error: float) -> float:
    return error if math.isfinite(error) else math.inf


def abs_row(check: str, tool: str, quantity: str, value: float, reference: float, tolerance: float,
            unit: str = "", note: str = "") -> CheckRow:
    """Row with ``error = |value - reference|`` (same unit as the values)."""
    error = _finite_error(abs(float(value) - float(reference)))
    return CheckRow(check, tool, quantity, float(value), float(reference), error, float(tolerance),
                    error <= tolerance, unit, "abs", note)


def rel_row(check: str, tool: str, quantity: str, value: float, reference: float, tolerance: float,
            unit: str = "", note: str = "") -> CheckRow:
    """Row with ``error = |value - reference| / |reference|`` (inf when the reference is 0 and value is not)."""
    v, r = float(value), float(reference)
    if r == 0.0:
        error = 0.0 if v == 0.0 else math.inf
    else:
        error = _finite_error(abs(v - r) / abs(r))
    return CheckRow(check, tool, quantity, v, r, error, float(tolerance), error <= tolerance, unit, "rel", note)


def range_row(check: str, tool: str, quantity: str, max_abs_diff: float, signal_range: float, tolerance: float,
              unit: str = "", note: str = "") -> CheckRow:
    """Row for series equality: ``error = max|a - b| / range(b)``; value = max|a - b|, reference = range(b)."""
    d, r = float(max_abs_diff), float(signal_range)
    error = (0.0 if d == 0.0 else math.inf) if r == 0.0 else _finite_error(d / r)
    return CheckRow(check, tool, quantity, d, r, error, float(tolerance), error <= tolerance, unit, "range", note)


def order_row(check: str, tool: str, quantity: str, order: float, expected: float, tolerance: float,
              note: str = "") -> CheckRow:
    """Row for a fitted order of accuracy: ``error = |order - expected|``."""
    error = _finite_error(abs(float(order) - float(expected)))
    return CheckRow(check, tool, quantity, float(order), float(expected), error, float(tolerance),
                    error <= tolerance, "", "order", note)


def status_row(check: str, tool: str, quantity: str, ok: bool, note: str = "") -> CheckRow:
    """A yes/no row (e.g. "ran to the end", "documented as not reproducible"): value 1 = yes, reference 1."""
    return CheckRow(check, tool, quantity, 1.0 if ok else 0.0, 1.0, 0.0 if ok else 1.0, 0.0, bool(ok), "",
                    "status", note)


def failure_row(check: str, tool: str, quantity: str, reason: str) -> CheckRow:
    """A row for a check that could not be carried out (the reason goes in the note); it fails."""
    return CheckRow(check, tool, quantity, math.nan, math.nan, math.inf, 0.0, False, "", "status", reason)


def all_passed(rows: Iterable[CheckRow]) -> bool:
    rows = list(rows)
    return bool(rows) and all(r.passed for r in rows)


def failed(rows: Sequence[CheckRow]) -> List[CheckRow]:
    return [r for r in rows if not r.passed]


def format_rows(rows: Sequence[CheckRow]) -> str:
    """Plain-text table (for pytest output and the terminal)."""
    lines = [f"{'tool':28} {'quantity':44} {'value':>13} {'reference':>13} {'error':>10} {'tol':>9}  ok"]
    for r in rows:
        lines.append(f"{r.tool[:28]:28} {r.quantity[:44]:44} {r.value:13.6g} {r.reference:13.6g} "
                     f"{r.error:10.3g} {r.tolerance:9.3g}  {'yes' if r.passed else 'NO'}")
    return "\n".join(lines)
