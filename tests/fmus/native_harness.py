"""Drive one FMU (pythonfmu, native FMI 2.0 or native FMI 3.0) through FMPy's low-level API with one interface,
so that the same runs and the same table of bad calls go against every implementation of a model."""

from __future__ import annotations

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
            from fmpy.fmi2 import calloc, free, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE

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
        outputs: Sequence[str], h_s: float, n_steps: int) -> np.ndarray:
    """Outputs at t = 0, h, ..., n h (rows), inputs ``inputs(t_k)`` set before the step from t_k (t = k h)."""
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
        driver.step(t, h_s)
        rows.append(driver.get(outputs))
    driver.close()
    return np.array(rows)
