"""The end-of-run summary of any system: min/max/RMS of every recorded output, and flag episodes.

Episodes of a flag are runs of consecutive rows where it is true; with the recorded rows taken as sample-and-hold,
an episode starting at row i and ending at row j lasts ``t[j+1] - t[i]`` (``t[j] - t[i]`` at the end of the run),
so the durations are resolved to the output interval. The numbers are computed on the fly by the sinks of
:mod:`cargo_cosim.report.streaming` (which also has the whole-array forms, ``output_statistics`` and
``flag_episodes``); this module holds their results and how they are printed. What a kind of component adds
(the cargo-securing verdict) comes from its post-processor (:mod:`cargo_cosim.report.postprocess`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional, Sequence, Tuple


@dataclass(frozen=True)
class OutputStats:
    """min, max and RMS of one column; ``type`` its FMI type ("Real", "Integer", "Boolean", ...). For a Boolean
    the mean (the fraction of rows in which it is true) is what a reader wants, not the RMS: see ``on_fraction``."""

    name: str
    unit: Optional[str]
    min: float
    max: float
    rms: float
    type: str = "Real"

    @property
    def on_fraction(self) -> float:
        """Boolean: fraction of the rows with the value true (its values are 0 and 1, so mean = rms^2)."""
        return self.rms * self.rms


@dataclass(frozen=True)
class Episodes:
    count: int
    total_duration_s: float
    first_time_s: Optional[float]


def _stat_cells(s: OutputStats) -> Tuple[str, str, str]:
    """min, max and the third cell of a row: RMS for numbers, "on x % of rows" for a Boolean (its RMS would
    read as a magnitude), min/max of whole numbers without a decimal point."""
    if s.min != s.min:  # no finite value
        return "n/a", "n/a", "n/a"
    if s.type == "Boolean":
        return (str(bool(s.min)).lower(), str(bool(s.max)).lower(), f"on {100.0 * s.on_fraction:.3g} %")
    if s.type in ("Integer", "Enumeration"):
        return f"{s.min:.0f}", f"{s.max:.0f}", f"{s.rms:.5g}"
    return f"{s.min:.5g}", f"{s.max:.5g}", f"{s.rms:.5g}"


def format_statistics(stats: Sequence[OutputStats]) -> str:
    width = max([len(s.name) for s in stats] + [6])
    lines = [f"{'output':<{width}}  {'unit':<6} {'min':>12} {'max':>12} {'rms / on':>12}"]
    for s in stats:
        low, high, third = _stat_cells(s)
        lines.append(f"{s.name:<{width}}  {(s.unit or ''):<6} {low:>12} {high:>12} {third:>12}")
    return "\n".join(lines)


def episodes_text(name: str, e: Episodes) -> str:
    """``slack: none`` or ``slack: 2 episode(s), 0.5 s in total, first at t = 1.25 s``."""
    if not e.count:
        return f"{name}: none"
    return f"{name}: {e.count} episode(s), {e.total_duration_s:.4g} s in total, first at t = {e.first_time_s:.6g} s"
