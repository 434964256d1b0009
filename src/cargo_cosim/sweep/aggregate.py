"""Aggregate cases over road realizations into the envelope: one row per speed x road class.

P95 is ``numpy.percentile(..., 95)`` with linear interpolation over the seeds of a cell (with one seed it is that
seed's value). A cell is *safe* when P95 utilization < 1 and no seed had slack or an overload event.
"""

from __future__ import annotations

from collections import defaultdict
from typing import Dict, List, Sequence, Tuple

import numpy as np

ENVELOPE_FIELDS = (
    "speed_kmh", "road_class", "seeds_ok", "seeds_failed",
    "utilization_mean", "utilization_max", "utilization_p95",
    "slack_time_max_s", "overload_events_total",
    "max_cargo_platform_displacement_m", "max_platform_acceleration_m_per_s2",
    "sliding_any", "tipping_any", "safe",
)


def _floats(rows: Sequence[Dict[str, str]], key: str) -> np.ndarray:
    return np.array([float(r[key]) for r in rows if r.get(key, "") != ""], dtype=float)


def envelope_rows(case_rows: Sequence[Dict[str, str]]) -> List[Dict[str, object]]:
    """Group finished cases by (speed, class) in first-seen order and aggregate the metrics over seeds."""
    cells: Dict[Tuple[float, str], List[Dict[str, str]]] = defaultdict(list)
    for row in case_rows:
        cells[(float(row["speed_kmh"]), row["road_class"])].append(row)
    out = []
    for (speed, road_class), rows in sorted(cells.items(), key=lambda kv: (kv[0][1], kv[0][0])):
        ok = [r for r in rows if r["status"] == "ok"]
        util = _floats(ok, "max_utilization")
        slack = _floats(ok, "slack_time_s")
        overload = _floats(ok, "overload_events")
        flags = {k: [r[k] for r in ok if r.get(k, "") != ""] for k in ("sliding", "tipping")}
        p95 = float(np.percentile(util, 95)) if util.size else float("nan")
        row: Dict[str, object] = {
            "speed_kmh": speed,
            "road_class": road_class,
            "seeds_ok": len(ok),
            "seeds_failed": len(rows) - len(ok),
            "utilization_mean": float(np.mean(util)) if util.size else float("nan"),
            "utilization_max": float(np.max(util)) if util.size else float("nan"),
            "utilization_p95": p95,
            "slack_time_max_s": float(np.max(slack)) if slack.size else float("nan"),
            "overload_events_total": int(np.sum(overload)) if overload.size else 0,
            "max_cargo_platform_displacement_m": float(np.max(_floats(ok, "max_cargo_platform_displacement_m")))
            if ok else float("nan"),
            "max_platform_acceleration_m_per_s2": float(np.max(_floats(ok, "max_platform_acceleration_m_per_s2")))
            if ok else float("nan"),
            "sliding_any": int(any(v == "1" for v in flags["sliding"])) if flags["sliding"] else "",
            "tipping_any": int(any(v == "1" for v in flags["tipping"])) if flags["tipping"] else "",
        }
        row["safe"] = int(
            bool(ok) and len(ok) == len(rows) and p95 < 1.0
            and (slack.size == 0 or float(np.max(slack)) == 0.0)
            and row["overload_events_total"] == 0
            and row["sliding_any"] != 1 and row["tipping_any"] != 1
        )
        out.append(row)
    return out


def safe_speed_per_class(env_rows: Sequence[Dict[str, object]]) -> Dict[str, Dict[str, object]]:
    """Per class: the highest speed tried that is safe, and whether some slower speed was unsafe (non-monotonic)."""
    result: Dict[str, Dict[str, object]] = {}
    by_class: Dict[str, List[Dict[str, object]]] = defaultdict(list)
    for row in env_rows:
        by_class[str(row["road_class"])].append(row)
    for road_class, rows in by_class.items():
        rows = sorted(rows, key=lambda r: float(r["speed_kmh"]))
        safe = [float(r["speed_kmh"]) for r in rows if r["safe"] == 1]
        highest = max(safe) if safe else None
        unsafe_below = highest is not None and any(
            r["safe"] != 1 and float(r["speed_kmh"]) < highest for r in rows
        )
        result[road_class] = {"highest_safe_speed_kmh": highest, "unsafe_below": unsafe_below}
    return result
