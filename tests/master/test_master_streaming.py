"""Rows as streams (DESIGN.md "Results as streams"): blocks to sinks, the divergence check, stop requests, and the
CSV / MDF 4 sinks with their ``.partial`` files -- on in-memory fakes and hand-made blocks."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from cargo_cosim.errors import OptionError
from cargo_cosim.master import SimulationSettings, simulate
from cargo_cosim.master.csv_sink import CsvSink, format_rows
from cargo_cosim.master.mdf_sink import Mdf4Sink, sink_for
from cargo_cosim.master.partial_file import check_target, partial_path
from cargo_cosim.master.settings import Extrapolation
from cargo_cosim.master.sinks import BLOCK_ROWS, Column, DecimatedSink, MemorySink, Outcome, Selected
from cargo_cosim.master.stop import StopRequest

from support.fake_components import FakeComponent, clock, flat_system, follower


class Recorder:
    """A sink that keeps every block it is given (copies) and the calls."""

    def __init__(self) -> None:
        self.blocks, self.calls, self.outcome = [], [], None

    def open(self, columns):
        self.columns = tuple(columns)
        self.calls.append("open")

    def write(self, time_s, values, text=None):
        self.blocks.append((time_s.copy(), values.copy()))
        self.calls.append("write")

    def flush(self):
        self.calls.append("flush")

    def close(self, outcome):
        self.outcome = outcome
        self.calls.append("close")


def _chain(stop=5.0, step=0.001, **kw):
    a, b = clock("a"), follower("b")
    system = flat_system([a, b], [("a.y", "b.u")], stop=stop, step=step)
    settings = SimulationSettings(extrapolation=Extrapolation.NONE, **kw)
    return system, settings, [a, b]


def test_streamed_rows_equal_the_in_memory_result_in_blocks_of_bounded_size():
    system, settings, comps = _chain(stop=5.0, step=0.001)
    memory = simulate(system, settings, components=comps)
    system, settings, comps = _chain(stop=5.0, step=0.001)
    rec = Recorder()
    streamed = simulate(system, settings, components=comps, sinks=[rec])
    assert memory.n_rows == streamed.n_rows == 5001 and len(streamed.time_s) == 0  # streamed: no rows kept
    assert rec.calls[0] == "open" and rec.calls[-1] == "close" and rec.outcome.complete
    assert max(len(t) for t, _ in rec.blocks) <= BLOCK_ROWS and len(rec.blocks) >= 5001 // BLOCK_ROWS
    time_s = np.concatenate([t for t, _ in rec.blocks])
    values = np.concatenate([v for _, v in rec.blocks])
    assert np.array_equal(time_s, memory.time_s) and np.array_equal(values, memory.values)  # bit for bit
    assert time_s[-1] == 5.0 and streamed.end_time_s == 5.0
    assert [c.name for c in rec.columns] == list(memory.names) and rec.columns[0].unit == "m"


def test_row_times_are_the_grid_times():
    from cargo_cosim.master.settings import resolve_grid
    from cargo_cosim.ssp.flat import DefaultExperiment

    grid = resolve_grid(SimulationSettings(stop_time_s=1.05, step_size_s=0.1, output_interval_s=0.2),
                        DefaultExperiment(0.0, None, None))
    times = grid.row_times(0, grid.n_rows)
    assert list(times) == [grid.time(k) for k in grid.row_steps()] and times[-1] == 1.05


def test_the_in_memory_result_refuses_a_run_that_cannot_fit():
    system, settings, comps = _chain(stop=1e12, step=0.001)
    with pytest.raises(OptionError, match="GiB in memory"):
        simulate(system, settings, components=comps)


def _with(comp: FakeComponent, name: str, **changes) -> FakeComponent:
    comp.variables = dict(comp.variables)
    comp.variables[name] = dataclasses.replace(comp.variables[name], **changes)
    return comp


def test_a_non_finite_output_ends_the_run_naming_variable_value_and_time():
    def step(v, t, h):
        v["y"] = math.inf if t + h > 0.35 else t + h

    comp = FakeComponent("a", outputs=["y"], step=step)
    rec = Recorder()
    r = simulate(flat_system([comp], stop=1.0, step=0.1), SimulationSettings(), components=[comp], sinks=[rec])
    assert r.error.startswith("diverged: a.y = inf m at t = 0.4 s") and "not a finite number" in r.error
    rows = np.concatenate([v for _, v in rec.blocks])
    assert r.n_rows == 5 and rows[-1, 0] == math.inf and rec.outcome.error == r.error  # the bad row is kept
    assert comp.state == "freed"


@pytest.mark.parametrize("changes, value, why", [
    ({"nominal": 2.0}, 2.5e6, "beyond 1e+06 x its nominal 2"),
    ({"max": 10.0}, 10.5, "above its declared max 10.0"),
])
def test_a_value_beyond_the_declared_bounds_diverges(changes, value, why):
    def step(v, t, h):
        v["y"] = value if t + h > 0.25 else 1.0

    comp = _with(FakeComponent("a", outputs=["y"], step=step), "y", **changes)
    r = simulate(flat_system([comp], stop=1.0, step=0.1), SimulationSettings(), components=[comp])
    assert r.error is not None and why in r.error and "t = 0.3" in r.error
    assert r.n_rows == 4 and r.values[-1, 0] == value


def test_the_nominal_bound_can_be_switched_off():
    def step(v, t, h):
        v["y"] = 1e9

    comp = _with(FakeComponent("a", outputs=["y"], step=step), "y", nominal=1.0)
    r = simulate(flat_system([comp], stop=0.5, step=0.1), SimulationSettings(divergence_factor=None),
                 components=[comp])
    assert r.error is None and r.n_rows == 6


def test_a_stop_request_ends_the_run_with_its_rows_and_frees_every_component():
    stop = StopRequest()
    log: list = []

    def step(v, t, h):
        v["y"] = t + h
        if t + h >= 2.0:
            stop.request("SIGINT", 2)

    a = FakeComponent("a", outputs=["y"], step=step, log=log)
    rec = Recorder()
    r = simulate(flat_system([a], stop=100.0, step=0.001), SimulationSettings(), components=[a], sinks=[rec],
                 stop=stop)
    assert r.interrupted == "SIGINT" and r.error is None and stop.exit_code == 130
    assert 2001 <= r.n_rows < 100_001 and rec.outcome.interrupted == "SIGINT"
    assert sum(len(t) for t, _ in rec.blocks) == r.n_rows
    assert [c for _, c, _ in log if c in ("terminate", "free")] == ["terminate", "free"]


def test_a_stop_request_during_instantiation_frees_without_terminating():
    stop = StopRequest()
    log: list = []
    a, b = clock("a", log), clock("b", log)
    original = a.instantiate

    def instantiate():
        original()
        stop.request("SIGTERM", 15)

    a.instantiate = instantiate
    r = simulate(flat_system([a, b]), SimulationSettings(), components=[a, b], stop=stop)
    assert r.interrupted == "SIGTERM" and r.n_rows == 0 and stop.exit_code == 143
    calls = [(c, call) for c, call, _ in log]
    assert ("b", "instantiate") not in calls and ("a", "free") in calls and ("a", "terminate") not in calls


# -- sinks -----------------------------------------------------------------------------------------------------------
COLUMNS = (Column("a.x", "Real", "m", "position"), Column("a.n", "Integer"), Column("a.on", "Boolean"))


def test_csv_rows_shortest_round_trip_whole_numbers_and_non_finite():
    t = np.array([0.0, 0.1, 0.30000000000000004])
    values = np.array([[1.0, 3.0, 0.0], [2.5e-7, -4.0, 1.0], [math.nan, 7.0, 1.0]])
    text = format_rows(COLUMNS, t, values).decode()
    assert text == "0.0,1.0,3,0\n0.1,2.5e-07,-4,1\n0.30000000000000004,nan,7,1\n"  # (a column with a NaN: repr)
    assert format_rows(COLUMNS[:1], t[:2], values[:2, :1]).decode() == "0.0,1.0\n0.1,2.5e-7\n"
    values[1, 0] = math.inf
    assert format_rows(COLUMNS[:1], t[:2], values[:2, :1]).decode() == "0.0,1.0\n0.1,inf\n"
    strings = format_rows((Column("a.s", "String"),), t[:2], np.zeros((2, 1)), {0: ['say "hi"', "x"]})
    assert strings.decode() == '0.0,"say ""hi"""\n0.1,"x"\n'


