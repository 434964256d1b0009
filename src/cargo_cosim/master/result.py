"""What a run returns: the recorded time series, and the error if the run stopped midway."""

from __future__ import annotations

import csv
from dataclasses import dataclass, field
from pathlib import Path
from typing import Dict, Optional, Tuple

import numpy as np

from ..errors import SimulationError


@dataclass(frozen=True)
class SimulationResult:
    """Rows are output points: ``values[i, j]`` is ``names[j]`` at ``time_s[i]``.

    ``error`` is set when the run stopped midway (an FMU returned error/discard/fatal, or initialization did not
    settle); the rows recorded before the failure are kept. ``snapshot`` holds the values named in
    ``SimulationSettings.snapshot`` as read right after initialization. ``algorithm`` and ``step_size_s`` are the
    resolved settings; ``step_order`` the component names in stepping order; ``wall_time_s`` the whole run,
    ``loop_wall_time_s`` the stepping loop alone (what a per-step cost is computed from); ``loop_source`` the
    generated loop (the exact per-step FMI call sequence, for benchmarks that replicate it), ``loop_backend``
    "native" or "python" (:class:`~cargo_cosim.master.settings.LoopBackend`).
    """

    time_s: np.ndarray
    names: Tuple[str, ...]
    values: np.ndarray
    units: Tuple[Optional[str], ...]
    error: Optional[str] = None
    snapshot: Dict[str, float] = field(default_factory=dict)
    start_time_s: float = 0.0
    stop_time_s: float = 0.0
    step_size_s: float = 0.0
    algorithm: str = ""
    step_order: Tuple[str, ...] = ()
    n_steps_done: int = 0
    wall_time_s: float = 0.0
    loop_wall_time_s: float = 0.0
    loop_source: str = ""
    loop_backend: str = ""

    def column(self, name: str) -> np.ndarray:
        """The time series of ``name`` (``component.variable``); KeyError naming the known columns."""
        try:
            return self.values[:, self.names.index(name)]
        except ValueError:
            raise KeyError(f"{name!r} is not recorded (recorded: {', '.join(self.names)})") from None

    def unit(self, name: str) -> Optional[str]:
        return self.units[self.names.index(name)]

    def raise_if_failed(self) -> "SimulationResult":
        if self.error is not None:
            raise SimulationError(self.error)
        return self

    def select(self, names) -> "SimulationResult":
        """A result with only ``names`` (in that order)."""
        idx = [self.names.index(n) for n in names]
        return SimulationResult(
            time_s=self.time_s, names=tuple(names), values=self.values[:, idx],
            units=tuple(self.units[i] for i in idx), error=self.error, snapshot=dict(self.snapshot),
            start_time_s=self.start_time_s, stop_time_s=self.stop_time_s, step_size_s=self.step_size_s,
            algorithm=self.algorithm, step_order=self.step_order, n_steps_done=self.n_steps_done,
            wall_time_s=self.wall_time_s, loop_wall_time_s=self.loop_wall_time_s, loop_source=self.loop_source,
            loop_backend=self.loop_backend,
        )

    def write_csv(self, path: Path) -> None:
        """Comma separated, quoted header ``"time","road.z",...``, shortest round-trip float text."""
        with open(path, "w", newline="", encoding="utf-8") as handle:
            writer = csv.writer(handle, quoting=csv.QUOTE_NONE, lineterminator="\n", escapechar="\\")
            handle.write(",".join('"' + n.replace('"', '""') + '"' for n in ("time",) + self.names) + "\n")
            for t, row in zip(self.time_s.tolist(), self.values.tolist()):
                writer.writerow([repr(t)] + [repr(v) for v in row])
