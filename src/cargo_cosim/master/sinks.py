"""Where recorded rows go: sinks that take the rows of a run block by block, in bounded memory.

DESIGN.md "Results as streams": the master keeps a fixed-size buffer of rows (:data:`BLOCK_ROWS`) and hands every
filled part of it to its sinks, in time order, so the memory a run needs does not grow with its length. A sink is
anything with

- ``open(columns)``: the recorded columns (:class:`Column`, in record order), once, before the first rows;
- ``write(time_s, values, text=None, integers=None)``: a block of rows, ``time_s`` shape (n,), ``values`` shape
  (n, len(columns)) float64 (Integer/Boolean values as whole floats, NaN for String columns, Int64/UInt64 values
  rounded to the nearest double); ``text`` maps the index of each String column to its n values (None when no
  String is recorded); ``integers`` maps the index of each Int64/UInt64 column to its n exact values (numpy int64
  / uint64: a double holds integers exactly only up to 2^53); the arrays are the master's buffer, valid only
  during the call (copy what you keep). :class:`Fanout` passes ``integers`` only when there are such columns, so
  a sink written for the three-argument form keeps working for every other system;
- ``flush()``: make the rows so far durable (a file sink hands them to the operating system), called at least
  once per second of wall time and at every failure;
- ``close(outcome)``: the run ended (:class:`Outcome`); called on every path, once.

:class:`MemorySink` keeps every row (what :func:`~cargo_cosim.master.simulate` returns as arrays),
:class:`DecimatedSink` keeps at most a given number of rows (every m-th, m doubling when full: for a figure of a
run of any length), :class:`Selected` passes a subset of the columns on, :class:`Fanout` several sinks as one.
File sinks: :mod:`cargo_cosim.master.csv_sink`, :mod:`cargo_cosim.master.mdf_sink`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Dict, List, Optional, Protocol, Sequence, Tuple

import numpy as np

#: rows in the master's buffer: 1024 rows of 27 columns are 221 KiB
BLOCK_ROWS = 1024

#: the column types whose values a double does not hold exactly, and the numpy type that does
WIDE_DTYPES: Dict[str, type] = {"Int64": np.int64, "UInt64": np.uint64}

Integers = Optional[Dict[int, np.ndarray]]
"""A block's exact Int64/UInt64 values: column index -> its n values (int64 / uint64), None when none."""


@dataclass(frozen=True)
class Column:
    """A recorded column: ``component.variable``, its type ("Real", "Integer", "Boolean", "Enumeration",
    "String", "Int64", "UInt64"), unit and description (from the modelDescription)."""

    name: str
    type: str = "Real"
    unit: Optional[str] = None
    description: str = ""

    @property
    def is_whole(self) -> bool:
        """Integer, Enumeration, Boolean, Int64 and UInt64 values: written as integers."""
        return self.type in ("Integer", "Enumeration", "Boolean", "Int64", "UInt64")

    @property
    def is_wide(self) -> bool:
        """Int64 and UInt64 values (FMI 3.0; Int64 also carries UInt32): exact only in a sink's ``integers``."""
        return self.type in WIDE_DTYPES

    @property
    def dtype(self) -> np.dtype:
        """The numpy type that holds this column's values exactly (float64 for Real and String)."""
        if self.type in WIDE_DTYPES:
            return np.dtype(WIDE_DTYPES[self.type])
        return np.dtype(np.int64) if self.is_whole else np.dtype(np.float64)


@dataclass(frozen=True)
class Outcome:
    """How a run ended: ``complete``, or stopped by ``error`` (a failure, a divergence) or ``interrupted``
    (the signal's name); ``n_rows`` rows were written."""

    n_rows: int
    error: Optional[str] = None
    interrupted: Optional[str] = None

    @property
    def complete(self) -> bool:
        return self.error is None and self.interrupted is None


