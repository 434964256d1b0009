"""Check 2, monolithic: run_ssp under the class E road against one ODE of the whole system on the same road.

Reference: :func:`cargo_cosim.physics.reference.simulate_monolithic` (vehicle + cargo in one ``solve_ivp``,
rtol 1e-10) driven by the *same realization* of the road: the filtered white noise of
:class:`~cargo_cosim.physics.road.FilteredWhiteNoiseRoad` built from the road component's own parameters (class,
roughness, speed, n00 = ``n_min``, seed), sampled on its 1 ms grid and linear in between, exactly as the FMU
evaluates it. The integrator's largest step is the road's grid step, so it sees every kink of the profile. Rope
tensions of the reference come from the same securing law as the FMU's outputs
(:meth:`~cargo_cosim.physics.cargo_vertical.CargoVertical.outputs` at the reference's z_rel, v_rel).

Quantities: max |z_cargo|, RMS z_cargo, max rope tension and the time of that maximum, over the record.

Tolerances: the co-simulation holds the road and the coupled values over each step (O(h), check 3). Measured
for the EQUIVALENT securing at h = 1 ms over 20 s: max |z_cargo| 2.1e-3 (Jacobi) / 2.4e-3 (Gauss-Seidel)
relative, RMS 4.3e-3 / 3.2e-3, max tension 3.2e-3 / 3.7e-3, time of the maximum 2 ms / 1 ms; over 10 s
(another peak) the max tension differs by 1.34e-2 / 3.9e-3 (tensions recorded as at t_k, after the inputs of t_k
are set). The tension follows z_rel = z_cargo - z_platform, the difference of two nearly equal displacements,
whose O(h) error relative to its own peak is larger than that of z_cargo. Rows: 1e-2 relative for the
displacements, 2e-2 for the max tension, 10 steps for the time of the maximum.

The ROPES securing (vertical stiffness 4.34e6 N/m, coupled mode ~8 Hz, damping ratio 0.7 %) is a stiff
coupling for a 1 ms Jacobi/Gauss-Seidel exchange: the one-step delay of F_cargo acts as negative damping of
order w h / 2 = 2.5 %, larger than the physical 0.7 %, so the relative motion grows (z_rel max 9.5 mm vs
4.6 mm after 4 s at 1 ms; 5.9 mm at 0.5 ms; 5.0 mm at 0.2 ms). Linear extrapolation of the coupled inputs
(``--extrapolation linear``) removes that delay to first order: at 1 ms, z_rel max 4.61 mm (Jacobi) / 4.57 mm
(Gauss-Seidel) vs 4.56 mm, z_cargo within 3.5e-4 / 8.5e-5 of its range. The ROPES rows therefore run with
LINEAR extrapolation (``EXTRAPOLATION``), the EQUIVALENT rows without (the issue's plain coupling).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import List, Optional

import numpy as np

from ..master import Algorithm, Extrapolation, SimulationResult
from ..physics.cargo_vertical import CargoVertical, StiffnessModel
from ..physics.reference import Coupling, MonolithicResult, MonolithicSettings, simulate_monolithic
from ..physics.road import FilteredWhiteNoiseRoad, Iso8608Spectrum
from . import progress
from .common import ALGORITHM_LABEL, CargoSetup, cargo_setup, component_values, load, run_ours, vehicle_params
from .rows import CheckRow, abs_row, rel_row

CHECK = "monolithic"
DISPLACEMENT_REL_TOL = 1e-2
TENSION_REL_TOL = 2e-2
TIME_OF_MAX_STEPS = 10
PROFILE_NOISE = 2
PARAMETER_SETS = {StiffnessModel.EQUIVALENT: "class-E-60kmh", StiffnessModel.ROPES: "ropes-class-E-60kmh"}
#: The stiff rope coupling needs extrapolation at 1 ms (module docstring); the soft k3 coupling does not.
EXTRAPOLATION = {StiffnessModel.EQUIVALENT: Extrapolation.NONE, StiffnessModel.ROPES: Extrapolation.LINEAR}


def noise_road(system) -> FilteredWhiteNoiseRoad:
    """The road component's filtered-white-noise road, rebuilt from its parameters (same seed, same grid)."""
    road = component_values(system, "road")
    if int(road["profile"]) != PROFILE_NOISE:
        raise ValueError(f"road.profile = {road['profile']}: the monolithic check needs the noise road (2)")
    spectrum = (Iso8608Spectrum(float(road["roughness"])) if float(road["roughness"]) > 0.0
                else Iso8608Spectrum.from_class(int(road["road_class"])))
    return FilteredWhiteNoiseRoad(spectrum, float(road["speed"]), float(road["n_min"]), int(road["seed"]))


