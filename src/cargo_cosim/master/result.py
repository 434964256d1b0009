"""What a run returns: the recorded time series, and the error if the run stopped midway."""

from __future__ import annotations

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

    ``n_rows`` rows were recorded, the last at ``end_time_s`` (None without rows); the arrays hold them when the
    run kept its rows in memory (the default of :func:`~cargo_cosim.master.simulate`), and are empty when they were
    streamed to sinks. ``interrupted`` names the signal (``SIGINT``, ...) when a stop request ended the run early;
    ``columns`` describe the recorded columns (type, unit, description).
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
    n_rows: int = 0
    end_time_s: Optional[float] = None
    interrupted: Optional[str] = None
    columns: Tuple = ()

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
            loop_backend=self.loop_backend, n_rows=self.n_rows, end_time_s=self.end_time_s,
            interrupted=self.interrupted, columns=tuple(self.columns[i] for i in idx) if self.columns else (),
        )

    def write_csv(self, path: Path) -> None:
        """The rows as CSV at ``path`` (the format of :mod:`cargo_cosim.master.csv_sink`: quoted header
        ``"time","road.z",...``, shortest round-trip float text, Integer/Boolean columns as integers), written to
        ``path.partial`` and renamed."""
        from .csv_sink import CsvSink
        from .sinks import Column, Outcome

        columns = self.columns or tuple(Column(n, "Real", u) for n, u in zip(self.names, self.units))
        sink = CsvSink(Path(path))
        sink.open(columns)
        for start in range(0, len(self.time_s), 65536):
            sink.write(self.time_s[start:start + 65536], self.values[start:start + 65536])
        sink.close(Outcome(len(self.time_s), self.error, self.interrupted))
