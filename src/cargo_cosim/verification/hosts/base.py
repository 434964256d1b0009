"""What every third-party host adapter takes and returns.

A host adapter runs an SSP system (``.ssp`` archive, as ``cargo-cosim build`` packs it) in a co-simulation tool
that is not ours (libcosim, ecos, FMPy's own SSP runner) and returns the recorded series on the communication
grid ``t_k = t_start + k h`` (k = 0..N), keyed ``component.variable`` like our master's result, so that the
comparison (:mod:`cargo_cosim.verification.third_party`) needs no knowledge of the tool.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Dict, Mapping, Optional, Tuple

import numpy as np

from ...errors import SimulationError, UserInputError


class HostError(SimulationError):
    """A third-party host failed to load or run the system (the message names the tool and what it said)."""


class HostUnavailable(UserInputError):
    """A third-party host is not installed or cannot start here (e.g. a missing shared library)."""


@dataclass(frozen=True)
class HostRequest:
    """One run of an SSP system by a third-party host.

    ``variables`` are ``component.variable`` names to record. ``parameter_set`` names a ParameterSet of the SSD's
    own (inline) ParameterBindings, for tools that choose bindings by name (ecos' ``--parameterSet``); None = the
    tool's default. ``start_values`` (``component.variable`` -> value) are set before initialization, on top of
    whatever the tool applied from the SSD: the way to give a tool the values of an external .ssv parameter set
    that it cannot read itself.
    """

    ssp_path: Path
    step_size_s: float
    stop_time_s: float
    variables: Tuple[str, ...]
    start_time_s: float = 0.0
    parameter_set: Optional[str] = None
    start_values: Mapping[str, float] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if not (self.step_size_s > 0.0 and math.isfinite(self.step_size_s)):
            raise UserInputError(f"step_size_s = {self.step_size_s!r} s is not allowed: must be > 0 and finite")
        if not self.stop_time_s > self.start_time_s:
            raise UserInputError(
                f"stop_time_s = {self.stop_time_s!r} s must be > start_time_s = {self.start_time_s!r} s"
            )
        if not self.variables:
            raise UserInputError("variables: at least one 'component.variable' to record is required")
        for name in self.variables:
            split_name(name)
        object.__setattr__(self, "ssp_path", Path(self.ssp_path))
        object.__setattr__(self, "variables", tuple(self.variables))

    @property
    def n_steps(self) -> int:
        """Number of communication steps: round((stop - start) / h), refusing a stop time off the grid."""
        span = (self.stop_time_s - self.start_time_s) / self.step_size_s
        n = int(round(span))
        if abs(span - n) > 1e-9 * max(1.0, span):
            raise UserInputError(
                f"stop_time_s - start_time_s = {self.stop_time_s - self.start_time_s!r} s is not a whole number "
                f"of steps of {self.step_size_s!r} s"
            )
        return n

    def grid_s(self) -> np.ndarray:
        """The communication grid t_k = t_start + k h, k = 0..N (computed, never accumulated)."""
        return self.start_time_s + self.step_size_s * np.arange(self.n_steps + 1, dtype=float)


@dataclass(frozen=True)
class HostRun:
    """Series recorded by a host: ``series[name][k]`` is ``name`` at ``time_s[k]``.

    ``invocation`` is the exact command line or API call sequence used, for the report; ``notes`` list the
    tool's quirks that the adapter worked around.
    """

    tool: str
    version: str
    invocation: str
    time_s: np.ndarray
    series: Dict[str, np.ndarray]
    notes: Tuple[str, ...] = ()
    wall_time_s: float = 0.0

    def column(self, name: str) -> np.ndarray:
        try:
            return self.series[name]
        except KeyError:
            raise KeyError(f"{self.tool} did not record {name!r} (recorded: {', '.join(self.series)})") from None


def split_name(name: str) -> Tuple[str, str]:
    """``"cargo.z_cargo"`` -> ``("cargo", "z_cargo")``; the component is everything before the first dot."""
    component, dot, variable = name.partition(".")
    if not dot or not component or not variable:
        raise UserInputError(f"variable name {name!r} must be 'component.variable'")
    return component, variable


def grid_indices(time_s: np.ndarray, request: HostRequest, tool: str) -> np.ndarray:
    """Index k of every time point on the request's grid; HostError if a time is off the grid."""
    k = np.rint((np.asarray(time_s, dtype=float) - request.start_time_s) / request.step_size_s).astype(np.int64)
    off = np.abs(request.start_time_s + k * request.step_size_s - time_s) > 1e-6 * request.step_size_s
    if np.any(off):
        bad = float(np.asarray(time_s)[np.argmax(off)])
        raise HostError(f"{tool}: sample at t = {bad!r} s is not on the grid of step {request.step_size_s!r} s")
    return k


def require_complete(run_series: Mapping[str, np.ndarray], time_s: np.ndarray, request: HostRequest,
                     tool: str) -> None:
    """HostError unless every requested variable has one value per grid point t_0..t_N."""
    n = request.n_steps + 1
    if len(time_s) != n:
        raise HostError(f"{tool}: recorded {len(time_s)} time points, expected {n} (t = {request.start_time_s}.."
                        f"{request.stop_time_s} s step {request.step_size_s} s)")
    missing = [v for v in request.variables if v not in run_series]
    if missing:
        raise HostError(f"{tool}: did not record {', '.join(missing)}")
    for name in request.variables:
        if len(run_series[name]) != n:
            raise HostError(f"{tool}: {name} has {len(run_series[name])} samples, expected {n}")
