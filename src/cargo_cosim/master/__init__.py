"""The co-simulation master: runs a :class:`~cargo_cosim.ssp.flat.FlatSystem` of FMI 2.0 and FMI 3.0
co-simulation FMUs (mixed in one system).

Public API::

    simulate(system, settings=None, *, components=None, sinks=None, stop=None, on_loop=None) -> SimulationResult
        (rows as arrays in the result for runs that fit in memory; with sinks=[...] streamed in blocks instead;
        on_loop(SteppingLoop): which backend runs the stepping loop, and its program)
    SimulationSettings(start_time_s, stop_time_s, step_size_s, algorithm, output_interval_s, record,
                       extrapolation, extrapolation_per_input, progress, init_max_iterations, init_rtol,
                       init_atol, snapshot, loop, feedthrough_rows, divergence_factor)
    sinks: CsvSink(path), Mdf4Sink(path), sink_for(path) (by suffix), MemorySink, DecimatedSink, Selected, Fanout;
        report.streaming.StatisticsSink (the statistics on the fly; a product's post-processors add their own,
        report/postprocess.py)
    StopRequest (stop=: ends a run cleanly; signals_stop(stop) maps SIGINT/SIGTERM to it)
    Algorithm.JACOBI | Algorithm.GAUSS_SEIDEL;  Extrapolation.NONE | LINEAR | QUADRATIC | START
    LoopBackend.AUTO | NATIVE | PYTHON (who runs the stepping loop; bit-identical results)
    FeedthroughRows.EXACT | STALE (feedthrough outputs in a row: as at its time, or as libcosim/FMPy record)
    SimulationResult(time_s, names, values, units, failure, snapshot, types, strings, integers, terminated_by, ...)
        .column(name) (in its own type, exact: float64, int64, uint64, bool, str) / write_csv(path) (typed cells);
        .failure: RunFailure(component, call, status, time_s, message, fmu_log), .error its text
    Component (protocol), Fmu2Component, Fmu3Component (FMPy), step_order(n, edges)
"""

from .component import Component, Status, VariableInfo
from .csv_sink import CsvSink
from .engine import build_components, simulate
from .fmu2 import Fmu2Component
from .fmu3 import Fmu3Component
from .mdf_sink import Mdf4Sink, sink_for
from .order import step_order
from .result import RunFailure, SimulationResult
from .settings import Algorithm, Extrapolation, FeedthroughRows, LoopBackend, SimulationSettings, TimeGrid, resolve_grid
from .sinks import Column, DecimatedSink, Fanout, MemorySink, Outcome, Selected
from .stop import StopRequest, signals_stop

__all__ = [
    "Algorithm",
    "Column",
    "CsvSink",
    "DecimatedSink",
    "Fanout",
    "MemorySink",
    "Mdf4Sink",
    "Outcome",
    "Selected",
    "StopRequest",
    "signals_stop",
    "sink_for",
    "Component",
    "Extrapolation",
    "FeedthroughRows",
    "Fmu2Component",
    "Fmu3Component",
    "LoopBackend",
    "RunFailure",
    "SimulationResult",
    "SimulationSettings",
    "Status",
    "TimeGrid",
    "VariableInfo",
    "build_components",
    "resolve_grid",
    "simulate",
    "step_order",
]
