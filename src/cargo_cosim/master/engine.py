"""Run a FlatSystem: instantiate, initialize, step (Jacobi or Gauss-Seidel), record, clean up on every path.

Life cycle (FMI 2.0.4 co-simulation, section 4.2.4): instantiate every component, set its start values, setup
experiment, enter initialization mode, propagate connected values in Gauss-Seidel sweeps until no value changes
by more than ``atol + rtol |v|`` (else: an algebraic loop that does not settle, a SimulationError naming the
values still changing), exit initialization mode, then step on the grid ``t_k = t_start + k h``:

- Jacobi, per step: every FMU does ``doStep(t_k, h)``; then each reads its coupling outputs (one batched get per
  FMU and type); then each consumer gets its inputs (one batched set). A consumer therefore sees its producer's
  values with a one-step delay.
- Gauss-Seidel, per step, FMU by FMU in :func:`~cargo_cosim.master.order.step_order`: set inputs, doStep, get
  outputs. A consumer sees the t_k+1 values of producers earlier in the order.

With extrapolation (:class:`~cargo_cosim.master.settings.Extrapolation`) a continuous Real input is set to its
estimated step-midpoint value before doStep and, if a read output depends on it, to its t_k+1 estimate after.

At an output point t_k the coupling get of each FMU also reads its recorded variables (same call), except for an
FMU whose recorded variables depend (ModelStructure, direct feedthrough) on inputs that do not hold their t_k
values yet at that moment (Jacobi: all its dynamic inputs; Gauss-Seidel: inputs from later components; with
extrapolation: estimates): its inputs are set to the sources' values at t_k and its recorded variables read by one
more get (:mod:`~cargo_cosim.master.exchange`, "late record reads"). So every recorded value, inputs included, is
as at t_k: an output is consistent with the inputs set at t_k, which are the connected sources' coupling values at
t_k (after unit conversion / transformation). Limit: a source that itself has direct feedthrough feeds its
*coupling* value (read before its own inputs of t_k were set, as the algorithm's coupling uses it), which may
differ from its recorded, after-input value in the same row.
Any status above warning stops the loop; the rows recorded so far are returned with ``failure`` set
(:class:`~cargo_cosim.master.result.RunFailure`: component, call, status, time, the FMU's messages). Whatever
happens, every instantiated FMU is terminated (unless it failed) and freed (unless it reported fatal).

FMI termination (FMI 2.0.4 section 4.2.3, DESIGN.md "Master semantics"): when ``fmi2DoStep`` returns fmi2Discard
and ``fmi2GetBooleanStatus(fmi2Terminated)`` is true, the FMU asks to end the simulation: the run ends normally
(no ``failure``) with one last row at the FMU's ``fmi2LastSuccessfulTime`` (as FMPy's ``simulate_fmu`` records
it), holding every component's recorded values read right then (components earlier in the step have completed
the step). ``SimulationResult.terminated_by`` / ``terminated_at_s`` say who and when. The status is asked only
after a discard, outside the loop, so both backends end the same way and the loop itself does no extra work.
Rows as a stream (DESIGN.md "Results as streams"): the loop stores rows into a buffer of
:data:`~cargo_cosim.master.sinks.BLOCK_ROWS` rows; each filled part goes to the sinks (:mod:`cargo_cosim.master.
sinks`) -- when the buffer is full, at least every half second of wall time, and before the run ends on any path
-- after the divergence check (:mod:`cargo_cosim.master.divergence`). So a run needs the same memory whatever its
length; only the default :class:`~cargo_cosim.master.sinks.MemorySink` (arrays in the result) grows with it.
The buffer is one block per read set with recorded values: float64 (Integer/Boolean/Enumeration exact in it), or
int64 / uint64 for Int64 / UInt64, which a double holds exactly only up to 2^53; the sinks get one float64 block of
all columns (the 64-bit ones rounded, for divergence checks, statistics and plots) and the 64-bit columns exactly
beside it (``integers``, :mod:`cargo_cosim.master.sinks`). A system without 64-bit columns records as before.
A :class:`~cargo_cosim.master.stop.StopRequest` is polled between blocks (and during instantiation and
initialization): the run then ends as interrupted, with its rows.
"""

