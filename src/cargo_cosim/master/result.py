"""What a run returns: the recorded time series, and why the run stopped midway if it did (:class:`RunFailure`)."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Dict, Iterator, List, Optional, Sequence, Tuple, Union

if TYPE_CHECKING:
    from .sinks import Column

import numpy as np

from ..errors import SimulationError
from .component import Status

_INTEGER_TYPES = ("Integer", "Enumeration")
# FMI 3.0 Int64 (which also carries UInt32) and UInt64: exact in ``integers``, rounded in ``values``
_WIDE_DTYPES = {"Int64": np.int64, "UInt64": np.uint64}


@dataclass(frozen=True)
class RunFailure:
    """Why a run stopped midway; ``str()`` is the one line the command line prints.

    A failing call of a component (a status above ``Status.WARNING`` from a get, set or doStep): ``component``
    (its name), ``call`` (``fmi2DoStep``, ``fmi3DoStep``, ``fmi2Get``, ...), ``status`` (a :class:`Status`, or the
    int the component returned when it is none of the standard's values), ``time_s`` (the communication point
    the call belongs to), ``message`` (the component's last warning or error message, "" if none) and
    ``fmu_log`` (its recent warning and error messages, oldest first). Any other failure (a life-cycle call that
    failed, initialization that does not settle, a diverging value): ``message`` is the whole text and the call
    fields are None.
    """

    message: str
    component: Optional[str] = None
    call: Optional[str] = None
    status: Optional[Union[Status, int]] = None
    time_s: Optional[float] = None
    fmu_log: Tuple[str, ...] = ()

    def __str__(self) -> str:
        if self.call is None or self.status is None:
            return self.message
        text = (f"component {self.component!r}: {self.call} at t = {self.time_s!r} s returned "
                f"{Status.label(int(self.status))} (status {int(self.status)})")
        return text + (f": {self.message}" if self.message else "")

    @staticmethod
    def status_of(code: int) -> Union[Status, int]:
        """``code`` as a :class:`Status`, or the int itself when it is none of the standard's values."""
        try:
            return Status(code)
        except ValueError:
            return int(code)


@dataclass(frozen=True)
class SimulationResult:
    """Rows are output points: ``values[i, j]`` is ``names[j]`` at ``time_s[i]``.

    ``failure`` (:class:`RunFailure`) is set when the run stopped midway (an FMU returned error/discard/fatal, or
    initialization did not settle); the rows recorded before the failure are kept; ``error`` is its text.
    ``snapshot`` holds the values named in ``SimulationSettings.snapshot`` as read right after initialization.
    ``algorithm`` and ``step_size_s`` are the resolved settings; ``step_order`` the component names in stepping
    order; ``wall_time_s`` the whole run, ``loop_wall_time_s`` the stepping loop alone (what a per-step cost is
    computed from); ``loop_note`` why the native loop was not used when it could have been asked for (empty
    otherwise; which loop ran and its program: ``simulate(..., on_loop=...)``).

    Types: ``types[j]`` is the master type of ``names[j]`` ("Real", "Integer", "Boolean", "Enumeration",
    "String", and FMI 3.0's "Int64" (Int64 and UInt32 variables) and "UInt64"). ``values`` is float64:
    Integer/Boolean/Enumeration values are exact in it (32-bit); an Int64/UInt64 column holds its values rounded
    to the nearest double there (exact only up to 2^53) and exactly in ``integers[name]`` (numpy int64 / uint64,
    one per row); a String column holds NaN there and its text is in ``strings[name]`` (one str per row).
    :meth:`column` gives each column in its own type (float64, int64, uint64, bool or str objects), exact.
    Termination: ``terminated_by`` names the component that ended the run the FMI way (fmi2Terminated) and
    ``terminated_at_s`` its last row's time; the run is then complete, not failed. ``notes``: one-line remarks
    about the run's settings (e.g. where the step size came from).

    ``n_rows`` rows were recorded, the last at ``end_time_s`` (None without rows); the arrays hold them when the
    run kept its rows in memory (the default of :func:`~cargo_cosim.master.simulate`), and are empty when they were
    streamed to sinks. ``interrupted`` names the signal (``SIGINT``, ...) when a stop request ended the run early;
    ``columns`` describe the recorded columns (type, unit, description).
    """

    time_s: np.ndarray
    names: Tuple[str, ...]
    values: np.ndarray
    units: Tuple[Optional[str], ...]
    failure: Optional[RunFailure] = None
    snapshot: Dict[str, float] = field(default_factory=dict)
    start_time_s: float = 0.0
    stop_time_s: float = 0.0
    step_size_s: float = 0.0
    algorithm: str = ""
    step_order: Tuple[str, ...] = ()
    n_steps_done: int = 0
    wall_time_s: float = 0.0
    loop_wall_time_s: float = 0.0
    loop_note: str = ""
    types: Tuple[str, ...] = ()
    strings: Dict[str, Tuple[str, ...]] = field(default_factory=dict)
    terminated_by: Optional[str] = None
    terminated_at_s: Optional[float] = None
    notes: Tuple[str, ...] = ()
    n_rows: int = 0
    end_time_s: Optional[float] = None
    interrupted: Optional[str] = None
    columns: Tuple[Column, ...] = ()
    integers: Dict[str, np.ndarray] = field(default_factory=dict)

    @property
    def error(self) -> Optional[str]:
        """The failure's one-line text, None when the run did not fail."""
        return None if self.failure is None else str(self.failure)

    def type_of(self, name: str) -> str:
        """The FMI type of column ``name`` ("Real" when the result carries no types)."""
        j = self._index(name)
        return self.types[j] if self.types else "Real"

    def _index(self, name: str) -> int:
        try:
            return self.names.index(name)
        except ValueError:
            raise KeyError(f"{name!r} is not recorded (recorded: {', '.join(self.names)})") from None

    def column(self, name: str) -> np.ndarray:
        """The time series of ``name`` (``component.variable``) in its own type: float64 for Real, int64 for
        Integer/Enumeration/Int64, uint64 for UInt64 (exact, from ``integers``), bool for Boolean, an object array
        of str for String; KeyError naming the known columns."""
        j = self._index(name)
        kind = self.types[j] if self.types else "Real"
        if kind == "String":
            return np.array(self.strings[name], dtype=object)
        if kind in _WIDE_DTYPES:
            exact = self.integers.get(name)
            if exact is not None:
                return exact
            # a result made without exact values (streamed, or built by hand): what the doubles hold
            with np.errstate(invalid="ignore"):
                return self.values[:, j].astype(_WIDE_DTYPES[kind])
        col = self.values[:, j]
        if kind in _INTEGER_TYPES:
            return col.astype(np.int64)
        if kind == "Boolean":
            return np.asarray(col != 0.0)
        return col

    def cell_texts(self, row: int) -> Tuple[str, ...]:
        """Row ``row`` as CSV cells: time and Real as shortest round-trip float text, Integer/Boolean/Enumeration
        as integers (``97``, ``1``), Int64/UInt64 as their exact integers (``9007199254740993``), String quoted
        (``"text"``, inner quotes doubled, RFC 4180)."""
        return next(self._rows_as_text(row, row + 1))

    def _rows_as_text(self, first: int, stop: int) -> Iterator[Tuple[str, ...]]:
        formats: List[Tuple[str, Optional[Tuple[str, ...]]]] = []
        exact: Dict[int, np.ndarray] = {}
        for j, name in enumerate(self.names):
            kind = self.types[j] if self.types else "Real"
            if kind == "String":
                formats.append(("s", self.strings[name]))
            elif kind in _WIDE_DTYPES:
                formats.append(("w", None))
                exact[j] = self.column(name)
            elif kind in _INTEGER_TYPES or kind == "Boolean":
                formats.append(("i", None))
            else:
                formats.append(("r", None))
        for row in range(first, stop):
            values = self.values[row].tolist()
            cells = [repr(float(self.time_s[row]))]
            for j, ((how, texts), v) in enumerate(zip(formats, values)):
                if how == "s" and texts is not None:
                    cells.append('"' + texts[row].replace('"', '""') + '"')
                elif how == "w":
                    cells.append(str(int(exact[j][row])))
                elif how == "i" and v == v and abs(v) != float("inf"):
                    cells.append(str(int(v)))
                else:
                    cells.append(repr(v))
            yield tuple(cells)

    def raise_if_failed(self) -> "SimulationResult":
        if self.failure is not None:
            raise SimulationError(str(self.failure))
        return self

    def select(self, names: Sequence[str]) -> "SimulationResult":
        """A result with only ``names`` (in that order)."""
        idx = [self._index(n) for n in names]
        return SimulationResult(
            time_s=self.time_s, names=tuple(names), values=self.values[:, idx],
            units=tuple(self.units[i] for i in idx), failure=self.failure, snapshot=dict(self.snapshot),
            start_time_s=self.start_time_s, stop_time_s=self.stop_time_s, step_size_s=self.step_size_s,
            algorithm=self.algorithm, step_order=self.step_order, n_steps_done=self.n_steps_done,
            wall_time_s=self.wall_time_s, loop_wall_time_s=self.loop_wall_time_s, loop_note=self.loop_note,
            types=tuple(self.types[i] for i in idx) if self.types else (),
            strings={n: self.strings[n] for n in names if n in self.strings},
            integers={n: self.integers[n] for n in names if n in self.integers},
            terminated_by=self.terminated_by, terminated_at_s=self.terminated_at_s, notes=self.notes,
            n_rows=self.n_rows, end_time_s=self.end_time_s, interrupted=self.interrupted,
            columns=tuple(self.columns[i] for i in idx) if self.columns else (),
        )

    def write_csv(self, path: Path) -> None:
        """The rows as CSV at ``path`` (the format of :mod:`cargo_cosim.master.csv_sink`: quoted header
        ``"time","road.z",...``; cells as :meth:`cell_texts`), written to ``path.partial`` and renamed."""
        from .csv_sink import CsvSink  # noqa: PLC0415 - the CSV writer only when asked
        from .sinks import Column, Outcome  # noqa: PLC0415 - the CSV writer only when asked

        columns = self.columns or tuple(
            Column(n, self.types[j] if self.types else "Real", u)
            for j, (n, u) in enumerate(zip(self.names, self.units)))
        text_columns = [j for j, c in enumerate(columns) if c.type == "String"]
        wide = {j: self.column(self.names[j]) for j, c in enumerate(columns) if c.is_wide}
        sink = CsvSink(Path(path))
        sink.open(columns)
        for start in range(0, len(self.time_s), 65536):
            stop = min(start + 65536, len(self.time_s))
            text: Dict[int, Sequence[str]] = {j: self.strings[self.names[j]][start:stop] for j in text_columns}
            sink.write(self.time_s[start:stop], self.values[start:stop], text or None,
                       {j: exact[start:stop] for j, exact in wide.items()} or None)
        sink.close(Outcome(len(self.time_s), self.error, self.interrupted))
