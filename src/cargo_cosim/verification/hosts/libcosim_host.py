"""Run an SSP system in libcosim (Open Simulation Platform's C++ engine) through ``libcosimpy``.

Invocation (libcosimpy 0.0.6)::

    execution = CosimExecution.from_ssp_file(ssp_path=str(ssp), step_size=h_ns)   # h in integer nanoseconds
    observer = CosimObserver.create_time_series(); execution.add_observer(observer)
    observer.start_time_series(slave_index, value_reference, CosimVariableType.REAL)  # per variable
    execution.real_initial_value(slave_index, value_reference, value)                # request.start_values
    execution.simulate_until(t_stop_ns)
    observer.time_series_real_samples(slave_index, value_reference, from_step, sample_count)

libcosim's fixed-step algorithm is Jacobi: every slave steps from the values of t_k, then all connections are
transferred. The SSD's component ParameterBindings are applied (the first ParameterSet of each component is the
default set); system-level bindings and external .ssv parameter sets of the archive are not, so those values come
in through ``request.start_values``. Time is integer nanoseconds: the step must be a whole number of ns.

Quirks worked around here:

* ``from_ssp_file`` without ``step_size`` segfaults (exit 139, seen with libcosimpy 0.0.6) when the SSD has no
  ``osp:FixedStepAlgorithm`` annotation: the step is always given, so the adapter also runs SSDs without one.
* ``CosimObserver.create_time_series()`` keeps only the last 10000 samples (older ones are gone): the observer is
  created with a buffer of N + 1 samples.
* ``time_series_real_samples`` trims its result by counting zero entries of the step-number array, which also
  counts the genuine step 0, so the last sample is dropped whenever the range starts at step 0. Step 0 is
  therefore read alone (a two-sample request starting at 0 returns exactly it) and steps 1..N are read from
  ``from_step=1``, where no genuine zero is present.
* A time-series observer records a connected *input* before the connection transfer of the same step (one step
  late); compare outputs, which are recorded after the step that computed them.
"""

from __future__ import annotations

import time
from typing import Dict, List, Tuple

import numpy as np

from .base import HostError, HostRequest, HostRun, HostUnavailable, grid_indices, require_complete, split_name

TOOL = "libcosim"
NS_PER_S = 1_000_000_000


def _import():
    try:
        from libcosimpy import CosimLogging
        from libcosimpy.__about__ import __version__
        from libcosimpy._internal import get_last_error_message
        from libcosimpy.CosimEnums import CosimVariableType
        from libcosimpy.CosimExecution import CosimExecution
        from libcosimpy.CosimObserver import CosimObserver
    except (ImportError, OSError) as exc:  # OSError: libcosimc.so cannot be loaded
        raise HostUnavailable(f"{TOOL}: libcosimpy is not usable here: {exc}") from exc
    return CosimLogging, __version__, CosimVariableType, CosimExecution, CosimObserver, get_last_error_message


def to_nanoseconds(t_s: float, what: str) -> int:
    """Seconds -> integer nanoseconds; HostError if ``t_s`` is not a whole number of ns (libcosim's time unit)."""
    t_ns = int(round(t_s * NS_PER_S))
    if abs(t_ns - t_s * NS_PER_S) > 1e-3:
        raise HostError(f"{TOOL}: {what} = {t_s!r} s is not a whole number of nanoseconds")
    return t_ns