from __future__ import annotations

import os
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple

import numpy as np

from ..errors import OptionError, SimulationError, SspError
from ..ssp.flat import FlatSystem, ScalarValue, VariableType
from .component import Component, Status, buffer_type, fmi_type
from .divergence import Bounds
from .exchange import ComponentExchange, ReadSet, build_exchange, record_views, run_copies, string_record_reads
from .loops import SteppingLoop, compile_loop, run_loop
from .native import NativeUnavailable
from .order import step_order
from .program import CallFailed
from .result import RunFailure, SimulationResult
from .settings import (
    Algorithm,
    Extrapolation,
    FeedthroughRows,
    SimulationSettings,
    TimeGrid,
    default_step_size,
    resolve_grid,
)
from .sinks import BLOCK_ROWS, Column, Fanout, MemorySink, Outcome, Sink
from .stop import StopRequest
from .validate import Endpoint, ResolvedConnection, default_record, resolve_connections, resolve_names

# the recorded types a double does not hold exactly: their row blocks are int64 / uint64 (module doc)
_WIDE = (VariableType.INT64, VariableType.UINT64)


def build_components(system: FlatSystem) -> List[Component]:
    """One :class:`~cargo_cosim.master.fmu2.Fmu2Component` or :class:`~cargo_cosim.master.fmu3.Fmu3Component`
    (by the FMU's fmiVersion) per FlatComponent; each FMU file unpacked once."""
    from ..ssp.fmuinfo import read_fmu_info  # noqa: PLC0415 - FMPy is loaded when a run opens FMUs
    from .fmu2 import Fmu2Component  # noqa: PLC0415 - FMPy is loaded when a run opens FMUs
    from .fmu3 import Fmu3Component  # noqa: PLC0415 - FMPy is loaded when a run opens FMUs

    memo: Dict[Path, Path] = {}
    out: List[Component] = []
    for fc in system.components:
        if read_fmu_info(fc.fmu_path).fmi_version == "3.0":  # its arrays sized by the structural start values
            out.append(Fmu3Component(fc.name, fc.fmu_path, memo, fc.start_values))
        else:
            out.append(Fmu2Component(fc.name, fc.fmu_path, memo))
    return out


@dataclass(frozen=True)
class RunPlan:
    """Everything a run is decided on before anything is instantiated (built by :func:`simulate`).

    ``resolved``: every connection; ``dynamic``: those whose source can change during stepping; ``record`` and
    ``snapshot``: the variables recorded per row and read once after initialization; ``order``: the stepping
    order (system order for Jacobi); ``extrapolation``: mode per Real input fed by a changing source;
    ``forward``: per input, whether its source steps before it (Gauss-Seidel); ``notes``: remarks for the result.
    """

    system: FlatSystem
    components: Tuple[Component, ...]
    grid: TimeGrid
    settings: SimulationSettings
    resolved: Tuple[ResolvedConnection, ...]
    dynamic: Tuple[ResolvedConnection, ...]
    record: Tuple[Endpoint, ...]
    snapshot: Tuple[Endpoint, ...]
    order: Tuple[int, ...]
    extrapolation: Dict[str, Extrapolation]
    forward: Dict[str, bool]
    notes: Tuple[str, ...] = ()


