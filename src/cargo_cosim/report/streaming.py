"""The summary computed on the fly: sinks (:mod:`cargo_cosim.master.sinks`) and accumulators that see every block
of rows once and keep only running values, so the statistics (and the verdicts that post-processors build on these
accumulators, e.g. :mod:`cargo_cosim.cargo.verdict`) of a run of any length need no rows in memory.

The arithmetic does not depend on how the rows are cut into blocks (tested), and the array functions here
(:func:`output_statistics`, :func:`flag_episodes`) are these accumulators fed with one block, so streamed and
in-memory runs report identical numbers:

- min / max: exact (running minimum and maximum of the finite values).
- RMS ``sqrt(sum(x^2) / n)`` over the finite values: the sum of squares is accumulated strictly in row order
  (``numpy.add.accumulate``), the same additions whatever the block size (relative error below n x 1.1e-16 for
  n rows, ~1e-13 typically for a million rows: far below the 5 digits printed; extended precision would cost
  several times as much per row).
- extrema and their times (:class:`Extremum`): the first row (and column) where the running extremum is reached,
  as ``nanargmax`` of the whole series would find it.
- flag episodes: an episode starting at row i and ending at row j (sample and hold) lasts ``t[j+1] - t[i]``
  (``t[j] - t[i]`` at the end of the data); the durations are added in order.
"""

from __future__ import annotations

from typing import List, Optional, Sequence

import numpy as np

from ..master.sinks import Column, Outcome
from .summary import Episodes, OutputStats


class StatisticsSink:
    """min, max, RMS of every column over its finite values (:func:`output_statistics`)."""

    def __init__(self) -> None:
        self.columns: Sequence[Column] = ()

    def open(self, columns: Sequence[Column]) -> None:
        self.columns = tuple(columns)
        m = len(columns)
        self._n = np.zeros(m, dtype=np.int64)
        self._sum_sq = np.zeros(m)
        self._min = np.full(m, np.inf)
        self._max = np.full(m, -np.inf)

    def write(self, time_s: np.ndarray, values: np.ndarray, text=None, integers=None) -> None:
        # (statistics of Int64/UInt64 columns are computed on their doubles: min, max and RMS are floats anyway)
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


class Extremum:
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


def output_statistics(time_s: np.ndarray, names: Sequence[str], values: np.ndarray,
                      units: Sequence[Optional[str]]) -> List[OutputStats]:
    """min, max and RMS (root mean square over the recorded rows, sqrt(mean(x^2))) of every column, over its
    finite values: :class:`StatisticsSink` fed with the whole array (so a streamed run reports the same numbers)."""
    sink = StatisticsSink()
    sink.open([Column(n, "Real", u) for n, u in zip(names, units)])
    sink.write(np.asarray(time_s, dtype=float), np.asarray(values, dtype=float).reshape(len(time_s), len(names)))
    return sink.statistics()


def flag_episodes(time_s: np.ndarray, flag: np.ndarray) -> Episodes:
    """Runs of true rows, their total sample-and-hold duration and the time of the first one
    (:mod:`cargo_cosim.report.summary`)."""
    counter = EpisodeCounter()
    counter.update(np.asarray(time_s, dtype=float), np.asarray(flag, dtype=float))
    return counter.episodes()