def test_csv_digits_read_back_to_the_same_doubles():
    rng = np.random.default_rng(5)
    values = (rng.standard_normal(20_000) * 10.0 ** rng.integers(-300, 300, 20_000)).reshape(-1, 1)
    t = np.arange(len(values)) * 1e-3
    lines = format_rows(COLUMNS[:1], t, values).decode().splitlines()
    back = np.array([float(line.split(",")[1]) for line in lines])
    assert np.array_equal(back, values[:, 0])
    # the digits are repr's (shortest round trip), only the exponent may be written without padding
    assert all(float(line.split(",")[1]) == v and len(line.split(",")[1].replace("e-0", "e-").replace("e+", "e"))
               <= len(repr(v).replace("e-0", "e-").replace("e+", "e")) for line, v in zip(lines, values[:, 0]))


def test_csv_sink_writes_the_partial_and_replaces_the_target_only_at_close(tmp_path):
    target = tmp_path / "r.csv"
    target.write_text("old\n")
    sink = CsvSink(target)
    sink.open(COLUMNS)
    sink.write(np.array([0.0]), np.array([[1.0, 2.0, 1.0]]))
    assert target.read_text() == "old\n"  # the old file stays until the run ends
    assert partial_path(target).read_text() == '"time","a.x","a.n","a.on"\n0.0,1.0,2,1\n'  # already on disk
    sink.close(Outcome(1, interrupted="SIGINT"))
    assert target.read_text().endswith("0.0,1.0,2,1\n") and not partial_path(target).exists()


