"""Check 4, third-party masters on our files: the same ``system.ssp`` at the same step, series against ours.

libcosim and ecos step with a fixed-step Jacobi algorithm, so their series must equal our Jacobi run, value for
value: the FMUs are deterministic and all three masters feed them the same inputs at the same times. The rows
compare every recorded output of every component as ``max_k |theirs - ours| / (max ours - min ours)`` with
tolerance 1e-9 (issue 6): rounding differences only (the masters do not compute anything on the values; an
input transported one step late or a parameter binding missed would show as an O(1) error).

Outputs with direct feedthrough (``cargo.F_platform``, ``tension_*``, ``length_*``, ``tension_max``,
``utilization``, ``vehicle.a_platform``) are recorded at t_k with the inputs of t_k by our master and ecos, with
the inputs of t_(k-1) by libcosim and FMPy (:data:`RECORDS_AFTER_INPUTS`, :mod:`.feedthrough`). ecos is compared
with our raw rows; libcosim and FMPy with our rows rebuilt as stale from our own states
(:func:`~.feedthrough.stale_feedthrough`), each such row saying so in its note; same 1e-9 of the range.

Per host (see :mod:`.hosts` for invocations and quirks):

* libcosim (libcosimpy) in a child process, SSD bindings applied by libcosim itself;
* ecos through libecosc (ecospy) in a child process, full precision, ``init(.., "paper-sine")``;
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
from typing import Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np

from ..master import Algorithm, SimulationResult
from ..ssp import FlatSystem
from . import progress
from .common import load, run_ours, signal_range
from .feedthrough import AFTER_INPUT_NOTE, STALE_NOTE, STALE_REBUILD_NEEDS, feedthrough_outputs, stale_feedthrough
from .hosts import CSV_RESOLUTION, HostError, HostRequest, HostRun, HostUnavailable, run_fmpy_ssp, run_isolated
from .rows import CheckRow, failure_row, range_row

CHECK = "third-party"
RANGE_TOL = 1e-9
HOSTS = ("libcosim", "ecos-lib", "ecos-cli", "fmpy-ssp")
#: ParameterSet name of the SSD's inline bindings (ecos applies bindings by name only).
DEFAULT_BINDING_NAME = "paper-sine"
#: Per host: whether it records a direct-feedthrough output at t_k after the inputs of t_k are set (as our master
#: does: compared with our raw rows) or right after doStep, with the inputs of t_(k-1) (our rows made stale).
RECORDS_AFTER_INPUTS = {"libcosim": False, "ecos-lib": True, "ecos-cli": True, "fmpy-ssp": False}


def compared_outputs(system: FlatSystem) -> Tuple[str, ...]:
    """Every Real (FMI 2.0) or Float64 (FMI 3.0) output of every component (the inputs are their sources'
    outputs, compared there)."""
    from fmpy import read_model_description

    names = []
    for comp in system.components:
        md = read_model_description(str(comp.fmu_path))
        names += [f"{comp.name}.{v.name}" for v in md.modelVariables if v.causality == "output"
                  and v.type in ("Real", "Float64")]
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
                replaced: Optional[Mapping[str, np.ndarray]] = None, notes: Optional[Mapping[str, str]] = None,
                tool: Optional[str] = None) -> List[CheckRow]:
    """One row per variable: max |theirs - ours| / range(ours) on the host's grid points, tolerance ``tol`` plus
    ``abs_allowance`` / range (the rounding of a text format). ``replaced`` gives reference series to use instead
    of our recorded ones (our feedthrough rows made stale, for hosts that record them so); ``notes`` text appended
    to the note of a variable's row; ``tool`` the row's tool (default "<host tool> vs ours Jacobi")."""
    k = np.rint((run.time_s - ours.time_s[0]) / (ours.time_s[1] - ours.time_s[0])).astype(int)
    replaced, notes = replaced or {}, notes or {}
    rows = []
    for name in variables:
        mine = replaced[name] if name in replaced else ours.column(name)
        diff = float(np.max(np.abs(run.column(name) - mine[k])))
        rng = signal_range(mine)
        tolerance = tol + (abs_allowance / rng if rng > 0 else 0.0)
        text = note or f"max|diff| / range over {len(k)} points"
        if name in notes:
            text += "; " + notes[name]
        rows.append(range_row(check, tool or f"{run.tool} vs ours Jacobi", name, diff, rng, tolerance, "", text))
    return rows


def feedthrough_references(system: FlatSystem, ours: SimulationResult, variables: Sequence[str], tool: str,
                           records_after_inputs: bool,
                           stale: Optional[Mapping[str, np.ndarray]] = None) -> Tuple[Dict[str, np.ndarray],
                                                                                     Dict[str, str]]:
    """(replaced series, notes) for :func:`compare_run` of a host ``tool`` on the feedthrough outputs among
    ``variables``: none replaced for a host that records after the inputs (ecos), our rows made stale for one
    that records before (libcosim, FMPy). ``stale``: :func:`stale_feedthrough` of ``ours`` if already computed.
    A feedthrough output that :func:`stale_feedthrough` cannot rebuild stays compared with our raw row, and
    its note says so (it will fail for a stale-recording host: a new feedthrough output needs a rebuild)."""
    names = sorted(feedthrough_outputs(system) & set(variables))
    if records_after_inputs:
        return {}, {n: AFTER_INPUT_NOTE.format(tool=tool) for n in names}
    stale = stale if stale is not None else stale_feedthrough(system, ours)
    replaced = {n: np.asarray(stale[n]) for n in names if n in stale}
    notes = {n: STALE_NOTE.format(tool=tool) if n in replaced else
             f"feedthrough output that {tool} records stale, no stale rebuild known: compared with our raw row"
             for n in names}
    return replaced, notes


def third_party_check(ssp_path: Path, *, stop_time_s: float = 10.0, step_size_s: Optional[float] = None,
                      hosts: Sequence[str] = HOSTS, variant: Optional[str] = None,
                      parameter_set_name: Optional[str] = DEFAULT_BINDING_NAME) -> ThirdPartyOutcome:
    """Run ``ssp_path`` (its own bindings) in each host and in our master (Jacobi) and compare every output."""
    system = load(ssp_path, variant=variant)
    h = step_size_s or system.default_experiment.step_size
    variables = compared_outputs(system)
    record = tuple(variables) + tuple(n for n in STALE_REBUILD_NEEDS if n not in variables)
    ours = run_ours(system, algorithm=Algorithm.JACOBI, step_size_s=h, stop_time_s=stop_time_s, record=record)
    stale: Optional[Dict[str, np.ndarray]] = None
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
            if host == "fmpy-ssp":
                with progress.step(f"FMPy simulate_ssp, {stop_time_s:g} s"):
                    run = run_fmpy_ssp(request)
            else:
                run = run_isolated(host, request)
        except HostUnavailable as exc:
            unavailable[host] = str(exc)
            rows.append(failure_row(CHECK, host, "ran the system", f"not available: {exc}"))
            continue
        except HostError as exc:
            rows.append(failure_row(CHECK, host, "ran the system", str(exc)))
            continue
        runs[host] = run
        after = RECORDS_AFTER_INPUTS[host]
        if not after and stale is None:
            stale = stale_feedthrough(system, ours)
        replaced, notes = feedthrough_references(system, ours, variables, run.tool, after, stale)
        if host == "ecos-cli":
            rows += compare_run(run, ours, variables, abs_allowance=0.5 * CSV_RESOLUTION, replaced=replaced,
                                notes=notes, note="CSV text: 0.5e-6 absolute rounding allowed + 1e-9 of the range")
        else:
            rows += compare_run(run, ours, variables, replaced=replaced, notes=notes)
    return ThirdPartyOutcome(rows=rows, ours=ours, runs=runs, unavailable=unavailable)
