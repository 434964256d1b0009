"""Run an SSP system with FMPy's own SSP runner, ``fmpy.ssp.simulation.simulate_ssp``.

Invocation (FMPy 0.3.x)::

    simulate_ssp(ssp_path, start_time=T0, stop_time=T1, step_size=H, parameter_set=ParameterSet(...))

What ``simulate_ssp`` does, read from its source, and what the adapter does about it:

* It ignores the SSD's ParameterBindings (inline and .ssv alike); parameters come only from its
  ``parameter_set`` argument, with hierarchical names (``cargo.m_cargo``). The adapter builds that set from
  ``request.start_values`` (the caller passes the values our SSP reader resolved from the very same file).
  Values are passed as Python numbers: FMPy's Boolean setter tests ``value != 0.0``, so the text ``"false"`` of an
  .ssv would set true.
* Its loop is Jacobi (all FMUs step from the previous connector values, then all connections are applied), but
  it has no initialization propagation: every input starts at 0.0 instead of its source's initial output.
* Row i is labelled t_i but holds the outputs *after* the step t_i -> t_i+1 and there is no row for t_0: the
  adapter relabels row i as t_(i+1) and reports t_1..t_N. Time is accumulated with ``+=`` in its loop (its labels
  drift; the adapter uses the row index instead).
* No unit conversion, no LinearTransformation on connections, no nested-system parameter bindings; parameter
  connectors are recorded as 0.0 (not read back from the FMUs).
* It reads only ``SystemStructure.ssd`` of an archive: a variant .ssd (``literal-eq13``, ``c-vehicle``) cannot
  be chosen (it would have to be unpacked and the variant renamed).
* It unpacks every FMU into a temporary folder per run and removes it afterwards.
"""

from __future__ import annotations

import time
from typing import Dict

import numpy as np

from .base import HostError, HostRequest, HostRun, HostUnavailable, grid_indices

TOOL = "FMPy simulate_ssp"


def run_fmpy_ssp(request: HostRequest) -> HostRun:
    """Run ``request`` with FMPy's ``simulate_ssp``; the result starts at t_1 (FMPy records no t_0 row)."""
    try:
        import fmpy
        from fmpy.ssp.simulation import simulate_ssp
        from fmpy.ssp.ssd import Parameter, ParameterSet
    except ImportError as exc:
        raise HostUnavailable(f"{TOOL}: FMPy is not installed: {exc}") from exc
    parameters = []
    for name, value in request.start_values.items():
        kind = "Boolean" if isinstance(value, bool) else "Integer" if isinstance(value, int) else "Real"
        parameters.append(Parameter(name=name, type=kind, value=value))
    parameter_set = ParameterSet(name="cargo-cosim-resolved", parameters=parameters) if parameters else None
    n = request.n_steps
    started = time.perf_counter()
    try:
        rows = simulate_ssp(str(request.ssp_path), start_time=request.start_time_s, stop_time=request.stop_time_s,
                            step_size=request.step_size_s, parameter_set=parameter_set)
    except Exception as exc:  # noqa: BLE001 - FMPy raises bare Exceptions (schema, FMI status)
        raise HostError(f"{TOOL}: {type(exc).__name__}: {exc}") from None
    wall = time.perf_counter() - started
    # FMPy's `while time < stop_time: ... time += step_size` may do one extra step when the sum drifts below T1.
    if len(rows) < n:
        raise HostError(f"{TOOL}: recorded {len(rows)} rows, expected {n} (t_1..t_N)")
    rows = rows[:n]
    time_s = request.start_time_s + request.step_size_s * np.arange(1, n + 1, dtype=float)
    grid_indices(time_s, request, TOOL)
    series: Dict[str, np.ndarray] = {}
    for name in request.variables:
        if name not in rows.dtype.names:
            raise HostError(f"{TOOL}: did not record {name} (recorded: {', '.join(rows.dtype.names[1:])})")
        series[name] = np.asarray(rows[name], dtype=float)
    invocation = (f"simulate_ssp({str(request.ssp_path)!r}, start_time={request.start_time_s!r}, "
                  f"stop_time={request.stop_time_s!r}, step_size={request.step_size_s!r}, "
                  f"parameter_set=<{len(parameters)} resolved start values>)")
    return HostRun(
        tool=TOOL, version=f"fmpy {fmpy.__version__}", invocation=invocation, time_s=time_s, series=series,
        notes=("SSD ParameterBindings ignored by simulate_ssp: passed as its parameter_set",
               "row i relabelled t_(i+1); no t_0 row", "inputs start at 0.0 (no initialization propagation)"),
        wall_time_s=wall,
    )