class PiecewiseLinearRoad:
    """``z(t)`` and ``dz(t)`` of a road sampled on a uniform grid, linear in between (vectorised lookups)."""

    def __init__(self, t_grid_s: np.ndarray, z_grid_m: np.ndarray) -> None:
        self.t = np.asarray(t_grid_s, dtype=float)
        self.z = np.asarray(z_grid_m, dtype=float)
        self.dt = float(self.t[1] - self.t[0])
        self.slope = np.diff(self.z) / self.dt

    def z_m(self, t_s: float) -> float:
        return float(np.interp(t_s, self.t, self.z))

    def dz_m_per_s(self, t_s: float) -> float:
        j = min(max(int(np.floor(t_s / self.dt + 1e-9)), 0), self.slope.size - 1)
        return float(self.slope[j])


def monolithic_reference(system, t_eval_s: np.ndarray, setup: Optional[CargoSetup] = None) -> MonolithicResult:
    """The monolithic solution on the system's own road realization, sampled at ``t_eval_s``."""
    setup = setup or cargo_setup(system)
    road = noise_road(system)
    t_grid, z_grid = road.sample_profile(float(t_eval_s[-1]) + road.dt_internal_s)
    profile = PiecewiseLinearRoad(t_grid, z_grid)
    cargo_model = CargoVertical(setup.params)

    def tensions(z_rel: float, v_rel: float) -> np.ndarray:
        return cargo_model.outputs(np.array([z_rel, v_rel]), 0.0, 0.0).tensions_N

    with progress.step(f"monolithic reference (LSODA), {float(t_eval_s[-1]):g} s"):
        return simulate_monolithic(vehicle_params(system), setup.params, profile.z_m, profile.dz_m_per_s, t_eval_s,
                                   Coupling.RECIPROCAL, rope_tensions=tensions,
                                   settings=MonolithicSettings(max_step_s=road.dt_internal_s))


@dataclass(frozen=True)
class MonolithicOutcome:
    rows: List[CheckRow]
    result: SimulationResult
    reference: MonolithicResult
    model: StiffnessModel
    setup: CargoSetup


def time_of_max(t_s: np.ndarray, values: np.ndarray) -> float:
    return float(np.asarray(t_s)[int(np.argmax(values))])


def monolithic_check(ssp_path: Path, *, model: StiffnessModel = StiffnessModel.EQUIVALENT,
                     algorithm: Algorithm = Algorithm.JACOBI, step_size_s: Optional[float] = None,
                     stop_time_s: float = 20.0, tool: str = "run_ssp",
                     extrapolation: Optional[Extrapolation] = None) -> MonolithicOutcome:
    """Rows: max |z_cargo|, RMS z_cargo, max tension and its time, run_ssp vs the monolithic reference."""
    system = load(ssp_path, parameter_set=PARAMETER_SETS[model])
    setup = cargo_setup(system)
    if setup.params.stiffness_model is not model:
        raise ValueError(f"parameter set {PARAMETER_SETS[model]} gives stiffness_model "
                         f"{setup.params.stiffness_model.name}, expected {model.name}")
    extrapolation = EXTRAPOLATION[model] if extrapolation is None else extrapolation
    result = run_ours(system, algorithm=algorithm, step_size_s=step_size_s, stop_time_s=stop_time_s,
                      extrapolation=extrapolation)
    reference = monolithic_reference(system, result.time_s, setup)
    label = f"{tool} {ALGORITHM_LABEL[algorithm]} h={result.step_size_s * 1e3:g} ms"
    if extrapolation is not Extrapolation.NONE:
        label += f" {extrapolation.name.lower()} extrap."
    m = model.name.lower()
    z = result.column("cargo.z_cargo")
    z_ref = reference.z_cargo_m
    tension = result.column("cargo.tension_max")
    tension_ref = np.max(reference.rope_tensions_N, axis=1)
    note_z = ("O(h) hold of road and coupling; measured <= 4.3e-3 at 1 ms" if model is StiffnessModel.EQUIVALENT
              else "linear extrapolation (stiff ropes); measured <= 5.1e-4 at 1 ms")
    rows = [
        rel_row(CHECK, label, f"{m}: max |z_cargo|", float(np.max(np.abs(z))), float(np.max(np.abs(z_ref))),
                DISPLACEMENT_REL_TOL, "m", note_z),
        rel_row(CHECK, label, f"{m}: RMS z_cargo", float(np.sqrt(np.mean(z**2))), float(np.sqrt(np.mean(z_ref**2))),
                DISPLACEMENT_REL_TOL, "m", note_z),
        rel_row(CHECK, label, f"{m}: max rope tension", float(np.max(tension)), float(np.max(tension_ref)),
                TENSION_REL_TOL, "N", "O(h) hold on z_rel; measured <= 1.34e-2 (EQUIVALENT), 2.5e-3 (ROPES) at 1 ms"),
        abs_row(CHECK, label, f"{m}: time of max rope tension", time_of_max(result.time_s, tension),
                time_of_max(reference.t_s, tension_ref), TIME_OF_MAX_STEPS * result.step_size_s, "s",
                f"same peak within {TIME_OF_MAX_STEPS} steps"),
    ]
    return MonolithicOutcome(rows=rows, result=result, reference=reference, model=model, setup=setup)