def simulate(
    system: FlatSystem,
    settings: SimulationSettings = SimulationSettings(),
    *,
    components: Optional[Sequence[Component]] = None,
    sinks: Optional[Sequence[Sink]] = None,
    stop: Optional[StopRequest] = None,
    on_loop: Optional[Callable[[SteppingLoop], None]] = None,
) -> SimulationResult:
    """Run ``system``; ``components`` replaces the FMUs (same names, same order), e.g. by in-memory fakes.

    Without ``sinks`` the rows come back as arrays (``SimulationResult.time_s``/``values``): for runs that fit in
    memory (a run whose rows would need more than half of this machine's memory is refused up front with an
    OptionError). With ``sinks`` (:mod:`cargo_cosim.master.sinks`: CSV, MDF 4, statistics, ...) the rows are
    streamed to them in blocks and the result holds no rows (``n_rows`` says how many there were): memory
    bounded whatever the length. ``stop``: a :class:`~cargo_cosim.master.stop.StopRequest` that ends the run
    cleanly when set (``SimulationResult.interrupted``). ``on_loop``: called once with the compiled
    :class:`~cargo_cosim.master.loops.SteppingLoop` before stepping starts (which backend runs it, its program;
    for tests and benchmarks).

    Raises UserInputError subclasses for bad settings or connections (before anything is instantiated); a
    failure of a component or a divergence during the run is returned as ``SimulationResult.failure`` with the
    rows so far.
    """
    if components is None:
        components = build_components(system)
    else:
        names = [c.name for c in components]
        expected = [fc.name for fc in system.components]
        if names != expected:
            raise OptionError(f"components {names} do not match the system's components {expected}")
    components = list(components)
    experiment, step_note = default_step_size(settings, system.default_experiment, components)
    grid = resolve_grid(settings, experiment)
    _check_start_values(system, components)
    resolved = resolve_connections(system, components)
    record = resolve_names(settings.record, components, "--record") if settings.record is not None else (
        default_record(components)
    )
    snapshot = resolve_names(settings.snapshot, components, "snapshot")
    dynamic = [rc for rc in resolved if not rc.source.info.is_static]
    order = step_order(len(components), [(rc.source.component, rc.target.component) for rc in dynamic])
    if settings.algorithm is Algorithm.JACOBI:
        order = list(range(len(components)))
    extrapolation = _extrapolation_map(settings, dynamic)
    position = {ci: p for p, ci in enumerate(order)}
    forward = {
        rc.target_name: settings.algorithm is Algorithm.GAUSS_SEIDEL
        and position[rc.source.component] < position[rc.target.component]
        for rc in dynamic
    }
    memory = None
    if sinks is None:
        _check_fits_in_memory(grid, len(record), sum(ep.info.type in _WIDE for ep in record))
        memory = MemorySink()
        sinks = [memory]
    plan = RunPlan(system, tuple(components), grid, settings, tuple(resolved), tuple(dynamic), tuple(record),
                   tuple(snapshot), tuple(order), extrapolation, forward, (step_note,) if step_note else ())
    return _Run(plan, on_loop).execute(Fanout(sinks), memory, stop)


def _check_fits_in_memory(grid: TimeGrid, n_columns: int, n_wide: int = 0) -> None:
    """Arrays in the result: refuse a run whose rows cannot fit (half the physical memory) before it starts
    (an Int64/UInt64 column is kept twice: as doubles in ``values`` and exact in ``integers``)."""
    need = grid.n_rows * (n_columns + n_wide + 1) * 8.0
    try:
        physical = float(os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))
    except (AttributeError, ValueError, OSError):  # pragma: no cover - not POSIX
        physical = 16 * 2.0 ** 30
    if need > physical / 2:
        raise OptionError(
            f"the result of {grid.n_rows} rows x {n_columns + 1} columns needs {need / 2 ** 30:.3g} GiB in memory "
            f"(more than half of this machine's {physical / 2 ** 30:.3g} GiB): stream it to a file (run_ssp "
            f"--output, or simulate(..., sinks=[...])) or record less often (output interval)"
        )


def _check_start_values(system: FlatSystem, components: Sequence[Component]) -> None:
    """Every start value names a variable of its component (checked before anything is instantiated)."""
    by_name = {c.name: c for c in components}
    unknown = [f"{fc.name}.{var}" for fc in system.components for var in fc.start_values
               if var not in by_name[fc.name].variables]
    if unknown:
        raise SspError(f"start values for unknown variables: {', '.join(unknown)}")
    for fc in system.components:  # two names of one variable (aliases) with two values: which one is meant?
        variables = by_name[fc.name].variables
        given: Dict[str, Tuple[str, ScalarValue]] = {}
        for var, value in fc.start_values.items():
            base = variables[var].base_name
            first = given.setdefault(base, (var, value))
            if first[0] != var and first[1] != value:
                raise SspError(f"component {fc.name!r}: start values {fc.name}.{first[0]} = {first[1]!r} and "
                               f"{fc.name}.{var} = {value!r} differ, but {first[0]} and {var} are aliases of one "
                               f"variable ({fc.name}.{base}): give one value")


