"""Accuracy per cost: run_ssp against the monolithic solution for steps 1, 2, 5, 10 ms, with and without input
extrapolation.

Reference: ``physics.reference.simulate_monolithic`` (vehicle + cargo in one LSODA solve, rtol 1e-10) with the
rope tensions from the same securing law as the cargo FMU. For the class-E set (noise road) it is
:func:`cargo_cosim.verification.monolithic.monolithic_reference`: the road component's own filtered-white-noise
realization, linear between its 1 ms grid points, largest integrator step 1 ms. For the harmonic-class-E-60kmh set
(the same class E spectrum by harmonic superposition over ISO 8608's band 0.011..2.83 cycles/m, band-limited to
47 Hz at 60 km/h) it is the road component's own harmonic road evaluated continuously; for the paper-sine set (a
smooth road, where the coupling error and not the road sampling dominates) Eq. 15's sine.
It is computed once on the 1 ms grid; every step size here is a whole multiple of it, so each co-simulation row
has a reference row at the same time.

Errors over the whole record (every communication point): ``max_k |z_cargo(t_k) - z_ref(t_k)|`` (m) and
``max_k |tension_max(t_k) - tension_max_ref(t_k)|`` (N). The monolithic RK4 runner's error is listed too.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import List, Sequence

import numpy as np

from bench_common import Case, load

STEPS_S = (1e-3, 2e-3, 5e-3, 10e-3)
EXTRAPOLATIONS = ("none", "linear", "quadratic")
RECORD = ("cargo.z_cargo", "cargo.tension_max")


@dataclass(frozen=True)
class AccuracyRow:
    parameter_set: str
    runner: str
    algorithm: str
    step_size_s: float
    extrapolation: str
    z_cargo_error_m: float
    tension_error_N: float
    z_cargo_max_m: float
    calls_per_s: float  # FMI calls per simulated second (cost proxy)
    wall_s: float


def is_noise_road(system) -> bool:
    from cargo_cosim.verification.common import component_values

    return int(component_values(system, "road")["profile"]) == 2


def reference(case: Case):
    """(t_s on the 1 ms grid, z_cargo_m, tension_max_N, seconds it took)."""
    from cargo_cosim.physics.cargo_vertical import CargoVertical
    from cargo_cosim.physics.reference import Coupling, simulate_monolithic
    from cargo_cosim.verification.common import cargo_setup, component_values, vehicle_params
    from cargo_cosim.verification.monolithic import monolithic_reference

    system = load(case)
    t = 1e-3 * np.arange(int(round(case.stop_time_s / 1e-3)) + 1)
    started = time.perf_counter()
    if is_noise_road(system):
        ref = monolithic_reference(system, t)
    else:
        z_of, dz_of = _smooth_road(component_values(system, "road"))
        setup = cargo_setup(system)
        cargo = CargoVertical(setup.params)
        ref = simulate_monolithic(vehicle_params(system), setup.params, z_of, dz_of, t, Coupling.RECIPROCAL,
                                  rope_tensions=lambda z, v: cargo.outputs(np.array([z, v]), 0.0, 0.0).tensions_N)
    return t, ref.z_cargo_m, np.max(ref.rope_tensions_N, axis=1), time.perf_counter() - started


def _smooth_road(road_values):
    """(z(t), dz/dt(t)) of a sine (profile 0) or harmonic (profile 1) road component, as its FMU computes them."""
    from cargo_cosim.physics.road import HarmonicRoad, Iso8608Spectrum, SineRoad

    profile, speed = int(road_values["profile"]), float(road_values["speed"])
    if profile == 0:
        road = SineRoad(float(road_values["amplitude"]), float(road_values["wavelength"]), speed)
        return road.z_m, road.dz_m_per_s
    if profile != 1:
        raise ValueError(f"accuracy: road.profile {profile} has no reference here (0, 1 or 2)")
    roughness = float(road_values["roughness"])
    spectrum = (Iso8608Spectrum(gd_n0_m3=roughness) if roughness > 0.0
                else Iso8608Spectrum.from_class(int(road_values["road_class"])))
    road = HarmonicRoad(spectrum, n_min_cycles_per_m=float(road_values["n_min"]),
                        n_max_cycles_per_m=float(road_values["n_max"]), harmonics=int(road_values["harmonics"]),
                        seed=int(road_values["seed"]), fade_in_m=float(road_values["fade_in"]))
    return (lambda t: float(road.evaluate(speed * t)[0])), (lambda t: float(road.evaluate(speed * t)[1]) * speed)


def accuracy_table(case: Case, steps_s: Sequence[float] = STEPS_S, progress=print) -> List[AccuracyRow]:
    """Rows per algorithm, step and extrapolation; ``calls_per_s`` counts the master's FMI calls per step (traced,
    see :func:`bench_floors.master_step_calls`, with this table's record) over the step size."""
    from bench_floors import master_step_calls
    from cargo_cosim.master import Algorithm, Extrapolation, SimulationSettings, simulate

    system = load(case)
    t_ref, z_ref, tension_ref, ref_wall = reference(case)
    progress(f"  {case.parameter_set}: monolithic reference (LSODA rtol 1e-10) over {case.stop_time_s:g} s: "
             f"{ref_wall:.1f} s")
    rows: List[AccuracyRow] = []
    z_max = float(np.max(np.abs(z_ref)))
    calls_per_step = {}
    for algorithm in (Algorithm.GAUSS_SEIDEL, Algorithm.JACOBI):
        for h in steps_s:
            stride = int(round(h / 1e-3))
            for extrapolation in EXTRAPOLATIONS:
                key = (algorithm, extrapolation)
                if key not in calls_per_step:
                    traced = master_step_calls(system, case, algorithm, record=RECORD,
                                               extrapolation=Extrapolation(extrapolation))
                    calls_per_step[key] = len(traced)
                settings = SimulationSettings(stop_time_s=case.stop_time_s, step_size_s=h, algorithm=algorithm,
                                              extrapolation=Extrapolation(extrapolation),
                                              record=RECORD)
                started = time.perf_counter()
                result = simulate(system, settings)
                wall = time.perf_counter() - started
                if result.error:
                    raise RuntimeError(f"accuracy run {algorithm.value} h={h} {extrapolation}: {result.error}")
                idx = np.rint(result.time_s / 1e-3).astype(int)
                if not np.allclose(t_ref[idx], result.time_s, atol=1e-9) or stride * (len(idx) - 1) != idx[-1]:
                    raise RuntimeError(f"accuracy run h={h}: rows are not on the reference grid")
                rows.append(AccuracyRow(
                    parameter_set=case.parameter_set, runner="run_ssp", algorithm=algorithm.value, step_size_s=h,
                    extrapolation=extrapolation,
                    z_cargo_error_m=float(np.max(np.abs(result.column("cargo.z_cargo") - z_ref[idx]))),
                    tension_error_N=float(np.max(np.abs(result.column("cargo.tension_max") - tension_ref[idx]))),
                    z_cargo_max_m=z_max, calls_per_s=calls_per_step[key] / h, wall_s=wall))
    if is_noise_road(system):
        rows += road_information_floor(case, steps_s, z_ref, z_max)
    return rows


