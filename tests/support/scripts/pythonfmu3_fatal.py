"""Run an SSP system whose pythonfmu3 FMU raises a Python exception (fmi3Fatal) in a process of its own
(test_master_pythonfmu3.py): pythonfmu3 0.3.4's binary leaves the interpreter corrupted after such a fatal (a
later garbage collection crashes the process), so the pytest session must not host it. argv: the system folder,
the step size [s]. Prints one ``RESULT <json>`` line: the run's error and the instances the master freed (it must
free none after a fatal, FMI 3.0.2 section 2.2.3), then leaves with os._exit (no interpreter shutdown to crash)."""

import json
import os
import sys

from cargo_cosim.master import Fmu3Component, SimulationSettings, simulate
from cargo_cosim.ssp import load_system

freed = []
free_instance = Fmu3Component._free_instance  # noqa: SLF001 -- the call under watch, recorded and passed on


def _recording_free(component, instance):
    freed.append(component.name)
    free_instance(component, instance)


Fmu3Component._free_instance = _recording_free  # noqa: SLF001
result = simulate(load_system(sys.argv[1]), SimulationSettings(step_size_s=float(sys.argv[2])))
print("RESULT " + json.dumps({"error": result.error, "freed": freed}), flush=True)
os._exit(0)