def _extrapolation_map(settings: SimulationSettings, dynamic: Sequence[ResolvedConnection]) -> Dict[str, Extrapolation]:
    reals = {rc.target_name for rc in dynamic if rc.target.info.type is VariableType.REAL}
    per_input = dict(settings.extrapolation_per_input)
    unknown = sorted(set(per_input) - reals)
    if unknown:
        raise OptionError(
            f"extrapolation: {', '.join(unknown)} is not a Real input fed by a changing source "
            f"(candidates: {', '.join(sorted(reals)) or 'none'})"
        )
    return {name: per_input.get(name, settings.extrapolation) for name in reals}


class _Run:
    """State of one run (kept off the frozen plan, system and settings objects)."""

    def __init__(self, plan: RunPlan, on_loop: Optional[Callable[[SteppingLoop], None]] = None) -> None:
        self.plan = plan
        self.system, self.components, self.grid, self.settings = plan.system, plan.components, plan.grid, plan.settings
        self.record, self.order = plan.record, plan.order
        self.on_loop = on_loop
        self.n_rows_done = 0
        self.first_row = 0  # the row in slot 0 of the row buffer
        self.interrupted: Optional[str] = None
        self.entered_initialization = False  # fmi2Terminate is not allowed before (FMI 2.0.4 section 4.2.4)
        self.snapshot: Dict[str, float] = {}
        self.failed: Dict[int, int] = {}
        self.loop_wall_time_s = 0.0
        self.loop_note = ""
        self.string_stores: List[_StringStore] = []
        self.terminated_by: Optional[str] = None
        self.end_time_s: Optional[float] = None  # the last row's time when a component ended the run
        self.stop: Optional[StopRequest] = None
        # the stepping state (_prepare_stepping): plans, row blocks and where their columns go in a row
        self.plans: List[ComponentExchange] = []
        self.blocks: List[np.ndarray] = []
        self.block_names: List[List[Any]] = []
        self._views: List[np.ndarray] = []
        self._block_components: List[int] = []
        self._nan_column = np.full((BLOCK_ROWS, 1), np.nan)
        self._order = np.zeros(0, dtype=np.intp)
        self._string_columns: List[List[Optional[int]]] = []
        self._wide_columns: List[Tuple[int, int, int]] = []  # (record index, block, column) per Int64/UInt64 column
        self.names = tuple(f"{self.components[ep.component].name}.{ep.info.name}" for ep in self.record)
        self.columns = tuple(Column(name, ep.info.type.value, ep.info.unit, ep.info.description)
                             for name, ep in zip(self.names, self.record))
        self.bounds = Bounds(self.names, [ep.info for ep in self.record], [ep.info.unit for ep in self.record],
                             self.settings.divergence_factor)

    # -- life cycle ------------------------------------------------------------------------------------------
    def execute(self, sink: Fanout, memory: Optional[MemorySink], stop: Optional[StopRequest]) -> SimulationResult:
        wall0 = time.perf_counter()
        failure: Optional[RunFailure] = None
        cleanup_error: Optional[str] = None
        instantiated: List[int] = []
        self.sink, self.stop = sink, stop
        sink_open = False
        try:
            try:
                sink.open(self.columns)
                sink_open = True
                for ci, comp in enumerate(self.components):
                    if self._stopped():
                        break
                    comp.instantiate()
                    instantiated.append(ci)
                if not self._stopped():
                    starts = {fc.name: fc.start_values for fc in self.system.components}
                    for comp in self.components:
                        comp.set_start_values(dict(starts.get(comp.name, {})))
                        comp.setup_experiment(self.grid.start_time_s, self.grid.stop_time_s)
                    self.entered_initialization = True
                    for comp in self.components:
                        comp.enter_initialization_mode()
                    self._initialize()
                    for comp in self.components:
                        comp.exit_initialization_mode()
                    self._read_snapshot()
                if not self._stopped():
                    self._prepare_stepping()
                    loop0 = time.perf_counter()
                    try:
                        self._loop()
                    except CallFailed as exc:
                        if not self._ended_by_fmu(exc):
                            raise
                        self._store_final_row(exc)
                    finally:
                        self.loop_wall_time_s = time.perf_counter() - loop0
            except CallFailed as exc:
                self.failed[exc.component] = exc.status
                failure = self._failure(exc)
            except SimulationError as exc:
                failure = RunFailure(str(exc))
        finally:
            try:
                cleanup_error = self._cleanup(instantiated)
            finally:
                if sink_open:  # the rows so far are in the sinks; the files are renamed into place
                    if failure is None and cleanup_error is not None:
                        failure = RunFailure(cleanup_error)
                    sink.close(Outcome(self.n_rows_done, None if failure is None else str(failure),
                                       self.interrupted))
        if failure is None and cleanup_error is not None:
            failure = RunFailure(cleanup_error)
        return self._result(failure, time.perf_counter() - wall0, memory)

    def _failure(self, exc: CallFailed) -> RunFailure:
        """The record of a failed call (an FMI 3.0 component's calls are named as FMI 3.0 names them)."""
        comp = self.components[exc.component]
        call = exc.call.replace("fmi2", "fmi3", 1) if getattr(comp, "fmi_version", "2.0") == "3.0" else exc.call
        said = comp.last_message()
        return RunFailure(said or "", comp.name, call, RunFailure.status_of(exc.status), exc.time_s,
                          tuple(comp.messages))

    def _stopped(self) -> bool:
        if self.stop is not None and self.stop.requested and self.interrupted is None:
            self.interrupted = self.stop.name
        return self.interrupted is not None

    def _ended_by_fmu(self, exc: CallFailed) -> bool:
        """A doStep that returned discard from an FMU whose fmi2Terminated status is true (module doc); an FMI 3.0
        component reports its terminateSimulation the same way (:mod:`cargo_cosim.master.fmu3`)."""
        if exc.call != "fmi2DoStep" or exc.status != Status.DISCARD:
            return False
        asks = getattr(self.components[exc.component], "terminated", None)
        return bool(asks is not None and asks())

    def _store_final_row(self, exc: CallFailed) -> None:
        """The last row after an FMU ended the run: every component's recorded values as they are now, at the
        FMU's last successful time (its step start when it does not say)."""
        comp = self.components[exc.component]
        when = getattr(comp, "last_successful_time", lambda: None)()
        if getattr(comp, "step_completed", lambda: False)():
            # FMI 3.0 terminateSimulation without early return: the step completed, so the row is at its end on
            # the grid (t_k+1, not an accumulated t_k + h; FMPy's simulate_fmu records it there too)
            k = int(round((exc.time_s - self.grid.start_time_s) / self.grid.step_size_s))
            when = self.grid.time(k + 1)
        self.end_time_s = exc.time_s if when is None else when
        self.terminated_by = comp.name
        for ci, plan in enumerate(self.plans):
            for get in plan.gets(True) + plan.late_gets():
                self._check(ci, "fmi2Get (after the end)", get(), self.end_time_s)
        self._emit(self.n_rows_done - self.first_row)  # (the loop has handed over its rows already)
        for block, view in zip(self.blocks, self._views):
            block[0] = view
        for store in self.string_stores:
            store(0)
        self._emit(1, end_time_s=self.end_time_s)

    def _cleanup(self, instantiated: Sequence[int]) -> Optional[str]:
        first: Optional[str] = None
        for ci in reversed(instantiated):
            comp = self.components[ci]
            status = self.failed.get(ci)
            try:
                if status is None and self.entered_initialization:
                    comp.terminate()
            except SimulationError as exc:
                first = first or str(exc)
            finally:
                if status != Status.FATAL:  # after fmi2Fatal no function of the FMU may be called
                    comp.free()
        for ci in reversed(instantiated):
            if self.failed.get(ci) != Status.FATAL:
                self.components[ci].unload()
        return first

    # -- initialization --------------------------------------------------------------------------------------
    def _check(self, ci: int, call: str, status: int, t: float) -> None:
        if status > Status.WARNING:
            raise CallFailed(ci, call, status, t)

    def _initialize(self) -> None:
        t0 = self.grid.start_time_s
        plans = build_exchange(self.components, self.plan.resolved)
        for ci, plan in enumerate(plans):
            for get in plan.gets(False):
                self._check(ci, "fmi2Get (initialization)", get(), t0)
        s = self.settings
        for _sweep in range(1, max(1, s.init_max_iterations) + 1):
            changes: List[Tuple[float, str]] = []
            for ci in self.order:
                plan = plans[ci]
                run_copies(plan)
                for put in plan.sets():
                    self._check(ci, "fmi2Set (initialization)", put(), t0)
                before = {t: list(rs.buffer) for t, rs in plan.reads.items()}
                for get in plan.gets(False):
                    self._check(ci, "fmi2Get (initialization)", get(), t0)
                for t, rs in plan.reads.items():
                    for info, old, new in zip(rs.infos, before[t], rs.buffer):
                        if t is VariableType.REAL:
                            if not abs(new - old) <= s.init_atol + s.init_rtol * abs(new):
                                changes.append((abs(new - old), f"{self.components[ci].name}.{info.name}"))
                        elif new != old:
                            changes.append((float("inf"), f"{self.components[ci].name}.{info.name}"))
            if not changes:
                break
        else:
            changes.sort(reverse=True)
            names = ", ".join(name for _, name in changes[:5])
            raise SimulationError(
                f"initialization: the connected values did not settle after {s.init_max_iterations} sweeps "
                f"(an algebraic loop?): still changing: {names} (largest change {changes[0][0]:.3g})"
            )
    def _read_snapshot(self) -> None:
        """Read the snapshot values once, after exitInitializationMode (calculated parameters are final there)."""
        t0 = self.grid.start_time_s
        for ep in self.plan.snapshot:
            comp = self.components[ep.component]
            buf = (_ctype(ep.info.type) * 1)()
            self._check(ep.component, "fmi2Get (snapshot)",
                        comp.bind_get(ep.info.type, [ep.info.value_reference], buf)(), t0)
            self.snapshot[f"{comp.name}.{ep.info.name}"] = buf[0]

    # -- stepping ----------------------------------------------------------------------------------------------
    def _prepare_stepping(self) -> None:
        t0 = self.grid.start_time_s
        self.plans = build_exchange(
            self.components, self.plan.dynamic, self.record, self.plan.extrapolation, self.plan.forward,
            late_reads=self.settings.feedthrough_rows is FeedthroughRows.EXACT,
        )
        for rs, view, n_rec in record_views(self.plans):
            # Int64/UInt64 rows in a block of their own type (exact); every other one in float64 (NaN: not read)
            wide = rs.var_type in _WIDE
            self.blocks.append(np.zeros((BLOCK_ROWS, n_rec), dtype=view.dtype) if wide else
                               np.full((BLOCK_ROWS, n_rec), np.nan))
            self.block_names.append(rs.infos[rs.record_start:])
        self._views = [view for _, view, _ in record_views(self.plans)]
        self._block_components = []
        for ci, plan in enumerate(self.plans):
            for rs in plan.reads.values():
                if len(rs.infos) > rs.record_start and rs.var_type is not VariableType.STRING:
                    self._block_components.append(ci)
        # record order -> column of the blocks side by side (one more, all NaN, for a name no block holds)
        position: Dict[str, int] = {}
        in_block: Dict[str, Tuple[int, int]] = {}
        offset = 0
        for b, (block, infos, ci) in enumerate(zip(self.blocks, self.block_names, self._block_components)):
            for j, info in enumerate(infos):
                position.setdefault(f"{self.components[ci].name}.{info.name}", offset + j)
                in_block.setdefault(f"{self.components[ci].name}.{info.name}", (b, j))
            offset += block.shape[1]
        self._nan_column = np.full((BLOCK_ROWS, 1), np.nan)
        self._order = np.array([position.get(name, offset) for name in self.names], dtype=np.intp)
        self._wide_columns = [(j, *in_block[name]) for j, (name, ep) in enumerate(zip(self.names, self.record))
                              if ep.info.type in _WIDE and name in in_block]
        # String values are kept as Python text per row of the buffer (no numeric block can hold them)
        self.string_stores = [_StringStore(ci, rs, buffer, start, BLOCK_ROWS)
                              for ci, rs, buffer, start in string_record_reads(self.plans)]
        record_index = {name: j for j, name in enumerate(self.names)}
        self._string_columns = [[record_index.get(f"{self.components[st.component].name}.{info.name}")
                                 for info in st.infos] for st in self.string_stores]
        # row 0: values after initialization; then give every consumer its inputs from them
        for ci, plan in enumerate(self.plans):
            for get in plan.gets(True) + plan.late_gets():  # (the inputs hold their settled values here)
                self._check(ci, "fmi2Get", get(), t0)
        for block, view in zip(self.blocks, self._views):
            block[0] = view
        for store in self.string_stores:
            store(0)
        self._emit(1)
        gauss_seidel = self.settings.algorithm is Algorithm.GAUSS_SEIDEL
        for ci, plan in enumerate(self.plans):
            for dst, di, src, si, f, o in plan.real_copies:
                dst[di] = src[si] * f + o
            for dst, di, src, si, mapping in plan.other_copies:
                dst[di] = src[si] if mapping is None else mapping.get(src[si], src[si])
            for op in plan.extrapolated:
                op.prime(first_run_sees_u0=gauss_seidel and not op.forward)
            for put in plan.sets():
                self._check(ci, "fmi2Set", put(), t0)

    def _emit(self, fill: int, end_time_s: Optional[float] = None) -> None:
        """Hand the ``fill`` rows of the buffer to the sinks (after the divergence check) and start it anew;
        ``end_time_s``: the time of the one row stored after an FMU ended the run (not on the grid)."""
        if fill <= 0:
            return
        parts = [block[:fill] for block in self.blocks] + [self._nan_column[:fill]]
        # (an Int64/UInt64 block joins the float64 rows rounded to doubles; its exact values go beside them)
        values = np.concatenate(parts, axis=1)[:, self._order] if len(parts) > 1 else parts[0][:, self._order]
        time_s = self.grid.row_times(self.first_row, fill) if end_time_s is None else np.array([end_time_s])
        bad = self.bounds.first_violation(values)
        if bad is not None:
            fill = bad[0] + 1  # the diverging row is kept: it shows the value
            values, time_s = values[:fill], time_s[:fill]
        text: Optional[Dict[int, Sequence[str]]] = None
        if self.string_stores:
            text = {j: [row[i] for row in st.rows[:fill]] for st, cols in zip(self.string_stores, self._string_columns)
                    for i, j in enumerate(cols) if j is not None}
        if self._wide_columns:
            self.sink.write(time_s, values, text, {j: self.blocks[b][:fill, c] for j, b, c in self._wide_columns})
        else:
            self.sink.write(time_s, values, text)
        self.first_row += fill
        self.n_rows_done = self.first_row
        if bad is not None:
            self.sink.flush()
            raise SimulationError(self.bounds.message(float(values[bad[0], bad[1]]), bad[1], float(time_s[bad[0]])))

    def _loop(self) -> None:
        grid = self.grid
        bar = None
        if self.settings.progress:
            from tqdm import tqdm  # noqa: PLC0415 - only with progress on

            bar = tqdm(total=grid.n_steps, unit="step", file=sys.stderr, delay=2.0, mininterval=0.5,
                       dynamic_ncols=True, leave=False)
        do_steps = [comp.bind_do_step() for comp in self.components]
        jacobi = self.settings.algorithm is Algorithm.JACOBI
        try:
            loop = compile_loop(jacobi, self.order, self.plans, do_steps, list(zip(self.blocks, self._views)),
                                backend=self.settings.loop, string_stores=self.string_stores)
        except NativeUnavailable as exc:  # only when asked for the native loop explicitly
            raise OptionError(f"--loop native is not possible for this system: {exc}") from None
        self.loop_note = loop.fallback_reason
        if self.on_loop is not None:
            self.on_loop(loop)
        n_rows = grid.n_rows
        state = [0, self.first_row]  # macro steps done, next row
        rows_per_call = BLOCK_ROWS
        last_emit = last_flush = time.perf_counter()
        try:
            while state[1] < n_rows and not self._stopped():
                row = state[1]
                end = min(n_rows, row + rows_per_call, self.first_row + BLOCK_ROWS)
                called = time.perf_counter()
                try:
                    run_loop(loop, grid, row, end, self.first_row, state)
                except CallFailed:
                    self._emit(state[1] - self.first_row)  # the rows before the failure
                    raise
                now = time.perf_counter()
                if now - called > 0.25 and rows_per_call > 1:  # slow rows: come back more often (stop, flush)
                    rows_per_call //= 2
                if state[1] - self.first_row == BLOCK_ROWS or state[1] == n_rows or now - last_emit >= 0.5:
                    self._emit(state[1] - self.first_row)
                    last_emit = now
                    if now - last_flush >= 0.5:
                        self.sink.flush()
                        last_flush = now
                if bar is not None:
                    bar.update(state[0] - bar.n)
            self._emit(state[1] - self.first_row)
        finally:
            if bar is not None:
                bar.close()

    # -- result ------------------------------------------------------------------------------------------------
    def _result(self, failure: Optional[RunFailure], wall_time_s: float,
                memory: Optional[MemorySink]) -> SimulationResult:
        n_rows = self.n_rows_done
        strings: Dict[str, Tuple[str, ...]] = {}
        integers: Dict[str, np.ndarray] = {}
        if memory is not None:
            time_s, values = memory.arrays()
            strings = {self.names[j]: tuple(texts) for j, texts in memory.texts().items()}
            integers = {self.names[j]: exact for j, exact in memory.integers().items()}
        else:
            time_s, values = np.empty(0), np.empty((0, len(self.names)))
        ended = self.terminated_by is not None  # the last row is the one after an FMU ended the run
        grid_rows = n_rows - 1 if ended else n_rows
        end_time_s = self.end_time_s if ended else (float(self.grid.row_times(n_rows - 1, 1)[0]) if n_rows else None)
        return SimulationResult(
            time_s=time_s, names=self.names, values=values, units=tuple(ep.info.unit for ep in self.record),
            failure=failure, snapshot=dict(self.snapshot), start_time_s=self.grid.start_time_s,
            stop_time_s=self.grid.stop_time_s, step_size_s=self.grid.step_size_s,
            algorithm=self.settings.algorithm.value, step_order=tuple(self.components[ci].name for ci in self.order),
            n_steps_done=self.grid.row_step(grid_rows - 1) if grid_rows else 0, wall_time_s=wall_time_s,
            loop_wall_time_s=self.loop_wall_time_s, n_rows=n_rows, end_time_s=end_time_s,
            loop_note=self.loop_note, types=tuple(ep.info.type.value for ep in self.record), strings=strings,
            terminated_by=self.terminated_by, terminated_at_s=self.end_time_s if self.terminated_by else None,
            notes=self.plan.notes, interrupted=self.interrupted, columns=self.columns, integers=integers,
        )


class _StringStore:
    """The recorded String values of one read set, one tuple of text per row (``store(row)`` at output points).

    The buffer holds ``char*`` pointers that the FMU owns only until its next call, so the text is copied out
    right away (ctypes' ``c_char_p`` item access copies it into Python bytes)."""

    def __init__(self, component: int, rs: ReadSet, buffer: Any, start: int, n_rows: int) -> None:
        self.component, self.buffer, self.start = component, buffer, start
        self.infos = list(rs.infos[rs.record_start:])
        self.rows: List[Tuple[str, ...]] = [()] * n_rows

    def __call__(self, row: int) -> None:
        self.rows[row] = tuple((b or b"").decode("utf-8", "replace")
                               for b in self.buffer[self.start:self.start + len(self.infos)])


def _ctype(var_type: VariableType) -> Any:
    return buffer_type(fmi_type(var_type))