def road_information_floor(case: Case, steps_s: Sequence[float], z_ref: np.ndarray, z_max: float) -> List[AccuracyRow]:
    """The monolithic RK4 (h = 1 ms) driven by the road as known at the communication points t_k = k h only,
    linear in between: what any master that samples the road output at t_k could at best hand the vehicle.
    At h = 1 ms this is the exact road, i.e. the RK4's own error."""
    from bench_monolithic import build_rk4

    base = Case(case.ssp_path, case.stop_time_s, 1e-3, case.parameter_set)
    loop, z_grid = build_rk4(load(base), base)
    n = base.n_steps
    t = 1e-3 * np.arange(len(z_grid))
    rows = []
    for h in steps_s:
        stride = int(round(h / 1e-3))
        known = np.interp(t, t[::stride], np.asarray(z_grid)[::stride]).tolist()
        rec = [[0.0] * 6 for _ in range(n)]
        loop(n, 1e-3, known, rec)
        z = np.array([0.0] + [r[4] for r in rec])
        idx = np.arange(0, n + 1, stride)
        label = "monolithic-rk4" if stride == 1 else "road known at t_k only"
        rows.append(AccuracyRow(parameter_set=case.parameter_set, runner=label, algorithm="RK4 1 ms", step_size_s=h,
                                extrapolation="-",
                                z_cargo_error_m=float(np.max(np.abs(z[idx] - z_ref[idx]))),
                                tension_error_N=float("nan"), z_cargo_max_m=z_max, calls_per_s=0.0, wall_s=0.0))
    return rows
