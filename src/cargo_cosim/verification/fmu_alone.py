"""Check 5, each FMU alone in FMPy (``fmpy.simulate_fmu``) against the physics layer it bundles.

Each FMU of the system runs by itself in FMPy (its own master, not ours) with the system's resolved parameters
and, for the vehicle and the cargo, a prescribed input table; the reference is the physics function stepped on
the same grid with the same held inputs:

* road: ``SineRoad.z_m(t_k)`` / ``dz_m_per_s(t_k)`` (paper-sine parameters);
* vehicle: ``QuarterVehicle.step(x, u(t_k), h)`` with ``u = [B0 sin(w t), B0 w cos(w t), F sin(2 w t)]``;
* cargo: ``CargoVertical.step(x, z_p(t_k), v_p(t_k), h)`` with a sine platform motion.

FMPy sets the inputs at every communication point from the table (given on the grid itself, so no
interpolation enters) and holds them over the step, which is what the reference does. Tolerance 1e-9 of each
output's range: the same floating-point operations on both sides (measured ~1e-15).
"""

from __future__ import annotations

from pathlib import Path
from typing import List, Sequence

import numpy as np

from ..physics.cargo_vertical import CargoVertical
from ..physics.road import SineRoad
from ..physics.suspension import QuarterVehicle
from . import progress
from .common import cargo_setup, component_values, load, signal_range, vehicle_params
from .rows import CheckRow, range_row

CHECK = "FMU alone"
RANGE_TOL = 1e-9
TOOL = "FMPy simulate_fmu"


def _simulate(fmu: Path, start_values: dict, stop_s: float, h: float, outputs: Sequence[str], inputs=None):
    from fmpy import simulate_fmu

    with progress.step(f"FMPy simulate_fmu {Path(fmu).name}, {stop_s:g} s"):
        return simulate_fmu(str(fmu), start_time=0.0, stop_time=stop_s, step_size=h, output_interval=h,
                            start_values=dict(start_values), input=inputs, output=list(outputs),
                            apply_default_start_values=False)


def _input_table(t: np.ndarray, columns: dict) -> np.ndarray:
    dtype = [("time", np.float64)] + [(name, np.float64) for name in columns]
    table = np.zeros(t.size, dtype=dtype)
    table["time"] = t
    for name, values in columns.items():
        table[name] = values
    return table


def fmu_alone_check(ssp_path: Path, *, stop_time_s: float = 2.0, step_size_s: float = 1e-3) -> List[CheckRow]:
    system = load(ssp_path, parameter_set="paper-sine")
    h, n = step_size_s, int(round(stop_time_s / step_size_s))
    t = h * np.arange(n + 1)
    rows: List[CheckRow] = []

    road_values = component_values(system, "road")
    road = SineRoad(road_values["amplitude"], road_values["wavelength"], road_values["speed"])
    res = _simulate(system.component("road").fmu_path, system.component("road").start_values, stop_time_s, h,
                    ("z", "dz"))
    k = np.rint(res["time"] / h).astype(int)
    for name, ref in (("z", road.z_m(t)), ("dz", road.dz_m_per_s(t))):
        rows.append(range_row(CHECK, TOOL, f"road.{name}", float(np.max(np.abs(res[name] - ref[k]))),
                              signal_range(ref), RANGE_TOL, "", "SineRoad (Eq. 15) at t_k"))

    w = 2.0 * np.pi * road.frequency_hz
    b0 = road.amplitude_m
    u = np.column_stack([b0 * np.sin(w * t), b0 * w * np.cos(w * t), 500.0 * np.sin(2 * w * t)])
    vehicle = QuarterVehicle(vehicle_params(system))
    x = np.zeros(4)
    states = [x]
    for i in range(n):
        x = vehicle.step(x, u[i], h)
        states.append(x)
    ref_states = np.array(states)
    res = _simulate(system.component("vehicle").fmu_path, system.component("vehicle").start_values, stop_time_s, h,
                    ("z_tire", "z_platform", "v_platform"),
                    _input_table(t, {"z_road": u[:, 0], "dz_road": u[:, 1], "F_cargo": u[:, 2]}))
    k = np.rint(res["time"] / h).astype(int)
    for name, j in (("z_tire", 0), ("z_platform", 2), ("v_platform", 3)):
        ref = ref_states[:, j]
        rows.append(range_row(CHECK, TOOL, f"vehicle.{name}", float(np.max(np.abs(res[name] - ref[k]))),
                              signal_range(ref), RANGE_TOL, "", "QuarterVehicle.step, inputs held"))

    cargo = CargoVertical(cargo_setup(system).params)
    zp, vp = 1e-3 * np.sin(w * t), 1e-3 * w * np.cos(w * t)
    xc = np.zeros(2)
    cstates = [xc]
    for i in range(n):
        xc = cargo.step(xc, zp[i], vp[i], h)
        cstates.append(xc)
    ref_c = np.array(cstates)
    res = _simulate(system.component("cargo").fmu_path, system.component("cargo").start_values, stop_time_s, h,
                    ("z_cargo", "v_cargo"), _input_table(t, {"z_platform": zp, "v_platform": vp}))
    k = np.rint(res["time"] / h).astype(int)
    for name, j in (("z_cargo", 0), ("v_cargo", 1)):
        ref = ref_c[:, j]
        rows.append(range_row(CHECK, TOOL, f"cargo.{name}", float(np.max(np.abs(res[name] - ref[k]))),
                              signal_range(ref), RANGE_TOL, "", "CargoVertical.step, inputs held"))
    return rows
