"""Issue 7 in the verify report: the 6-DOF cargo under braking and cornering against its own EN 12195-1 balances.

Each manoeuvre variant of ``ssp/`` (``braking-0p8g-6dof``, ``cornering-0p5g-6dof``) runs through ``run_ssp``'s master;
the CargoSecuring6DOF FMU reports, as calculated parameters, the accelerations at which the friction + lashing
force balance predicts sliding (longitudinal, lateral) and the moment balance predicts tipping (lateral)
(physics.cargo6dof_analysis). A row passes when the run's ``sliding`` / ``tipping`` flags agree with those
predictions for the manoeuvre's largest acceleration. Prediction and run share the rope and friction model, so this
checks the integration (contact, friction, ropes), not the model; the model itself is checked by
tests/physics/test_cargo6dof_*.py (static balance, stiffness, energy, onset ramps of 0.15-15 m/s3 within 0.5 %)
and against MuJoCo by ``six_dof_mujoco``.
"""

from __future__ import annotations

from pathlib import Path
from typing import List

import numpy as np

from ..errors import SimulationError
from . import progress
from .rows import CheckRow, abs_row

CHECK = "six-dof"
# variant -> (manoeuvre output that drives it, onset parameters: (flag, calculated parameter))
MANOEUVRES = {
    "braking-0p8g-6dof": ("manoeuvre.a_longitudinal", (("sliding", "a_sliding_longitudinal"),)),
    "cornering-0p5g-6dof": ("manoeuvre.a_lateral",
                            (("sliding", "a_sliding_lateral"), ("tipping", "a_tipping_lateral"))),
}
RECORD = ("cargo.sliding", "cargo.tipping", "cargo.lift_off", "cargo.utilization", "cargo.sliding_distance")


def manoeuvre_rows(ssp_path: Path, stop_time_s: float | None = None) -> List[CheckRow]:
    """One row per (variant, flag): observed flag vs the balance's prediction at the largest |acceleration|."""
    from ..master import SimulationSettings, simulate
    from ..ssp import load_system

    rows: List[CheckRow] = []
    for variant, (drive, onsets) in MANOEUVRES.items():
        flat = load_system(ssp_path, variant=variant)
        settings = SimulationSettings(stop_time_s=stop_time_s, output_interval_s=0.005, record=RECORD + (drive,),
                                      snapshot=tuple(f"cargo.{p}" for _, p in onsets))
        with progress.step(f"run_ssp variant {variant}"):
            result = simulate(flat, settings)
        if result.error is not None:
            raise SimulationError(f"variant {variant}: {result.error}")
        a_max = float(np.max(np.abs(result.column(drive))))
        for flag, onset_name in onsets:
            onset = float(result.snapshot[f"cargo.{onset_name}"])
            predicted = a_max > onset
            observed = bool(np.any(result.column(f"cargo.{flag}") > 0.5))
            rows.append(abs_row(
                CHECK, "run_ssp Gauss-Seidel h=1 ms", f"{variant}: {flag} (1 = yes)", float(observed),
                float(predicted), 0.0,
                note=(f"max |{drive.split('.')[1]}| = {a_max:.3f} m/s2 vs predicted onset {onset_name} = "
                      f"{onset:.3f} m/s2 ({'above' if predicted else 'below'}); max utilization "
                      f"{float(np.max(result.column('cargo.utilization'))):.3f}, sliding distance "
                      f"{1e3 * float(np.max(np.abs(result.column('cargo.sliding_distance')))):.3g} mm"),
            ))
    return rows