def run_libcosim(request: HostRequest) -> HostRun:
    """Run ``request.ssp_path`` in libcosim at the fixed step ``request.step_size_s``; see the module docstring."""
    CosimLogging, version, VarType, CosimExecution, CosimObserver, last_error = _import()
    CosimLogging.log_output_level(CosimLogging.CosimLogLevel.ERROR)
    h_ns = to_nanoseconds(request.step_size_s, "step_size_s")
    stop_ns = to_nanoseconds(request.stop_time_s, "stop_time_s")
    n_steps = request.n_steps
    started = time.perf_counter()
    try:
        # Quirk: without step_size libcosimc segfaults on this system; always pass it.
        execution = CosimExecution.from_ssp_file(ssp_path=str(request.ssp_path), step_size=h_ns)
    except AssertionError as exc:
        raise HostError(f"{TOOL}: cannot load {request.ssp_path}: {last_error() or exc}") from None
    slaves = {info.name.decode(): info.index for info in execution.slave_infos()}
    variables: Dict[Tuple[int, str], object] = {}
    for index in slaves.values():
        for var in execution.slave_variables(index):
            variables[(index, var.name.decode())] = var

    def lookup(name: str):
        component, variable = split_name(name)
        if component not in slaves:
            raise HostError(f"{TOOL}: no component {component!r} in {request.ssp_path} (has {', '.join(slaves)})")
        var = variables.get((slaves[component], variable))
        if var is None:
            raise HostError(f"{TOOL}: component {component!r} has no variable {variable!r}")
        return slaves[component], var

    calls: List[str] = [f"CosimExecution.from_ssp_file(ssp_path={str(request.ssp_path)!r}, step_size={h_ns})"]
    for name, value in request.start_values.items():
        index, var = lookup(name)
        kind = VarType(var.type)
        if kind is VarType.REAL:
            ok = execution.real_initial_value(index, var.reference, float(value))
        elif kind is VarType.INTEGER:
            ok = execution.integer_initial_value(index, var.reference, int(value))
        elif kind is VarType.BOOLEAN:
            ok = execution.boolean_initial_value(index, var.reference, bool(value))
        else:
            ok = execution.string_initial_value(index, var.reference, str(value))
        if not ok:
            raise HostError(f"{TOOL}: setting the initial value {name} = {value!r} failed: {last_error()}")
    if request.start_values:
        calls.append(f"execution.*_initial_value(...) for {len(request.start_values)} start values")

    # Quirk: the default time-series buffer holds 10000 samples; size it for the whole run.
    observer = CosimObserver.create_time_series(buffer_size=n_steps + 1)
    execution.add_observer(observer)
    calls.append(f"CosimObserver.create_time_series(buffer_size={n_steps + 1}); execution.add_observer(observer)")
    observed = {}
    for name in request.variables:
        index, var = lookup(name)
        kind = VarType(var.type)
        if kind not in (VarType.REAL, VarType.INTEGER):
            raise HostError(f"{TOOL}: {name} is {kind.name}; the time-series observer records Real and Integer")
        observer.start_time_series(index, var.reference, kind)
        observed[name] = (index, var.reference, kind)
    calls.append(f"observer.start_time_series(...) for {len(observed)} variables")
    if not execution.simulate_until(stop_ns):
        raise HostError(f"{TOOL}: simulate_until({stop_ns}) failed: {last_error()}")
    calls.append(f"execution.simulate_until({stop_ns})")
    status = execution.status()
    if status.current_time != stop_ns:
        raise HostError(f"{TOOL}: stopped at {status.current_time} ns, expected {stop_ns} ns: {last_error()}")

    series: Dict[str, np.ndarray] = {}
    time_s = None
    for name, (index, reference, kind) in observed.items():
        read = observer.time_series_real_samples if kind is VarType.REAL else observer.time_series_integer_samples
        # Quirk: the trim counts the genuine step 0 as padding; read step 0 alone, then steps 1..N.
        t0, s0, v0 = read(index, reference, from_step=0, sample_count=2)
        t_rest, s_rest, v_rest = read(index, reference, from_step=1, sample_count=n_steps + 1)
        steps = list(s0[:1]) + list(s_rest)
        t_ns = np.asarray(list(t0[:1]) + list(t_rest), dtype=np.int64)
        values = np.asarray(list(v0[:1]) + list(v_rest), dtype=float)
        if steps != list(range(len(steps))):
            raise HostError(f"{TOOL}: {name}: step numbers are not 0..N consecutive (got {steps[:3]}..)")
        t_series = t_ns / NS_PER_S
        grid_indices(t_series, request, TOOL)
        if time_s is None:
            time_s = t_series
        series[name] = values
    calls.append("observer.time_series_real_samples(i, vr, from_step=0, sample_count=2)[0] + "
                 f"(i, vr, from_step=1, sample_count={n_steps + 1})")
    del execution
    assert time_s is not None
    require_complete(series, time_s, request, TOOL)
    return HostRun(
        tool=TOOL, version=f"libcosimpy {version}", invocation="; ".join(calls), time_s=time_s, series=series,
        notes=("step size always given (libcosimc segfaults without one if the SSD lacks the OSP annotation)",
               f"time-series buffer sized {n_steps + 1} (default keeps the last 10000 samples)",
               "time_series_real_samples drops the last sample when reading from step 0: step 0 read alone"),
        wall_time_s=time.perf_counter() - started,
    )
