"""Shared by the checks: run our master on a system, read the resolved parameters back as physics objects.

The physics references are built from the *same* values the FMUs get: each component's FMU start values from
its modelDescription, overridden by the system's resolved bindings (``FlatComponent.start_values``).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Dict, Optional, Sequence, Tuple

import numpy as np

from ..errors import SimulationError, UserInputError
from ..master import Algorithm, Extrapolation, SimulationResult, SimulationSettings, simulate
from ..physics.cargo_vertical import CargoVerticalParams, StiffnessModel
from ..physics.en12195 import en12195_required_tension_N
from ..physics.reference import ThreeDofParams
from ..physics.ropes import RopeParams, strength_N
from ..physics.securing_geometry import SecuringGeometry, rope_angles_to_platform_rad
from ..physics.suspension import QuarterVehicleParams
from ..ssp import FlatSystem, load_system
from . import progress

#: What the figures and the monolithic comparison record from the cargo-securing system.
SYSTEM_OUTPUTS: Tuple[str, ...] = (
    "road.z", "road.dz", "vehicle.z_tire", "vehicle.z_platform", "vehicle.v_platform", "cargo.z_cargo",
    "cargo.v_cargo", "cargo.F_platform", "cargo.tension_2", "cargo.tension_5", "cargo.tension_max",
    "cargo.kinetic_energy",
)


@lru_cache(maxsize=16)
def _fmu_start_values(fmu_path: str, mtime_ns: int) -> Dict[str, object]:
    from fmpy import read_model_description

    md = read_model_description(fmu_path)
    out: Dict[str, object] = {}
    for v in md.modelVariables:
        if v.start is None:
            continue
        if v.type == "Real":
            out[v.name] = float(v.start)
        elif v.type in ("Integer", "Enumeration"):
            out[v.name] = int(v.start)
        elif v.type == "Boolean":
            out[v.name] = str(v.start).lower() in ("true", "1")
        else:
            out[v.name] = v.start
    return out


def component_values(system: FlatSystem, component: str) -> Dict[str, object]:
    """Every start value the FMU of ``component`` runs with: modelDescription starts + resolved bindings."""
    comp = system.component(component)
    path = Path(comp.fmu_path)
    values = dict(_fmu_start_values(str(path), path.stat().st_mtime_ns))
    values.update(comp.start_values)
    return values


def three_dof_params(system: FlatSystem) -> ThreeDofParams:
    """Eq. 13's m1..c3 from the system's ``vehicle`` and ``cargo`` components (k3/c3 = k_securing/c_securing)."""
    v, c = component_values(system, "vehicle"), component_values(system, "cargo")
    return ThreeDofParams(m1=v["m_tire"], k1=v["k_tire"], c1=v["c_tire"], m2=v["m_platform"],
                          k2=v["k_suspension"], c2=v["c_suspension"], m3=c["m_cargo"], k3=c["k_securing"],
                          c3=c["c_securing"])


def vehicle_params(system: FlatSystem) -> QuarterVehicleParams:
    v = component_values(system, "vehicle")
    return QuarterVehicleParams(m_tire_kg=v["m_tire"], k_tire_N_per_m=v["k_tire"], c_tire_Ns_per_m=v["c_tire"],
                                m_platform_kg=v["m_platform"], k_suspension_N_per_m=v["k_suspension"],
                                c_suspension_Ns_per_m=v["c_suspension"], k_ground_N_per_m=v.get("k_ground", 0.0),
                                c_ground_Ns_per_m=v.get("c_ground", 0.0))


@dataclass(frozen=True)
class CargoSetup:
    """The cargo component's physics: the vertical model's parameters, the pretension (Eq. 10), the rope strength
    (Eq. 11) and the EN 12195-1 required tension at the corner-rope angle (Eq. 12), all in N, as the FMU computes
    them."""

    params: CargoVerticalParams
    strength_N: float
    pretension_N: float
    en12195_required_N: float


def cargo_setup(system: FlatSystem) -> CargoSetup:
    c = component_values(system, "cargo")
    geometry = SecuringGeometry(c["cargo_length"], c["cargo_width"], c["cargo_height"], c["gap_x"], c["gap_y"])
    rope = RopeParams(c["E_rope"], c["A_rope"], c["pretension_strain"])
    strength = strength_N(c["nominal_load"], c["k_p"], c["k_r"], c["g"])
    params = CargoVerticalParams(c["m_cargo"], StiffnessModel(int(c["stiffness_model"])), c["k_securing"],
                                 c["c_securing"], geometry, rope, strength)
    gamma_1 = float(rope_angles_to_platform_rad(geometry, geometry.nominal_transform)[0])
    required = en12195_required_tension_N(c["m_cargo"], gamma_1, c["mu"], c["f_mu"], c["c_x"], c["c_z"], c["g"])
    return CargoSetup(params=params, strength_N=strength, pretension_N=rope.pretension_N,
                      en12195_required_N=required)


def load(ssp_path: Path, *, variant: Optional[str] = None, parameter_set: Optional[str] = None,
         overrides: Sequence[str] = ()) -> FlatSystem:
    if not Path(ssp_path).exists():
        raise UserInputError(f"{ssp_path}: no such system (run `cargo-cosim build` to pack ssp/build/system.ssp)")
    return load_system(ssp_path, variant=variant, parameter_set=parameter_set, overrides=tuple(overrides))


def run_ours(system: FlatSystem, *, algorithm: Algorithm, step_size_s: Optional[float] = None,
             stop_time_s: Optional[float] = None, record: Optional[Sequence[str]] = SYSTEM_OUTPUTS,
             output_interval_s: Optional[float] = None,
             extrapolation: Extrapolation = Extrapolation.NONE) -> SimulationResult:
    """Our master on ``system``; SimulationError if the run stopped midway."""
    settings = SimulationSettings(stop_time_s=stop_time_s, step_size_s=step_size_s, algorithm=algorithm,
                                  record=None if record is None else tuple(record),
                                  output_interval_s=output_interval_s, extrapolation=extrapolation)
    stop = stop_time_s if stop_time_s is not None else system.default_experiment.stop_time
    with progress.step(f"run_ssp {algorithm.value} {system.name}" + (f", {stop:g} s" if stop else "")
                       + (f" at h = {step_size_s * 1e3:g} ms" if step_size_s else "")):
        result = simulate(system, settings)
    if result.error is not None:
        raise SimulationError(f"run_ssp ({algorithm.name}) stopped at t = {result.time_s[-1]:g} s: {result.error}")
    return result


def signal_range(values: np.ndarray) -> float:
    v = np.asarray(values, dtype=float)
    return float(np.max(v) - np.min(v)) if v.size else 0.0


ALGORITHM_LABEL = {Algorithm.JACOBI: "Jacobi", Algorithm.GAUSS_SEIDEL: "Gauss-Seidel"}
