"""The summary computed on the fly: sinks (:mod:`cargo_cosim.master.sinks`) that see every block of rows once and
keep only running values, so the statistics and the verdict of a run of any length need no rows in memory.

The arithmetic does not depend on how the rows are cut into blocks (tested), and the array functions of
:mod:`cargo_cosim.report.summary` are these accumulators fed with one block, so streamed and in-memory runs
report identical numbers:

- min / max: exact (running minimum and maximum of the finite values).
- RMS ``sqrt(sum(x^2) / n)`` over the finite values: the sum of squares is accumulated strictly in row order
  (``numpy.add.accumulate``), the same additions whatever the block size (relative error below n x 1.1e-16 for
  n rows, ~1e-13 typically for a million rows: far below the 5 digits printed; extended precision would cost
  several times as much per row).
- tension extrema and their times, the largest cargo-platform displacement, 6-DOF extents: the first row (and
  rope) where the running extremum is reached, as ``nanargmax`` of the whole series would find it.
- flag episodes: an episode starting at row i and ending at row j (sample and hold) lasts ``t[j+1] - t[i]``
  (``t[j] - t[i]`` at the end of the data); the durations are added in order.
- non-finite values in the columns the verdict uses are counted: such a run is never SECURE.
"""

from __future__ import annotations

from typing import Dict, List, Optional, Sequence

import numpy as np

from ..master.sinks import Column, Outcome
from .summary import (
    N_ROPES,
    SECURING_6DOF_EXTENTS,
    SECURING_6DOF_FLAGS,
    Episodes,
    OutputStats,
    SecuringVerdict,
)


class StatisticsSink:
    """min, max, RMS of every column over its finite values (:func:`cargo_cosim.report.summary.output_statistics`)."""

    def __init__(self) -> None:
        self.columns: Sequence[Column] = ()

    def open(self, columns: Sequence[Column]) -> None:
        self.columns = tuple(columns)
        m = len(columns)
        self._n = np.zeros(m, dtype=np.int64)
        self._sum_sq = np.zeros(m)
        self._min = np.full(m, np.inf)
        self._max = np.full(m, -np.inf)

    def write(self, time_s: np.ndarray, values: np.ndarray, text=None) -> None:
        if not len(values):
            return
        squares = np.empty((len(values) + 1, values.shape[1]))
        squares[0] = self._sum_sq
        if np.isfinite(values).all():  # (the usual case: a diverged run has ended at its first bad row)
            self._n += len(values)
            np.multiply(values, values, out=squares[1:])
            low, high = values.min(axis=0), values.max(axis=0)
        else:
            finite = np.isfinite(values)
            self._n += finite.sum(axis=0)
            squares[1:] = np.where(finite, values * values, 0.0)  # adding 0.0 leaves a sum unchanged
            low = np.where(finite, values, np.inf).min(axis=0)
            high = np.where(finite, values, -np.inf).max(axis=0)
        self._sum_sq = np.add.accumulate(squares, axis=0)[-1]
        self._min = np.minimum(self._min, low)
        self._max = np.maximum(self._max, high)

    def flush(self) -> None:
        pass

    def close(self, outcome: Outcome) -> None:
        pass

    def statistics(self) -> List[OutputStats]:
        out = []
        for j, col in enumerate(self.columns):
            if self._n[j] == 0:
                out.append(OutputStats(col.name, col.unit, float("nan"), float("nan"), float("nan"), col.type))
            else:
                rms = float(np.sqrt(self._sum_sq[j] / self._n[j]))
                out.append(OutputStats(col.name, col.unit, float(self._min[j]), float(self._max[j]), rms, col.type))
        return out


class EpisodeCounter:
    """Runs of true samples of one flag (module doc)."""

    def __init__(self) -> None:
        self.count = 0
        self.total_s = 0.0
        self.first_time_s: Optional[float] = None
        self._open_since: Optional[float] = None  # start time of the episode still running at the block's end
        self._last_time: Optional[float] = None

    def update(self, time_s: np.ndarray, flag: np.ndarray) -> None:
        if not len(time_s):
            return
        on = np.asarray(flag) > 0.5
        before = np.concatenate(([self._open_since is not None], on[:-1]))
        starts = np.flatnonzero(on & ~before)
        ends = np.flatnonzero(~on & before)  # the first false row after an episode: its end time
        start_times = time_s[starts]
        if self._open_since is not None:
            start_times = np.concatenate(([self._open_since], start_times))
        n_closed = len(ends)
        durations = time_s[ends] - start_times[:n_closed]
        if len(durations):
            self.total_s = float(np.add.accumulate(np.concatenate(([self.total_s], durations)))[-1])
        if self.first_time_s is None and len(starts):
            self.first_time_s = float(time_s[starts[0]])
        self.count += len(starts)
        self._open_since = float(start_times[n_closed]) if len(start_times) > n_closed else None
        self._last_time = float(time_s[-1])

    def episodes(self) -> Episodes:
        total = self.total_s
        if self._open_since is not None:  # the run ends inside an episode: it lasts until the last row
            total = total + (self._last_time - self._open_since)
        if not self.count:
            return Episodes(0, 0.0, None)
        return Episodes(self.count, total, self.first_time_s)


