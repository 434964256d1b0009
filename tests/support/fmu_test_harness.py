"""Helpers of the FMU tests: drive one FMU instance through FMPy's low-level FMI 2.0 API and capture its log."""

from __future__ import annotations

import shutil
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Dict, List, Mapping, Optional, Sequence, Tuple

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE


@dataclass
class Instance:
    """One instantiated FMU: the FMPy slave, name -> (value reference, type), and the messages it logged."""

    slave: FMU2Slave
    variables: Dict[str, Tuple[int, str]]
    messages: List[Tuple[int, str]] = field(default_factory=list)
    _callbacks: object = None

    def set(self, **values) -> None:
        for name, value in values.items():
            vr, kind = self.variables[name]
            if kind == "Real":
                self.slave.setReal([vr], [float(value)])
            elif kind == "Integer":
                self.slave.setInteger([vr], [int(value)])
            else:
                self.slave.setBoolean([vr], [bool(value)])

    def get(self, *names: str) -> List[float]:
        out = []
        for name in names:
            vr, kind = self.variables[name]
            if kind == "Real":
                out.append(self.slave.getReal([vr])[0])
            elif kind == "Integer":
                out.append(self.slave.getInteger([vr])[0])
            else:
                out.append(bool(self.slave.getBoolean([vr])[0]))
        return out

    def log_text(self) -> str:
        return "\n".join(text for _, text in self.messages)


class Unpacked:
    """An FMU extracted once into a private folder (removed by ``close``)."""

    def __init__(self, fmu: Path) -> None:
        self.fmu = Path(fmu)
        self.description = read_model_description(str(self.fmu))
        self._dir = tempfile.mkdtemp(prefix=f"fmutest_{self.fmu.stem}_")
        self.unzip_dir = extract(str(self.fmu), unzipdir=self._dir)
        self.variables = {v.name: (v.valueReference, v.type) for v in self.description.modelVariables}

    def instantiate(self, name: str = "instance", parameters: Optional[Mapping[str, float]] = None,
                    start_time: float = 0.0, initialize: bool = True, logging_on: bool = False) -> Instance:
        cs = self.description.coSimulation
        slave = FMU2Slave(guid=self.description.guid, unzipDirectory=self.unzip_dir,
                          modelIdentifier=cs.modelIdentifier, instanceName=name)
        instance = Instance(slave, self.variables)

        def logger(env, instance_name, status, category, message):
            instance.messages.append((status, message.decode("utf-8", "replace")))

        callbacks = fmi2CallbackFunctions()
        callbacks.logger = fmi2CallbackLoggerTYPE(logger)
        instance._callbacks = callbacks  # noqa: SLF001 - keep the ctypes callback alive as long as the instance
        slave.instantiate(callbacks=callbacks, loggingOn=logging_on)
        if parameters:
            instance.set(**parameters)
        slave.setupExperiment(startTime=start_time)
        slave.enterInitializationMode()
        if initialize:
            slave.exitInitializationMode()
        return instance

    def close(self) -> None:
        shutil.rmtree(self._dir, ignore_errors=True)


def free(instance: Instance) -> None:
    """Terminate (if possible) and free an instance."""
    try:
        instance.slave.terminate()
    except Exception:  # noqa: BLE001 - after an error terminate may be refused; freeing must still happen
        pass
    instance.slave.freeInstance()


def run_steps(instance: Instance, t0: float, h: float, n: int, inputs: Optional[Sequence[Mapping]] = None,
              outputs: Sequence[str] = ()) -> List[List[float]]:
    """``n`` steps of size h from t0 (t_k = t0 + k h); inputs[k] is set before step k; outputs after each step."""
    rows = []
    for k in range(n):
        if inputs is not None:
            instance.set(**inputs[k])
        instance.slave.doStep(currentCommunicationPoint=t0 + k * h, communicationStepSize=h)
        rows.append(instance.get(*outputs))
    return rows
