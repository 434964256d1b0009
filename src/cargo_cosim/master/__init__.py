"""The co-simulation master: runs a :class:`~cargo_cosim.ssp.flat.FlatSystem` of FMI 2.0 co-simulation FMUs.

Public API::

    simulate(system, settings=SimulationSettings(), *, components=None) -> SimulationResult
    SimulationSettings(start_time_s, stop_time_s, step_size_s, algorithm, output_interval_s, record,
                       extrapolation, extrapolation_per_input, progress, init_max_iterations, init_rtol,
                       init_atol, snapshot, loop, feedthrough_rows)
    Algorithm.JACOBI | Algorithm.GAUSS_SEIDEL;  Extrapolation.NONE | LINEAR | QUADRATIC | START
    LoopBackend.AUTO | NATIVE | PYTHON (who runs the stepping loop; bit-identical results)
    FeedthroughRows.EXACT | STALE (feedthrough outputs in a row: as at its time, or as libcosim/FMPy record)
    SimulationResult(time_s, names, values, units, error, snapshot, types, strings, terminated_by, ...)
        .column(name) (in its own type: float64, int64, bool, str) / write_csv(path) (typed cells)
    Component (protocol), Fmu2Component (FMPy), step_order(n, edges)
"""

from .component import Component, Status, VariableInfo
from .engine import build_components, simulate
from .fmu2 import Fmu2Component
from .order import step_order
from .result import SimulationResult
from .settings import Algorithm, Extrapolation, FeedthroughRows, LoopBackend, SimulationSettings, TimeGrid, resolve_grid

__all__ = [
    "Algorithm",
    "Component",
    "Extrapolation",
    "FeedthroughRows",
    "Fmu2Component",
    "LoopBackend",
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
