"""The CargoSecuring FMU driven through its binary and, the same model object, from Python through the declared
interface only (test_fmus_binary.py). argv: the FMU, the tests folder. Prints one ``RESULT <json>`` line."""

import ctypes
import importlib
import json
import os
import sys

sys.path.insert(0, sys.argv[2])  # the tests folder: the support package

from fmpy.fmi1 import FMICallException

from support.fmu_test_harness import Unpacked, run_steps

out = {}
u = Unpacked(sys.argv[1])
PARAMETERS = {"m_cargo": 2500.0, "stiffness_model": 1}
START = {"z_platform": 1e-3, "v_platform": -0.02}
INPUTS = [{"z_platform": 1e-3 * k, "v_platform": 0.01} for k in range(5)]
OUTPUTS = ("z_cargo", "F_platform", "tension_1", "tension_max", "slack", "overload", "stiffness_model")

inst = u.instantiate(parameters=PARAMETERS, initialize=False)
inst.set(**START)
inst.slave.exitInitializationMode()
out["rows"] = run_steps(inst, 0.0, 1e-3, 5, inputs=INPUTS, outputs=OUTPUTS)

# the same model object driven from Python through the declared interface only (no binary in between)
resources = os.path.join(u.unzip_dir, "resources")
module = importlib.import_module(open(os.path.join(resources, "slavemodule.txt")).read().strip())
ref = module.CargoSecuring.fmi2_instantiate("reference", resources, False)
kinds = {"Real": (ref.set_real, ref.get_real), "Integer": (ref.set_integer, ref.get_integer),
         "Boolean": (ref.set_boolean, ref.get_boolean)}


def put(values):
    for name, value in values.items():
        vr, kind = u.variables[name]
        kinds[kind][0]((vr,), (value,))


ref.setup_experiment(0.0, None, None)
put(PARAMETERS)
ref.enter_initialization_mode()
put(START)
ref.exit_initialization_mode()
rows = []
for k in range(5):
    put(INPUTS[k])
    assert ref.do_step(k * 1e-3, 1e-3)
    rows.append([kinds[u.variables[n][1]][1]((u.variables[n][0],))[0] for n in OUTPUTS])
out["python_rows"] = rows
out["python_messages"] = ref.fmi2_messages()

status = (ctypes.c_double * 1)()
out["last_successful_time"] = [inst.slave.fmi2GetRealStatus(inst.slave.component, 2, status), status[0]]
try:
    out["other_real_status"] = inst.slave.fmi2GetRealStatus(inst.slave.component, 0, status)  # fmi2DoStepStatus
except FMICallException as exc:
    out["other_real_status"] = exc.status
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
try:
    inst.slave.getString([u.variables["z_cargo"][0]])
    out["get_string"] = "accepted"
except FMICallException as exc:
    out["get_string"] = exc.status
out["after_string"] = inst.get("z_cargo")  # the instance lives on
out["log"] = inst.log_text()
# more distinct value-reference arrays than the binary's table holds (32): the rest go through the methods
reals = [vr for name, (vr, kind) in u.variables.items() if kind == "Real"]
out["many_arrays"] = [inst.slave.getReal(reals[i:] + reals[:i]) for i in range(40)]
inst.slave.reset()  # back to the start values: a new model object
inst.set(m_cargo=2000.0)
inst.slave.setupExperiment(startTime=0.0)
inst.slave.enterInitializationMode()
inst.slave.exitInitializationMode()
out["after_reset"] = inst.get("m_cargo", "stiffness_model", "z_cargo", "strength")
out["after_reset_rows"] = run_steps(inst, 0.0, 1e-3, 3, inputs=[{"z_platform": 2e-3, "v_platform": 0.0}] * 3,
                                    outputs=("z_cargo", "F_platform"))
out["path_clean"] = not any(entry.startswith(str(u.unzip_dir)) for entry in sys.path)
print("RESULT " + json.dumps(out))
sys.stdout.flush()
os._exit(0)