class _Extremum:
    """The first (row, index) where the largest (``sign`` +1) or smallest (-1) value of a series is reached."""

    def __init__(self, sign: float) -> None:
        self.sign = sign
        self.value: Optional[float] = None
        self.time_s: Optional[float] = None
        self.index = 0

    def update(self, time_s: np.ndarray, values: np.ndarray) -> None:
        """``values`` shape (n,) or (n, k); NaN left out."""
        v = values.reshape(len(values), -1) * self.sign
        if not len(v) or np.isnan(v).all():
            return
        flat = int(np.nanargmax(v))
        row, index = divmod(flat, v.shape[1])
        best = float(v[row, index])
        if self.value is None or best > self.value * self.sign:
            self.value, self.time_s, self.index = best * self.sign, float(time_s[row]), index


class SecuringVerdictSink:
    """The cargo-securing verdict of ``component`` (:func:`cargo_cosim.report.summary.securing_verdict`)."""

    def __init__(self, component: str, platform: Optional[str] = None) -> None:
        self.component, self.platform = component, platform

    def open(self, columns: Sequence[Column]) -> None:
        index = {c.name: j for j, c in enumerate(columns)}
        c = self.component

        def at(name: str) -> Optional[int]:
            return index.get(f"{c}.{name}")

        self._tensions = [index[f"{c}.tension_{i}"] for i in range(1, N_ROPES + 1)]
        self._z_cargo = index[f"{c}.z_cargo"]
        self._platform = index.get(self.platform or f"{c}.z_platform")
        self._flags: Dict[str, int] = {"slack": index[f"{c}.slack"], "overload": index[f"{c}.overload"]}
        self._flags.update({f: at(f) for f in SECURING_6DOF_FLAGS if at(f) is not None})
        self._extents = {e: at(e) for e in SECURING_6DOF_EXTENTS if at(e) is not None}
        used = self._tensions + [self._z_cargo] + list(self._flags.values()) + list(self._extents.values())
        self._used = np.array(used + ([self._platform] if self._platform is not None else []), dtype=np.intp)
        self._max, self._min, self._rel = _Extremum(1.0), _Extremum(-1.0), _Extremum(1.0)
        self._extent_max = {e: _Extremum(1.0) for e in self._extents}
        self._episodes = {f: EpisodeCounter() for f in self._flags}
        self.non_finite = 0
        self.n_rows = 0
        self.end_time_s: Optional[float] = None

    def write(self, time_s: np.ndarray, values: np.ndarray, text=None) -> None:
        if not len(time_s):
            return
        self.non_finite += int((~np.isfinite(values[:, self._used])).sum())
        tensions = values[:, self._tensions]
        self._max.update(time_s, tensions)
        self._min.update(time_s, tensions)
        if self._platform is not None:
            self._rel.update(time_s, np.abs(values[:, self._z_cargo] - values[:, self._platform]))
        for name, j in self._extents.items():
            self._extent_max[name].update(time_s, values[:, j])
        for name, j in self._flags.items():
            self._episodes[name].update(time_s, values[:, j])
        self.n_rows += len(time_s)
        self.end_time_s = float(time_s[-1])

    def flush(self) -> None:
        pass

    def close(self, outcome: Outcome) -> None:
        pass

    def verdict(self, snapshot: Dict[str, float], stop_time_s: Optional[float] = None) -> Optional[SecuringVerdict]:
        """The verdict (None without rows); ``stop_time_s``: the planned end (a shorter run is partial)."""
        if not self.n_rows or self._max.value is None:
            return None
        c = self.component
        episodes = {name: counter.episodes() for name, counter in self._episodes.items()}
        return SecuringVerdict(
            component=c,
            max_tension_N=self._max.value, max_tension_rope=self._max.index + 1, max_tension_time_s=self._max.time_s,
            min_tension_N=self._min.value, min_tension_rope=self._min.index + 1, min_tension_time_s=self._min.time_s,
            strength_N=snapshot.get(f"{c}.strength"), required_tension_N=snapshot.get(f"{c}.required_tension"),
            slack=episodes["slack"], overload=episodes["overload"],
            max_relative_displacement_m=self._rel.value, max_relative_displacement_time_s=self._rel.time_s,
            sliding=episodes.get("sliding"), tipping=episodes.get("tipping"), lift_off=episodes.get("lift_off"),
            max_sliding_distance_m=self._extent_value("sliding_distance"), max_lift_m=self._extent_value("lift_max"),
            a_sliding_longitudinal_m_per_s2=snapshot.get(f"{c}.a_sliding_longitudinal"),
            a_sliding_lateral_m_per_s2=snapshot.get(f"{c}.a_sliding_lateral"),
            a_tipping_lateral_m_per_s2=snapshot.get(f"{c}.a_tipping_lateral"),
            non_finite_values=self.non_finite, end_time_s=self.end_time_s, stop_time_s=stop_time_s,
        )

    def _extent_value(self, name: str) -> Optional[float]:
        ext = self._extent_max.get(name)
        if ext is None:
            return None
        return ext.value if ext.value is not None else float("nan")
