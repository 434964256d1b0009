"""The settings of one co-simulation run, and the time grid they define.

Time grid: ``t_k = t_start + k h`` for ``k = 0 .. n`` (computed, never accumulated), with
``n = ceil((t_stop - t_start) / h)`` and ``t_n = t_stop`` exactly; when the span is not a whole number of steps
(relative tolerance 1e-9) the last step is shortened to end on ``t_stop``. Output rows are at ``t_start``, at every
``k`` that is a multiple of ``m = output_interval / h`` (which must be a whole number) and at ``t_stop``.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass
from typing import Any, Optional, Sequence, Tuple

from ..errors import OptionError
from ..ssp.flat import DefaultExperiment

_GRID_RTOL = 1e-9


class Algorithm(enum.Enum):
    """Jacobi: every FMU steps from the values of t_k. Gauss-Seidel: FMUs step in the order of the connection
    graph and a consumer sees its producers' t_(k+1) values (the loop is broken by a documented rule, see
    :func:`cargo_cosim.master.order.step_order`)."""

    JACOBI = "jacobi"
    GAUSS_SEIDEL = "gauss-seidel"


class LoopBackend(enum.Enum):
    """Who runs the stepping loop (:mod:`cargo_cosim.master.loops`): ``AUTO`` the native C loop when it can
    (every FMU called through raw FMI function pointers, the extension built when the package was installed),
    else Python; ``NATIVE`` the C loop or an error saying why not; ``PYTHON`` the Python interpreter of the same
    program. Results are bit-identical. The environment override ``CARGO_COSIM_NATIVE_LOOP=0`` makes ``AUTO``
    run Python (and ``NATIVE`` fail) for a whole process, e.g. to compare the two without changing a command;
    it is read in one place, :func:`cargo_cosim.master.native.available`."""

    AUTO = "auto"
    NATIVE = "native"
    PYTHON = "python"


class FeedthroughRows(enum.Enum):
    """What a row holds for an output with direct feedthrough (one that depends on an input, ModelStructure).

    ``EXACT`` (default): its value as at the row's time, read after the inputs of that time are set (DESIGN.md
    "Master semantics"); a component whose recorded outputs depend on inputs that are stale at its coupling read
    costs one more get (and, with extrapolated inputs, one more set) at each output point. ``STALE``: the value of
    the coupling read, computed with the inputs of the step just done -- what libcosim and FMPy record -- so that
    every FMU is read once per output point."""

    EXACT = "exact"
    STALE = "stale"


class Extrapolation(enum.Enum):
    """How a continuous Real coupling input is set for the step [t_k, t_k+1].

    FMI 2.0 co-simulation holds an input constant over doStep (without input derivatives), so the best constant is
    the signal's value at the step midpoint t_k + h/2 (the ZOH error of a linear signal then cancels to O(h^2)):

    - ``NONE``: the latest source value (u_k for delayed connections, u_k+1 for Gauss-Seidel forward ones).
    - ``LINEAR``: delayed connections (source still at t_k) ``u_k + (u_k - u_k-1)/2``; Gauss-Seidel forward
      connections (source already at t_k+1) the interpolation ``(u_k + u_k+1)/2``.
    - ``QUADRATIC``: delayed ``(15 u_k - 10 u_k-1 + 3 u_k-2)/8`` (Lagrange through three points evaluated at
      +h/2); forward ``(3 u_k+1 + 6 u_k - u_k-1)/8``.

    - ``START``: the value at the step's start, u_k, also for Gauss-Seidel forward connections -- for an FMU that
      moves the input inside the step itself from its start value (CargoSecuring extrapolates
      ``z_platform + v_platform tau`` over the step, physics.cargo_vertical.PlatformMotion.EXTRAPOLATED).

    The first step(s) fall back to the orders that the available history allows. After doStep, before the
    consumer's outputs are read, its extrapolated inputs are set once more, to their estimate at t_k+1 (forward:
    u_k+1; delayed: ``2 u_k - u_k-1``, quadratic ``3 u_k - 3 u_k-1 + u_k-2``), but only when a read output
    depends on them (ModelStructure): otherwise a direct-feedthrough output (the cargo's F_platform depends on
    z_platform) would be evaluated with the midpoint value and carry an O(h) error back into the loop. That costs
    one more set call per step for such a consumer. With CargoSecuring holding its inputs
    (PlatformMotion.HELD, the default) LINEAR at 10 ms beats no extrapolation at 1 ms against the monolithic
    solution; with CargoSecuring moving z_platform itself (EXTRAPOLATED), ``cargo.z_platform`` takes START and
    the rest LINEAR (second order), since LINEAR on z_platform as well would extrapolate it twice. The errors
    per case are in benchmarks/bench_accuracy.py's results and the README's accuracy table.
    """

    NONE = "none"
    LINEAR = "linear"
    QUADRATIC = "quadratic"
    START = "start"


@dataclass(frozen=True)
class SimulationSettings:
    """One run's settings; ``None`` = take it from the system's DefaultExperiment (or the documented default).

    - ``start_time_s``: default DefaultExperiment startTime, else 0.0.
    - ``stop_time_s``: default DefaultExperiment stopTime (required from one or the other).
    - ``step_size_s``: communication step h; default the SSD's step-size annotation, else the smallest
      DefaultExperiment stepSize of the components (FMPy's fallback for one FMU; :func:`default_step_size`).
    - ``output_interval_s``: a whole multiple of h; default h (every step is a row).
    - ``record``: ``component.variable`` names to record; default every output of every component.
    - ``extrapolation``: for every continuous Real coupling input, overridden per input ``component.variable`` by
      ``extrapolation_per_input``. Default LINEAR: second-order coupling. Without it a held input lags by h/2,
      which on this system costs more than it saves: on class E at 1 ms the cargo's error with NONE is orders of
      magnitude above LINEAR's (the road's rate is rough), and on the stiff rope securing the lag acts as negative
      damping that makes the run drift from the monolithic answer (benchmarks/bench_accuracy.py,
      verification/monolithic.py).
      NONE is the plain fixed-step Jacobi of libcosim/ecos/FMPy, which the cross-tool checks choose explicitly.
    - ``init_max_iterations``, ``init_rtol``, ``init_atol``: initialization propagates connected values until no
      value changes by more than ``atol + rtol |value|`` over one sweep.
    - ``snapshot``: ``component.variable`` names read once after initialization (e.g. calculated parameters).
    - ``loop``: :class:`LoopBackend` of the stepping loop (default AUTO).
    - ``feedthrough_rows``: :class:`FeedthroughRows` (default EXACT).
    - ``divergence_factor``: a recorded value beyond ``factor x |nominal|`` (for a variable whose modelDescription
      declares a nominal value) ends the run as diverged, as does a non-finite value or one above the declared
      ``max`` (:mod:`cargo_cosim.master.divergence`); None: only non-finite values and ``max``.
    """

    start_time_s: Optional[float] = None
    stop_time_s: Optional[float] = None
    step_size_s: Optional[float] = None
    algorithm: Algorithm = Algorithm.GAUSS_SEIDEL
    output_interval_s: Optional[float] = None
    record: Optional[Tuple[str, ...]] = None
    extrapolation: Extrapolation = Extrapolation.LINEAR
    extrapolation_per_input: Tuple[Tuple[str, Extrapolation], ...] = ()
    progress: bool = False
    init_max_iterations: int = 100
    init_rtol: float = 1e-12
    init_atol: float = 1e-15
    snapshot: Tuple[str, ...] = ()
    loop: LoopBackend = LoopBackend.AUTO
    feedthrough_rows: FeedthroughRows = FeedthroughRows.EXACT
    divergence_factor: Optional[float] = 1e6


@dataclass(frozen=True)
class TimeGrid:
    """The resolved grid: ``n_steps`` steps of ``step_size_s`` (the last maybe shorter), rows every ``stride``."""

    start_time_s: float
    stop_time_s: float
    step_size_s: float
    n_steps: int
    stride: int

    def time(self, k: int) -> float:
        """t_k = t_start + k h, with t_n = t_stop exactly."""
        if k >= self.n_steps:
            return self.stop_time_s
        return self.start_time_s + k * self.step_size_s

    @property
    def n_rows(self) -> int:
        """Rows of a complete run: at k = 0, stride, 2 stride, ... below n, and at n."""
        return (self.n_steps - 1) // self.stride + 2

    def row_step(self, row: int) -> int:
        """The step index k of row ``row``: ``min(row stride, n)``."""
        return min(row * self.stride, self.n_steps)

    def row_times(self, first_row: int, n: int) -> Any:
        """The times of rows ``first_row .. first_row + n - 1`` (numpy float64; the same arithmetic as
        :meth:`time`: ``t_start + k h``, t_n = t_stop exactly)."""
        import numpy as np  # noqa: PLC0415 - settings import without numpy

        ks = np.minimum(np.arange(first_row, first_row + n, dtype=np.int64) * self.stride, self.n_steps)
        t = self.start_time_s + ks * self.step_size_s
        t[ks >= self.n_steps] = self.stop_time_s
        return t

    def row_steps(self) -> Tuple[int, ...]:
        """The step indices k at which a row is recorded: 0, stride, 2 stride, ..., and n (all of them: for short
        grids; the engine uses :meth:`row_step`)."""
        return tuple(self.row_step(r) for r in range(self.n_rows))


def _finite(name: str, value: Any) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise OptionError(f"{name} = {value!r} is not a number") from None
    if not math.isfinite(v):
        raise OptionError(f"{name} = {value!r} is not allowed: must be finite")
    return v


def default_step_size(settings: SimulationSettings, experiment: DefaultExperiment,
                      components: Sequence[Any]) -> Tuple[DefaultExperiment, Optional[str]]:
    """The experiment with a step size when neither ``settings`` nor the SSD's annotation gives one: the smallest
    DefaultExperiment stepSize of ``components`` (``default_step_size_s``), so that no component is stepped
    coarser than its author asks; and the one-line note saying so (None when nothing was filled in).

    OptionError when no component declares one either.
    """
    if settings.step_size_s is not None or experiment.step_size is not None:
        return experiment, None
    declared = [(float(step), comp.name) for comp in components
                if (step := getattr(comp, "default_step_size_s", None)) is not None]
    if not declared:
        names = ", ".join(comp.name for comp in components)
        raise OptionError("no step size: give --step-size or a step-size annotation in the SSD (and none of the "
                          f"components {names} has a DefaultExperiment stepSize)")
    step, name = min(declared)
    note = (f"step size {step:g} s: the smallest DefaultExperiment stepSize of the components (of {name!r}); "
            "the SSD has no step-size annotation and no --step-size was given")
    return DefaultExperiment(experiment.start_time, experiment.stop_time, step), note


MAX_STEPS = 2 ** 53
"""At most this many steps: the step index k, and so t_k = t_start + k h, stays exact in a double."""


def _check_step_count(start: float, stop: float, step: float, span_steps: float) -> None:
    """Refuse a grid whose times cannot be told apart (h below the resolution of t) or counted exactly."""
    if not span_steps <= MAX_STEPS or start + step == start or stop - step == stop:
        raise OptionError(f"step size = {step!r} s is not allowed: {span_steps:.3g} steps from {start!r} to "
                          f"{stop!r} s (at most {MAX_STEPS:.3g}, and t + h must differ from t)")


def resolve_grid(settings: SimulationSettings, experiment: DefaultExperiment) -> TimeGrid:
    """Combine settings and the system's DefaultExperiment into a :class:`TimeGrid`; bad values raise OptionError."""
    start = settings.start_time_s if settings.start_time_s is not None else experiment.start_time
    start = _finite("start time", 0.0 if start is None else start)
    stop = settings.stop_time_s if settings.stop_time_s is not None else experiment.stop_time
    if stop is None:
        raise OptionError("no stop time: give --stop-time or a DefaultExperiment stopTime in the SSD")
    stop = _finite("stop time", stop)
    if not stop > start:
        raise OptionError(f"stop time = {stop!r} s is not allowed: must be > start time {start!r} s")
    step = settings.step_size_s if settings.step_size_s is not None else experiment.step_size
    if step is None:
        raise OptionError("no step size: give --step-size or a step-size annotation in the SSD")
    step = _finite("step size", step)
    if not step > 0.0:
        raise OptionError(f"step size = {step!r} s is not allowed: must be > 0")
    span_steps = (stop - start) / step
    _check_step_count(start, stop, step, span_steps)
    n_steps = max(1, int(round(span_steps)) if abs(span_steps - round(span_steps)) <= _GRID_RTOL * max(1.0, span_steps)
                  else int(math.ceil(span_steps)))
    if settings.output_interval_s is None:
        stride = 1
    else:
        interval = _finite("output interval", settings.output_interval_s)
        ratio = interval / step
        stride = int(round(ratio))
        if stride < 1 or abs(ratio - stride) > _GRID_RTOL * max(1.0, ratio):
            raise OptionError(
                f"output interval = {interval!r} s is not allowed: must be a whole multiple (>= 1) of the step "
                f"size {step!r} s"
            )
    return TimeGrid(start, stop, step, n_steps, stride)
