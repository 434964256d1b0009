"""The cargo-securing post-processor: what ``run_ssp`` records for a cargo-securing component and what it prints.

Registered by :mod:`cargo_cosim.cargo` (the hook: :mod:`cargo_cosim.report.postprocess`). For every component
that :func:`~.verdict.is_securing_component` recognises it asks the runner to record

- the variables the verdict uses (:func:`~.verdict.securing_record`) and the platform displacement: the output
  that feeds the component's ``z_platform`` input unchanged (e.g. ``vehicle.z_platform``: under Jacobi the input
  lags it by a step), else that input itself;
- after initialization, the calculated parameters of :data:`~.verdict.SECURING_PARAMETERS` it has;

streams the rows through a :class:`~.verdict.SecuringVerdictSink` and, after the run, prints
:func:`~.verdict.format_verdict` and draws :func:`~.figure.plot_securing` for ``--plot``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Mapping, Optional, Sequence

import numpy as np

from ..master.component import Component
from ..report.postprocess import Attachment, Finding
from ..ssp.flat import FlatSystem
from .figure import plot_securing
from .verdict import (
    SECURING_PARAMETERS,
    SecuringVerdict,
    SecuringVerdictSink,
    format_verdict,
    is_securing_component,
    securing_record,
)

PLATFORM_INPUT = "z_platform"
"""The securing component's input of the platform displacement (the CargoSecuring FMUs' connector)."""


def platform_column(system: FlatSystem, component: Component) -> Optional[str]:
    """The output feeding ``component.z_platform`` unchanged (same quantity and unit on both ends), else the
    input itself, else None."""
    for conn in system.connections:
        if (conn.target.component == component.name and conn.target.variable == PLATFORM_INPUT
                and conn.factor == 1.0 and conn.offset == 0.0):
            return str(conn.source)
    return f"{component.name}.{PLATFORM_INPUT}" if PLATFORM_INPUT in component.variables else None


def _finding(verdict: SecuringVerdict) -> Finding:
    """The printed verdict and, for ``--plot``, the securing figure."""

    def plot(path: Path, time_s: np.ndarray, names: Sequence[str], values: np.ndarray,
             units: Sequence[Optional[str]], title: str) -> Path:
        return plot_securing(path, time_s, names, values, units, verdict, title)

    return Finding(format_verdict(verdict), plot)


class SecuringPostProcessor:
    """The post-processor of the kind ``cargo-securing`` (module doc)."""

    kind = "cargo-securing"

    def attach(self, system: FlatSystem, component: Component) -> Optional[Attachment]:
        if not is_securing_component(component.variables):
            return None
        platform = platform_column(system, component)
        sink = SecuringVerdictSink(component.name, platform)

        def finish(snapshot: Mapping[str, float], stop_time_s: Optional[float]) -> Optional[Finding]:
            verdict = sink.verdict(dict(snapshot), stop_time_s)
            return _finding(verdict) if verdict is not None else None

        return Attachment(
            component=component.name,
            record=securing_record(component.name, platform),
            snapshot=tuple(f"{component.name}.{p}" for p in SECURING_PARAMETERS if p in component.variables),
            sink=sink,
            finish=finish,
        )
