"""Per-case stability metrics from a recorded co-simulation result.

Works on plain arrays (time, column names ``component.variable``, values) so it applies to any system whose cargo
component exposes the CargoSecuring outputs (``utilization``, ``slack``, ``overload``, ``z_cargo``) and whose vehicle
exposes ``z_platform`` / ``a_platform``; the 6-DOF cargo adds ``sliding`` and ``tipping``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Dict, Optional, Sequence

import numpy as np

from ..errors import UserInputError


@dataclass(frozen=True)
class CaseMetrics:
    """What a planner needs from one case. Durations in s, displacements in m, accelerations in m/s2."""

    max_utilization: float
    slack_time_s: float
    overload_events: int
    max_cargo_platform_displacement_m: float
    max_platform_acceleration_m_per_s2: float
    sliding: Optional[bool] = None
    tipping: Optional[bool] = None

    def as_row(self) -> Dict[str, object]:
        return {
            "max_utilization": self.max_utilization,
            "slack_time_s": self.slack_time_s,
            "overload_events": self.overload_events,
            "max_cargo_platform_displacement_m": self.max_cargo_platform_displacement_m,
            "max_platform_acceleration_m_per_s2": self.max_platform_acceleration_m_per_s2,
            "sliding": "" if self.sliding is None else int(self.sliding),
            "tipping": "" if self.tipping is None else int(self.tipping),
        }


METRIC_FIELDS = tuple(CaseMetrics.__dataclass_fields__)


def _find(names: Sequence[str], variable: str, exclude_component: Optional[str] = None) -> Optional[int]:
    for i, name in enumerate(names):
        component, _, var = name.rpartition(".")
        if var == variable and component != exclude_component:
            return i
    return None


def true_duration_s(time_s: np.ndarray, flag: np.ndarray) -> float:
    """Total time a sampled flag is true, each sample holding until the next (zero-order hold)."""
    if len(time_s) < 2:
        return 0.0
    dt = np.diff(time_s)
    return float(np.sum(dt[np.asarray(flag[:-1], dtype=bool)]))


def rising_edges(flag: np.ndarray) -> int:
    """Number of false->true transitions, counting a flag already true at the first sample as one episode."""
    f = np.asarray(flag, dtype=bool)
    if f.size == 0:
        return 0
    return int(f[0]) + int(np.count_nonzero(f[1:] & ~f[:-1]))


def case_metrics(time_s: np.ndarray, names: Sequence[str], values: np.ndarray) -> CaseMetrics:
    """Compute :class:`CaseMetrics` from recorded columns; raise UserInputError if the system has no cargo outputs."""
    names = list(names)
    i_util = _find(names, "utilization")
    if i_util is None:
        raise UserInputError(
            "the system records no cargo-securing output 'utilization': the envelope needs a CargoSecuring component"
        )
    cargo = names[i_util].rpartition(".")[0]
    col = lambda i: values[:, i]  # noqa: E731 - tiny local accessor
    i_slack = _find(names, "slack")
    i_over = _find(names, "overload")
    i_zc = _find(names, "z_cargo")
    i_zp = _find(names, "z_platform", exclude_component=cargo)
    if i_zp is None:
        i_zp = _find(names, "z_platform")
    i_ap = _find(names, "a_platform")
    i_slide = _find(names, "sliding")
    i_tip = _find(names, "tipping")

    rel = np.abs(col(i_zc) - col(i_zp)) if (i_zc is not None and i_zp is not None) else np.array([np.nan])
    return CaseMetrics(
        max_utilization=float(np.max(col(i_util))),
        slack_time_s=true_duration_s(time_s, col(i_slack)) if i_slack is not None else 0.0,
        overload_events=rising_edges(col(i_over)) if i_over is not None else 0,
        max_cargo_platform_displacement_m=float(np.max(rel)),
        max_platform_acceleration_m_per_s2=float(np.max(np.abs(col(i_ap)))) if i_ap is not None else float("nan"),
        sliding=bool(np.any(col(i_slide) > 0.5)) if i_slide is not None else None,
        tipping=bool(np.any(col(i_tip) > 0.5)) if i_tip is not None else None,
    )
