"""Each native FMU alone against the pythonfmu FMU of the same model, in FMPy, on the same inputs (issue 12).

:class:`Unpacked` / :class:`Driver` drive one FMU (pythonfmu, native FMI 2.0 or native FMI 3.0) through FMPy's
low-level API with one interface, so that the same runs (:data:`CASES`: the road with every generator, the
vehicle, the cargo with both stiffness models and slack episodes, the 6-DOF cargo held and sliding, every
manoeuvre) and the same table of bad calls (``tests/fmus/test_native_fmus.py``) go against every implementation;
:func:`native_alone_rows` turns the runs into report rows: max |native - pythonfmu| within 1e-12 of each output's
range.
"""

from __future__ import annotations

import math
import shutil
import tempfile
from pathlib import Path
from typing import Callable, Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE

GETTERS2 = {"Real": "getReal", "Integer": "getInteger", "Boolean": "getBoolean"}
SETTERS2 = {"Real": "setReal", "Integer": "setInteger", "Boolean": "setBoolean"}
GETTERS3 = {"Float64": "getFloat64", "Int32": "getInt32", "Boolean": "getBoolean"}
SETTERS3 = {"Float64": "setFloat64", "Int32": "setInt32", "Boolean": "setBoolean"}


class Unpacked:
    """An FMU extracted once (FMI 2.0 or 3.0); ``instance(...)`` gives :class:`Driver` objects."""

    def __init__(self, fmu: Path) -> None:
        self.fmu = Path(fmu)
        self.md = read_model_description(str(self.fmu))
        self.fmi3 = self.md.fmiVersion.startswith("3")
        self._dir = tempfile.mkdtemp(prefix=f"native_{self.fmu.stem}_")
        self.unzip_dir = extract(str(self.fmu), unzipdir=self._dir)
        self.variables = {v.name: (v.valueReference, v.type) for v in self.md.modelVariables
                          if v.causality != "independent"}

    def instance(self, name: str = "instance", token: Optional[str] = None) -> "Driver":
        return Driver(self, name, token)

    def close(self) -> None:
        shutil.rmtree(self._dir, ignore_errors=True)