class Sink(Protocol):
    def open(self, columns: Sequence[Column]) -> None: ...

    def write(self, time_s: np.ndarray, values: np.ndarray,
              text: Optional[Dict[int, Sequence[str]]] = None, integers: Integers = None) -> None: ...

    def flush(self) -> None: ...

    def close(self, outcome: Outcome) -> None: ...


class MemorySink:
    """Every row in memory; :meth:`arrays` gives ``(time_s, values)`` after the run, :meth:`integers` the exact
    Int64/UInt64 columns, :meth:`texts` the String columns."""

    def __init__(self) -> None:
        self.columns: Tuple[Column, ...] = ()
        self._times: List[np.ndarray] = []
        self._blocks: List[np.ndarray] = []
        self._texts: Dict[int, List[str]] = {}
        self._wide: Dict[int, List[np.ndarray]] = {}

    def open(self, columns: Sequence[Column]) -> None:
        self.columns = tuple(columns)
        self._texts = {j: [] for j, c in enumerate(self.columns) if c.type == "String"}
        self._wide = {j: [] for j, c in enumerate(self.columns) if c.is_wide}

    def write(self, time_s: np.ndarray, values: np.ndarray, text: Optional[Dict[int, Sequence[str]]] = None,
              integers: Integers = None) -> None:
        self._times.append(np.array(time_s, dtype=float))
        self._blocks.append(np.array(values, dtype=float))
        for j, texts in self._texts.items():
            texts.extend((text or {}).get(j, [""] * len(time_s)))
        for j, parts in self._wide.items():
            parts.append(exact_column(values, integers, j, self.columns[j]))

    def texts(self) -> Dict[int, List[str]]:
        """String column index -> its values, one per row."""
        return self._texts

    def integers(self) -> Dict[int, np.ndarray]:
        """Int64/UInt64 column index -> its exact values (int64 / uint64), one per row."""
        for j, parts in self._wide.items():
            if len(parts) != 1:  # one array, and the blocks' memory is released
                self._wide[j] = [np.concatenate(parts) if parts else np.empty(0, dtype=self.columns[j].dtype)]
        return {j: parts[0] for j, parts in self._wide.items()}

    def flush(self) -> None:
        pass

    def close(self, outcome: Outcome) -> None:
        pass

    def arrays(self) -> Tuple[np.ndarray, np.ndarray]:
        if not self._blocks:
            return np.empty(0), np.empty((0, len(self.columns)))
        if len(self._blocks) > 1:  # one array, and the blocks' memory is released
            self._times, self._blocks = [np.concatenate(self._times)], [np.concatenate(self._blocks)]
        return self._times[0], self._blocks[0]


def exact_column(values: np.ndarray, integers: Integers, j: int, column: Column) -> np.ndarray:
    """Column ``j`` of a block in ``column``'s exact type (a copy): from ``integers`` when it holds the column,
    else converted from the float block (a writer that had no exact values: exact up to 2^53)."""
    exact = (integers or {}).get(j)
    if exact is not None:
        return np.array(exact, dtype=column.dtype)
    with np.errstate(invalid="ignore"):  # (a non-finite whole value ends the run: divergence.py)
        return values[:, j].astype(column.dtype)