def test_check_target_refuses_existing_files_and_leftover_partials_without_force(tmp_path):
    target = tmp_path / "r.csv"
    assert check_target(target, force=False) == target
    partial_path(target).write_text("rows of a killed run")
    with pytest.raises(OptionError, match="earlier run"):
        check_target(target, force=False)
    target.write_text("x")
    with pytest.raises(OptionError, match="--force"):
        check_target(target, force=False)
    assert check_target(target, force=True) == target
    with pytest.raises(OptionError, match="does not exist"):
        check_target(tmp_path / "no" / "r.csv", force=True)


@pytest.mark.slow
def test_mdf4_sink_channels_with_units_descriptions_and_values(tmp_path):
    from asammdf import MDF

    target = tmp_path / "r.mf4"
    assert isinstance(sink_for(target), Mdf4Sink) and isinstance(sink_for(tmp_path / "r.csv"), CsvSink)
    sink = sink_for(target)
    sink.open(COLUMNS)
    rng = np.random.default_rng(2)
    blocks = []
    for b in range(3):
        t = (np.arange(100) + 100 * b) * 1e-3
        v = np.column_stack([rng.standard_normal(100), rng.integers(-5, 5, 100), rng.integers(0, 2, 100)])
        sink.write(t, v.astype(float))
        blocks.append((t, v))
    sink.close(Outcome(300))
    assert not partial_path(target).exists()
    with MDF(target) as mdf:
        x, n, on = mdf.get("a.x"), mdf.get("a.n"), mdf.get("a.on")
    assert x.unit == "m" and x.comment == "position"
    assert np.array_equal(x.timestamps, np.concatenate([t for t, _ in blocks]))
    assert np.array_equal(x.samples, np.concatenate([v[:, 0] for _, v in blocks]))
    assert np.array_equal(n.samples, np.concatenate([v[:, 1] for _, v in blocks]).astype(np.int64))
    assert on.samples.dtype == np.uint8 and np.array_equal(on.samples, np.concatenate([v[:, 2] for _, v in blocks]))


def test_decimated_sink_keeps_evenly_spaced_rows_in_bounded_memory():
    sink = DecimatedSink(max_rows=100)
    sink.open(COLUMNS[:1])
    for start in range(0, 10_000, 333):
        idx = np.arange(start, min(start + 333, 10_000))
        sink.write(idx * 1.0, idx.reshape(-1, 1) * 2.0)
    t, v = sink.arrays()
    assert 50 <= len(t) <= 100 and t[0] == 0.0
    steps = np.diff(t)
    assert np.all(steps == steps[0]) and steps[0] == sink.every  # every m-th row of the run
    assert np.array_equal(v[:, 0], 2.0 * t)


def test_selected_passes_a_subset_in_the_given_order():
    rec = Recorder()
    sel = Selected(rec, ["a.on", "a.x"])
    sel.open(COLUMNS)
    sel.write(np.array([0.0]), np.array([[1.0, 2.0, 3.0]]))
    assert [c.name for c in rec.columns] == ["a.on", "a.x"] and rec.blocks[0][1].tolist() == [[3.0, 1.0]]
    memory = MemorySink()
    Selected(memory, lambda cols: [c.name for c in cols if c.type == "Real"]).open(COLUMNS)
    assert [c.name for c in memory.columns] == ["a.x"]
