"""What a Dask worker process runs for one case: the same loader and master as ``run_ssp``, then the metrics.

Top-level functions only (Dask pickles them by reference). A failing case never raises out of :func:`run_case`: its
error becomes part of the row, so the sweep goes on.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from typing import Dict, Optional, Tuple

from .cases import Case
from .metrics import METRIC_FIELDS, case_metrics

# RoadProfile's ``profile`` parameter: 1 ISO 8608 harmonic superposition, 2 the paper's filtered white noise.
ROAD_PROFILE_HARMONIC = 1
ROAD_PROFILE_FILTERED_NOISE = 2


@dataclass(frozen=True)
class SweepSettings:
    """Options shared by every case of one sweep (what makes two sweeps comparable)."""

    system_path: str
    stop_time_s: Optional[float] = None
    step_size_s: Optional[float] = None
    parameter_set: Optional[str] = None
    variant: Optional[str] = None
    overrides: Tuple[str, ...] = ()
    road_component: str = "road"
    road_profile: int = ROAD_PROFILE_FILTERED_NOISE

    def as_dict(self) -> Dict[str, object]:
        return {
            "system_path": str(Path(self.system_path).resolve()),
            "stop_time_s": self.stop_time_s,
            "step_size_s": self.step_size_s,
            "parameter_set": self.parameter_set,
            "variant": self.variant,
            "overrides": list(self.overrides),
            "road_component": self.road_component,
            "road_profile": self.road_profile,
        }

    def case_overrides(self, case: Case) -> Tuple[str, ...]:
        """The sweep's own ``--set`` strings, then the road profile and the case (these win)."""
        return tuple(self.overrides) + (f"{self.road_component}.profile={self.road_profile}",) + case.overrides(
            self.road_component
        )


CASE_FIELDS = ("case_id", "speed_kmh", "road_class", "seed", "status") + METRIC_FIELDS + ("wall_time_s", "error")


def check_settings(settings: SweepSettings, cases) -> None:
    """Refuse bad options before the first case runs (UserInputError, exit 2): the system, variant, parameter
    set and ``--set`` overrides load with the first and the last case's road settings, every start value names
    a variable, every connection fits, and the time grid (stop time, step) is valid."""
    from ..master import SimulationSettings, build_components
    from ..master.engine import _check_start_values
    from ..master.settings import resolve_grid
    from ..master.validate import resolve_connections
    from ..ssp import load_system

    for case in {cases[0].case_id: cases[0], cases[-1].case_id: cases[-1]}.values():
        system = load_system(settings.system_path, variant=settings.variant, parameter_set=settings.parameter_set,
                             overrides=settings.case_overrides(case))
        resolve_grid(SimulationSettings(stop_time_s=settings.stop_time_s, step_size_s=settings.step_size_s),
                     system.default_experiment)
        components = build_components(system)
        _check_start_values(system, components)
        resolve_connections(system, components)


def run_case(settings: SweepSettings, case: Case) -> Dict[str, object]:
    """Run one case; return a row of :data:`CASE_FIELDS` with ``status`` "ok" or "failed" (and the error text)."""
    from ..master import SimulationSettings, simulate  # imported in the worker: keeps the scheduler light
    from ..ssp import load_system

    row: Dict[str, object] = {
        "case_id": case.case_id,
        "speed_kmh": case.speed_kmh,
        "road_class": case.road_class,
        "seed": case.seed,
        "status": "failed",
        "error": "",
    }
    row.update({name: "" for name in METRIC_FIELDS})
    started = time.perf_counter()
    try:
        system = load_system(
            settings.system_path,
            variant=settings.variant,
            parameter_set=settings.parameter_set,
            overrides=settings.case_overrides(case),
        )
        result = simulate(
            system,
            SimulationSettings(stop_time_s=settings.stop_time_s, step_size_s=settings.step_size_s, progress=False),
        )
        if result.error:
            row["error"] = result.error
        else:
            row.update(case_metrics(result.time_s, result.names, result.values).as_row())
            row["status"] = "ok"
    except Exception as exc:  # noqa: BLE001 - a failed case is data, not a crash of the sweep
        row["error"] = f"{type(exc).__name__}: {exc}"
    row["wall_time_s"] = round(time.perf_counter() - started, 3)
    row["error"] = " ".join(str(row["error"]).split())  # one line in the CSV
    return row