class DecimatedSink:
    """At most ``max_rows`` rows, evenly spaced: every m-th row of the run, m = 1, 2, 4, ... doubling (and every
    other kept row dropped) whenever the store is full. Memory ``max_rows x columns``, whatever the run length."""

    def __init__(self, max_rows: int = 20_000) -> None:
        if max_rows < 2:
            raise ValueError("max_rows must be >= 2")
        self.max_rows = max_rows
        self.every = 1
        self._seen = 0
        self._n = 0
        self._time = np.empty(0)
        self._values = np.empty((0, 0))

    def open(self, columns: Sequence[Column]) -> None:
        self.columns = tuple(columns)
        self._time = np.empty(self.max_rows)
        self._values = np.empty((self.max_rows, len(columns)))

    def write(self, time_s: np.ndarray, values: np.ndarray, text: Optional[Dict[int, Sequence[str]]] = None,
              integers: Integers = None) -> None:
        # (the rows of a figure: the float values, Int64/UInt64 rounded to doubles)
        # kept rows are exactly the rows whose index in the run is a multiple of `every` (stored row j is run
        # row j * every), so halving keeps the stored rows 0, 2, 4, ...
        while True:
            take = np.arange((-self._seen) % self.every, len(time_s), self.every)
            if self._n + len(take) <= self.max_rows:
                break
            keep = (self._n + 1) // 2
            self._time[:keep] = self._time[: self._n: 2]
            self._values[:keep] = self._values[: self._n: 2]
            self._n = keep
            self.every *= 2
        self._time[self._n:self._n + len(take)] = time_s[take]
        self._values[self._n:self._n + len(take)] = values[take]
        self._n += len(take)
        self._seen += len(time_s)

    def flush(self) -> None:
        pass

    def close(self, outcome: Outcome) -> None:
        pass

    def arrays(self) -> Tuple[np.ndarray, np.ndarray]:
        return self._time[: self._n].copy(), self._values[: self._n].copy()


class Selected:
    """Pass only the columns ``names`` (in that order) on to ``sink``; ``names`` may also be a function of the
    columns (e.g. a filter), called at ``open``."""

    def __init__(self, sink: Sink, names: Sequence[str] | Callable[[Sequence[Column]], Sequence[str]]) -> None:
        self.sink, self.names = sink, names if callable(names) else tuple(names)
        self._index: Optional[np.ndarray] = None

    def open(self, columns: Sequence[Column]) -> None:
        if callable(self.names):
            self.names = tuple(self.names(columns))
        by_name = {c.name: i for i, c in enumerate(columns)}
        missing = [n for n in self.names if n not in by_name]
        if missing:
            raise KeyError(f"not recorded: {', '.join(missing)}")
        index = [by_name[n] for n in self.names]
        self._index = None if index == list(range(len(columns))) else np.array(index, dtype=np.intp)
        self.sink.open([columns[i] for i in index])

    def write(self, time_s: np.ndarray, values: np.ndarray, text: Optional[Dict[int, Sequence[str]]] = None,
              integers: Integers = None) -> None:
        where = {int(j): i for i, j in enumerate(self._index)} if self._index is not None else None
        if text:
            text = {(where[j] if where is not None else j): t for j, t in text.items()
                    if where is None or j in where} or None
        if integers:
            integers = {(where[j] if where is not None else j): v for j, v in integers.items()
                        if where is None or j in where} or None
        selected = values if self._index is None else values[:, self._index]
        if integers:
            self.sink.write(time_s, selected, text, integers)
        else:  # (the three-argument form: module doc)
            self.sink.write(time_s, selected, text)

    def flush(self) -> None:
        self.sink.flush()

    def close(self, outcome: Outcome) -> None:
        self.sink.close(outcome)


class Fanout:
    """Several sinks as one; ``close`` reaches every sink even when one of them raises (the first error is
    raised after)."""

    def __init__(self, sinks: Sequence[Sink]) -> None:
        self.sinks = list(sinks)

    def open(self, columns: Sequence[Column]) -> None:
        for s in self.sinks:
            s.open(columns)

    def write(self, time_s: np.ndarray, values: np.ndarray, text: Optional[Dict[int, Sequence[str]]] = None,
              integers: Integers = None) -> None:
        for s in self.sinks:
            if integers:
                s.write(time_s, values, text, integers)
            else:  # (the three-argument form: module doc)
                s.write(time_s, values, text)

    def flush(self) -> None:
        for s in self.sinks:
            s.flush()

    def close(self, outcome: Outcome) -> None:
        first: Optional[BaseException] = None
        for s in self.sinks:
            try:
                s.close(outcome)
            except BaseException as exc:  # noqa: BLE001 - every sink must get its close
                first = first or exc
        if first is not None:
            raise first
