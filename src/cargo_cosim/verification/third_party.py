"""Check 4, third-party masters on our files: the same ``system.ssp`` at the same step, series against ours.

libcosim and ecos step with a fixed-step Jacobi algorithm, so their series must equal our Jacobi run, value for
value: the FMUs are deterministic and all three masters feed them the same inputs at the same times. The rows
compare every recorded output of every component as ``max_k |theirs - ours| / (max ours - min ours)`` with
tolerance 1e-9 (issue 6): rounding differences only (the masters do not compute anything on the values; an
input transported one step late or a parameter binding missed would show as an O(1) error).

Per host (see :mod:`.hosts` for invocations and quirks):

* libcosim (libcosimpy) in a child process, SSD bindings applied by libcosim itself;
* ecos through libecosc (ecospy) in a child process, full precision, ``init(.., "paper-sine")``. ecos records
  direct-feedthrough outputs after the connection transfer, our master before it (:mod:`.feedthrough`): for
  those outputs ecos is compared with the after-input values rebuilt from our own states, still at 1e-9;
* the native ``ecos`` executable (CSV): the text has six decimals, so the tolerance there is the rounding
  0.5e-6 (absolute, in the variable's unit) plus 1e-9 of the range;
* FMPy ``simulate_ssp``: it ignores the SSD's ParameterBindings, so it gets the values our reader resolved from
  the same file as its ``parameter_set``; it records no t_0 row, its inputs start at 0.0 and it has no
  initialization propagation. Rows t_1..t_N are compared; any difference caused by the missing initialization
  would show up here (the system's initial outputs are all 0, so none is expected).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from ..master import Algorithm, SimulationResult
from ..ssp import FlatSystem
from .common import load, run_ours, signal_range
from .feedthrough import feedthrough_outputs, fresh_feedthrough
from .hosts import (CSV_RESOLUTION, HostError, HostRequest, HostRun, HostUnavailable, run_fmpy_ssp,
                    run_isolated)
from .rows import CheckRow, failure_row, range_row

CHECK = "third-party"
RANGE_TOL = 1e-9
HOSTS = ("libcosim", "ecos-lib", "ecos-cli", "fmpy-ssp")
#: ParameterSet name of the SSD's inline bindings (ecos applies bindings by name only).
DEFAULT_BINDING_NAME = "paper-sine"


def compared_outputs(system: FlatSystem) -> Tuple[str, ...]:
    """Every Real output of every component (the inputs are their sources' outputs, compared there)."""
    from fmpy import read_model_description

    names = []
    for comp in system.components:
        md = read_model_description(str(comp.fmu_path), validate=False)
        names += [f"{comp.name}.{v.name}" for v in md.modelVariables if v.causality == "output" and v.type == "Real"]
    return tuple(names)


def resolved_start_values(system: FlatSystem) -> Dict[str, object]:
    """``component.variable`` -> value of every binding our reader resolved (for hosts that cannot read them)."""
    return {f"{c.name}.{k}": v for c in system.components for k, v in c.start_values.items()}


@dataclass(frozen=True)
class ThirdPartyOutcome:
    rows: List[CheckRow]
    ours: SimulationResult
    runs: Dict[str, HostRun] = field(default_factory=dict)
    unavailable: Dict[str, str] = field(default_factory=dict)


def compare_run(run: HostRun, ours: SimulationResult, variables: Sequence[str], *, check: str = CHECK,
                abs_allowance: float = 0.0, tol: float = RANGE_TOL, note: str = "",
                replaced: Optional[Dict[str, np.ndarray]] = None) -> List[CheckRow]:
    """One row per variable: max |theirs - ours| / range(ours) on the host's grid points, tolerance ``tol`` plus
    ``abs_allowance`` / range (the rounding of a text format). ``replaced`` gives reference series to use
    instead of our recorded ones (the after-input feedthrough values for ecos)."""
    k = np.rint((run.time_s - ours.time_s[0]) / (ours.time_s[1] - ours.time_s[0])).astype(int)
    replaced = replaced or {}
    rows = []
    for name in variables:
        mine = replaced[name] if name in replaced else ours.column(name)
        diff = float(np.max(np.abs(run.column(name) - mine[k])))
        rng = signal_range(mine)
        tolerance = tol + (abs_allowance / rng if rng > 0 else 0.0)
        text = note or f"max|diff| / range over {len(k)} points"
        if name in replaced:
            text += "; feedthrough output vs our after-input value"
        rows.append(range_row(check, f"{run.tool} vs ours Jacobi", name, diff, rng, tolerance, "", text))
    return rows


def third_party_check(ssp_path: Path, *, stop_time_s: float = 10.0, step_size_s: Optional[float] = None,
                      hosts: Sequence[str] = HOSTS, variant: Optional[str] = None,
                      parameter_set_name: Optional[str] = DEFAULT_BINDING_NAME) -> ThirdPartyOutcome:
    """Run ``ssp_path`` (its own bindings) in each host and in our master (Jacobi) and compare every output."""
    system = load(ssp_path, variant=variant)
    h = step_size_s or system.default_experiment.step_size
    variables = compared_outputs(system)
    ours = run_ours(system, algorithm=Algorithm.JACOBI, step_size_s=h, stop_time_s=stop_time_s, record=variables)
    fresh = {name: series for name, series in fresh_feedthrough(system, ours).items()
             if name in feedthrough_outputs(system) and name in variables}
    rows: List[CheckRow] = []
    runs: Dict[str, HostRun] = {}
    unavailable: Dict[str, str] = {}
    for host in hosts:
        request = HostRequest(
            ssp_path=Path(ssp_path), step_size_s=h, stop_time_s=stop_time_s, variables=variables,
            parameter_set=parameter_set_name if host.startswith("ecos") else None,
            start_values=resolved_start_values(system) if host == "fmpy-ssp" else {},
        )
        try:
            run = run_fmpy_ssp(request) if host == "fmpy-ssp" else run_isolated(host, request)
        except HostUnavailable as exc:
            unavailable[host] = str(exc)
            rows.append(failure_row(CHECK, host, "ran the system", f"not available: {exc}"))
            continue
        except HostError as exc:
            rows.append(failure_row(CHECK, host, "ran the system", str(exc)))
            continue
        runs[host] = run
        if host == "ecos-cli":
            rows += compare_run(run, ours, variables, abs_allowance=0.5 * CSV_RESOLUTION, replaced=fresh,
                                note="CSV text: 0.5e-6 absolute rounding allowed + 1e-9 of the range")
        elif host == "ecos-lib":
            rows += compare_run(run, ours, variables, replaced=fresh)
        else:
            rows += compare_run(run, ours, variables)
    return ThirdPartyOutcome(rows=rows, ours=ours, runs=runs, unavailable=unavailable)