class Driver:
    """One instance; every FMI error raises fmpy's FMICallException; log messages in ``messages``."""

    def __init__(self, unpacked: Unpacked, name: str, token: Optional[str]) -> None:
        self.u = unpacked
        self.messages: List[Tuple[int, str]] = []
        md = unpacked.md
        kwargs = dict(guid=token if token is not None else md.guid, unzipDirectory=unpacked.unzip_dir,
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
        if unpacked.fmi3:
            from fmpy.fmi3 import FMU3Slave

            self.slave = FMU3Slave(**kwargs)
        else:
            self.slave = FMU2Slave(**kwargs)

    def instantiate(self) -> None:
        if self.u.fmi3:
            def log3(env, status, category, message):
                self.messages.append((int(status), message.decode() if isinstance(message, bytes) else message))

            self.slave.instantiate(logMessage=log3)
        else:
            def log2(env, instance, status, category, message):
                self.messages.append((int(status), message.decode() if isinstance(message, bytes) else message))

            callbacks = fmi2CallbackFunctions()
            callbacks.logger = fmi2CallbackLoggerTYPE(log2)
            from fmpy.fmi2 import calloc, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE, free

            callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
            callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
            self._callbacks = callbacks
            self.slave.instantiate(callbacks=callbacks)

    def enter_initialization(self, start_time: float = 0.0) -> None:
        if self.u.fmi3:
            self.slave.enterInitializationMode(startTime=start_time)
        else:
            self.slave.setupExperiment(startTime=start_time)
            self.slave.enterInitializationMode()

    def exit_initialization(self) -> None:
        self.slave.exitInitializationMode()

    def start(self, parameters: Mapping[str, float] = (), start_time: float = 0.0) -> "Driver":
        self.instantiate()
        self.enter_initialization(start_time)
        self.set(**dict(parameters))
        self.exit_initialization()
        return self

    def set(self, **values) -> None:
        for name, value in values.items():
            vr, kind = self.u.variables[name]
            if self.u.fmi3:
                method = SETTERS3[kind]
            else:
                method = SETTERS2[kind]
            cast = float if kind in ("Real", "Float64") else int if kind in ("Integer", "Int32") else bool
            getattr(self.slave, method)([vr], [cast(value)])

    def get(self, names: Sequence[str]) -> List[float]:
        out = []
        for name in names:
            vr, kind = self.u.variables[name]
            method = GETTERS3[kind] if self.u.fmi3 else GETTERS2[kind]
            out.append(float(getattr(self.slave, method)([vr])[0]))
        return out

    def step(self, t: float, h: float) -> None:
        self.slave.doStep(t, h)

    def close(self) -> None:
        try:
            self.slave.terminate()
        except Exception:  # noqa: BLE001 - an instance in the error state cannot terminate; free it anyway
            pass
        self.slave.freeInstance()

    def error_text(self) -> str:
        return "\n".join(m for s, m in self.messages if s >= 3)


def run(unpacked: Unpacked, parameters: Mapping[str, float], inputs: Callable[[float], Dict[str, float]],
        outputs: Sequence[str], h_s: float, n_steps: int,
        communication_points_s: Optional[Sequence[float]] = None) -> np.ndarray:
    """Outputs at t = 0, h, ..., n h (rows), inputs ``inputs(t_k)`` set before the step from t_k (t = k h).

    ``communication_points_s``: the times passed to doStep instead of k h (step size still ``h_s``), e.g. those of
    a host that accumulates its time (ecos: t_(k+1) = t_k + h); the inputs stay ``inputs(k h)``."""
    driver = unpacked.instance("model")
    driver.instantiate()
    driver.enter_initialization(0.0)
    driver.set(**dict(parameters))
    driver.set(**inputs(0.0))
    driver.exit_initialization()
    rows = [driver.get(outputs)]
    for k in range(n_steps):
        t = k * h_s
        driver.set(**inputs(t))
        driver.step(t if communication_points_s is None else float(communication_points_s[k]), h_s)
        rows.append(driver.get(outputs))
    driver.close()
    return np.array(rows)


# --- the cases ------------------------------------------------------------------------------------------------

H_S = 1e-3
RANGE_TOL = 1e-12
CHECK = "native FMUs alone"


def no_inputs(t: float) -> dict:
    return {}


def vehicle_inputs(t: float) -> dict:
    """1 mm road sine at 1.3 Hz with its exact rate, a force with a 0.7 Hz sine on a 300 N offset."""
    w = 2 * math.pi * 1.3
    return {"z_road": 1e-3 * math.sin(w * t), "dz_road": 1e-3 * w * math.cos(w * t),
            "F_cargo": 300.0 + 800.0 * math.sin(2 * math.pi * 0.7 * t)}


def platform_inputs(amplitude_m: float, frequency_hz: float):
    """Platform displacement and velocity: a sine (with its exact rate) on a 0.3 mm offset."""
    w = 2 * math.pi * frequency_hz

    def inputs(t: float) -> dict:
        return {"z_platform": 3e-4 + amplitude_m * math.sin(w * t), "v_platform": amplitude_m * w * math.cos(w * t)}
    return inputs


ROAD_OUTPUTS = ("z", "dz", "distance")
VEHICLE_OUTPUTS = ("z_tire", "z_platform", "v_platform", "a_platform")
CARGO_OUTPUTS = ("z_cargo", "v_cargo", "F_platform", *(f"tension_{i}" for i in range(1, 7)),
                 *(f"length_{i}" for i in range(1, 7)), "tension_max", "utilization", "kinetic_energy", "slack",
                 "overload")
CARGO6DOF_OUTPUTS = ("z_cargo", "v_cargo", "F_platform", "F_platform_x", "F_platform_y",
                     *(f"tension_{i}" for i in range(1, 7)), *(f"length_{i}" for i in range(1, 7)), "tension_max",
                     "utilization", "kinetic_energy", "kinetic_energy_relative", "x", "y", "z", "roll", "pitch",
                     "yaw", *(f"normal_force_{i}" for i in range(1, 5)), "normal_force_total",
                     *(f"lift_{i}" for i in range(1, 5)), "lift_max", "sliding_distance", "slip_path", "slack",
                     "overload", "sliding", "tipping", "lift_off")


def braking_6dof_inputs(peak_m_per_s2: float, ramp_s: float = 0.3):
    """Braking: a_longitudinal ramps to -peak over ``ramp_s`` and holds, with a 2 mm, 2.5 Hz platform bounce
    (displacement, velocity and acceleration of the same sine) and a little lateral load and roll, so that no
    output stays at zero by symmetry (its range would be round-off)."""
    w = 2 * math.pi * 2.5

    def inputs(t: float) -> dict:
        s = min(1.0, t / ramp_s)
        return {"z_platform": 2e-3 * math.sin(w * t), "v_platform": 2e-3 * w * math.cos(w * t),
                "a_platform": -2e-3 * w * w * math.sin(w * t), "a_longitudinal": -peak_m_per_s2 * s,
                "a_lateral": 0.3 * s, "roll_platform": 0.005 * s}
    return inputs


def cornering_6dof_inputs(peak_m_per_s2: float, ramp_s: float = 0.4):
    """Cornering to the left with the platform rolled and pitched a little (tilted gravity)."""

    def inputs(t: float) -> dict:
        s = min(1.0, t / ramp_s)
        return {"a_lateral": peak_m_per_s2 * s, "roll_platform": 0.02 * s, "pitch_platform": -0.01 * s,
                "a_longitudinal": -0.5 * s}
    return inputs


MANOEUVRE_OUTPUTS = ("a_longitudinal", "a_lateral", "speed", "distance", "lateral_offset")
CASES = [
    # (id, model, parameters, inputs(t), outputs, steps of H_S)
    ("road-sine", "RoadProfile", {"profile": 0}, no_inputs, ROAD_OUTPUTS, 3000),
    ("road-harmonic-class-E", "RoadProfile", {"profile": 1}, no_inputs, ROAD_OUTPUTS, 3000),
    ("road-harmonic-roughness-no-fade", "RoadProfile", {"profile": 1, "roughness": 3e-4, "fade_in": 0.0,
                                                         "seed": 77, "harmonics": 500, "speed": 30.0},
     no_inputs, ROAD_OUTPUTS, 3000),
    ("road-noise-class-E", "RoadProfile", {"profile": 2, "seed": 3}, no_inputs, ROAD_OUTPUTS, 3000),
    ("road-noise-class-B-slow", "RoadProfile", {"profile": 2, "road_class": 2, "speed": 5.0, "seed": 2**31 - 1},
     no_inputs, ROAD_OUTPUTS, 3000),
    ("vehicle-literal-eq13", "VehicleSuspension", {"c_tire": 50.0, "k_ground": 8e4, "c_ground": 1.2e3},
     vehicle_inputs, VEHICLE_OUTPUTS, 2000),
    ("cargo-equivalent-held", "CargoSecuring", {"stiffness_model": 0}, platform_inputs(2e-3, 1.3), CARGO_OUTPUTS,
     3000),
    ("cargo-equivalent-extrapolated", "CargoSecuring", {"stiffness_model": 0, "platform_motion": 1},
     platform_inputs(2e-3, 2.1), CARGO_OUTPUTS, 3000),
    # near the ropes' 6.3 Hz: slack and overload episodes (the tests assert that they happen)
    ("cargo-ropes-slack", "CargoSecuring", {"stiffness_model": 1}, platform_inputs(3e-3, 6.0), CARGO_OUTPUTS, 3000),
    ("cargo-ropes-slack-extrapolated", "CargoSecuring", {"stiffness_model": 1, "platform_motion": 1,
                                                          "c_securing": 300.0},
     platform_inputs(3e-3, 6.0), CARGO_OUTPUTS, 3000),
    # the 6-DOF cargo: held (0.8 g, below the friction onset a_sliding_longitudinal = 11.9 m/s2 of the defaults:
    # mu = 0.3 with the ropes' downward pull), sliding past it (1.5 g), sideways with roll and pitch, and on a
    # 3 x 3 contact grid with rope damping and a velocity-difference platform (the tests assert the sliding flag
    # and a slip path)
    ("cargo6dof-braking-held", "CargoSecuring6DOF", {}, braking_6dof_inputs(0.8 * 9.81, 0.2), CARGO6DOF_OUTPUTS,
     500),
    ("cargo6dof-braking-sliding", "CargoSecuring6DOF", {}, braking_6dof_inputs(1.5 * 9.81, 0.2), CARGO6DOF_OUTPUTS,
     500),
    ("cargo6dof-cornering", "CargoSecuring6DOF", {"mu": 0.3}, cornering_6dof_inputs(0.5 * 9.81, 0.2),
     CARGO6DOF_OUTPUTS, 500),
    ("cargo6dof-grid-damped", "CargoSecuring6DOF", {"contact_points_x": 3, "contact_points_y": 3, "c_rope": 2e3,
                                                     "platform_vertical": 1, "max_substep": 2.5e-4},
     braking_6dof_inputs(1.5 * 9.81, 0.1), CARGO6DOF_OUTPUTS, 400),
    ("manoeuvre-constant-speed", "DrivingManoeuvre", {"manoeuvre": 0}, no_inputs, MANOEUVRE_OUTPUTS, 500),
    ("manoeuvre-braking", "DrivingManoeuvre", {"manoeuvre": 1}, no_inputs, MANOEUVRE_OUTPUTS, 5000),
    ("manoeuvre-braking-step", "DrivingManoeuvre", {"manoeuvre": 1, "ramp_time": 0.0, "initial_speed": 0.5},
     no_inputs, MANOEUVRE_OUTPUTS, 2000),
    ("manoeuvre-cornering", "DrivingManoeuvre", {"manoeuvre": 2, "lateral_acceleration": -3.0}, no_inputs,
     MANOEUVRE_OUTPUTS, 2000),
    ("manoeuvre-lane-change", "DrivingManoeuvre", {"manoeuvre": 3}, no_inputs, MANOEUVRE_OUTPUTS, 4000),
    ("manoeuvre-double-lane-change", "DrivingManoeuvre", {"manoeuvre": 4, "hold_time": 0.5}, no_inputs,
     MANOEUVRE_OUTPUTS, 7000),
]


def compare_case(case, native_fmu: Path, python_fmu: Path) -> Tuple[np.ndarray, np.ndarray]:
    """(native rows, pythonfmu rows) of one case."""
    _, _, parameters, inputs, outputs, n = case
    native, python = Unpacked(native_fmu), Unpacked(python_fmu)
    try:
        return (run(native, parameters, inputs, outputs, H_S, n), run(python, parameters, inputs, outputs, H_S, n))
    finally:
        native.close()
        python.close()


def native_alone_rows(native_fmus: Dict[str, Path], python_fmus: Dict[str, Path]) -> list:
    """Rows of every case whose model has a native FMU: ``native_fmus`` maps ``<Model>C``/``<Model>C3`` to paths,
    ``python_fmus`` the model name to the pythonfmu FMU."""
    from .common import signal_range
    from .rows import range_row

    rows = []
    for case in CASES:
        for stem, label in ((f"{case[1]}C", "FMI 2.0"), (f"{case[1]}C3", "FMI 3.0")):
            if stem not in native_fmus or case[1] not in python_fmus:
                continue
            got, ref = compare_case(case, native_fmus[stem], python_fmus[case[1]])
            for j, name in enumerate(case[4]):
                rows.append(range_row(CHECK, f"{stem} ({label}) vs {case[1]}.fmu", f"{case[0]}: {name}",
                                      float(np.max(np.abs(got[:, j] - ref[:, j]))), signal_range(ref[:, j]),
                                      RANGE_TOL, "", f"FMPy, {case[5]} steps of {H_S:g} s, same inputs"))
    return rows
