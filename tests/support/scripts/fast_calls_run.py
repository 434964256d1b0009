"""One CargoSecuring instance driven through FMPy's raw calls; prints RESULT <json> (test_fmus_fast_calls.py).

argv: the FMU, the tests folder (for the ``support`` package)."""

import ctypes
import json
import os
import sys

sys.path.insert(0, sys.argv[2])
from fmpy.fmi1 import FMICallException

from support.fmu_test_harness import Unpacked, run_steps

out = {}
u = Unpacked(sys.argv[1])
inst = u.instantiate(parameters={"m_cargo": 2500.0, "stiffness_model": 1}, initialize=False)
inst.set(z_platform=1e-3, v_platform=-0.02)
inst.slave.exitInitializationMode()
registry = [m for name, m in sys.modules.items() if name.endswith("_lib.fmi.runtime.slave")]
out["taken"] = len(registry) == 1 and registry[0]._LAST_CREATED is None  # noqa: SLF001 - the shim took it
rows = run_steps(inst, 0.0, 1e-3, 5, inputs=[{"z_platform": 1e-3 * k, "v_platform": 0.01} for k in range(5)],
                 outputs=("z_cargo", "F_platform", "tension_1", "tension_max", "slack", "overload", "stiffness_model"))
out["rows"] = rows
status = (ctypes.c_double * 1)()
out["last_successful_time"] = [inst.slave.fmi2GetRealStatus(inst.slave.component, 2, status), status[0]]
inst.set(z_platform=float("nan"))
try:
    inst.slave.doStep(5e-3, 1e-3)
    out["nan_step"] = "accepted"
except FMICallException as exc:
    out["nan_step"] = exc.status
inst.slave.fmi2GetRealStatus(inst.slave.component, 2, status)
out["last_successful_time_after_refusal"] = status[0]
inst.set(z_platform=0.0)
try:
    inst.slave.setReal([u.variables["F_platform"][0]], [1.0])
    out["set_output"] = "accepted"
except FMICallException as exc:
    out["set_output"] = exc.status
out["log"] = inst.log_text()
# more distinct value-reference arrays than the shim's table holds (32): the rest go through the methods
reals = [vr for name, (vr, kind) in u.variables.items() if kind == "Real"]
out["many_arrays"] = [inst.slave.getReal(reals[i:] + reals[:i]) for i in range(40)]
inst.slave.reset()  # back to the start values: a new Python instance inside pythonfmu
out["taken_after_reset"] = registry[0]._LAST_CREATED is None  # noqa: SLF001
inst.set(m_cargo=2000.0)
inst.slave.setupExperiment(startTime=0.0)
inst.slave.enterInitializationMode()
inst.slave.exitInitializationMode()
out["after_reset"] = inst.get("m_cargo", "stiffness_model", "z_cargo", "strength")
out["after_reset_rows"] = run_steps(inst, 0.0, 1e-3, 3, inputs=[{"z_platform": 2e-3, "v_platform": 0.0}] * 3,
                                    outputs=("z_cargo", "F_platform"))
print("RESULT " + json.dumps(out))
sys.stdout.flush()
os._exit(0)
