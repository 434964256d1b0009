"""The shim's fast value access (cargo_cosim/fmi/shim/fast_calls.c) against pythonfmu's own path.

fmi2Get/fmi2Set of Real/Integer/Boolean go straight to the model's Python methods unless CARGO_COSIM_FAST_CALLS=0;
the answers, the statuses and the logged messages must be the same either way, also after fmi2Reset (pythonfmu
builds a new Python instance there, which the shim must take instead of the old one).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent

SCRIPT = r'''
import ctypes, json, os, sys
sys.path.insert(0, sys.argv[2])
from fmpy.fmi1 import FMICallException
from fmu_test_harness import Unpacked, run_steps
out = {}
u = Unpacked(sys.argv[1])
inst = u.instantiate(parameters={"m_cargo": 2500.0, "stiffness_model": 1}, initialize=False)
inst.set(z_platform=1e-3, v_platform=-0.02)
inst.slave.exitInitializationMode()
registry = [m for name, m in sys.modules.items() if name.endswith("_lib.fmi.runtime.slave")]
out["taken"] = len(registry) == 1 and registry[0]._LAST_CREATED is None  # the shim took the instance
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
out["taken_after_reset"] = registry[0]._LAST_CREATED is None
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
'''


def _run(fmu: Path, fast: bool) -> dict:
    env = dict(os.environ, CARGO_COSIM_FAST_CALLS="1" if fast else "0")
    proc = subprocess.run([sys.executable, "-c", SCRIPT, str(fmu), str(HERE)], capture_output=True, text=True,
                          timeout=300, env=env)
    line = next((ln for ln in proc.stdout.splitlines() if ln.startswith("RESULT ")), None)
    assert line is not None, proc.stderr[-3000:]
    return json.loads(line[len("RESULT "):])


@pytest.fixture(scope="module")
def both(built_fmus):
    return _run(built_fmus["CargoSecuring"], True), _run(built_fmus["CargoSecuring"], False)


def test_values_statuses_and_messages_are_the_same(both):
    fast, slow = both
    assert fast["taken"] and not slow["taken"]  # the fast path was on, and off
    assert fast["rows"] == slow["rows"]  # bit for bit (JSON of the doubles)
    assert fast["many_arrays"] == slow["many_arrays"] and len(fast["many_arrays"]) == 40
    first = fast["many_arrays"][0]
    assert all(got == first[i:] + first[:i] for i, got in enumerate(fast["many_arrays"]))  # the same values, rotated
    assert fast["set_output"] == slow["set_output"] == 3  # fmi2Error, not fatal
    assert "fmi2SetReal of F_platform" in fast["log"] and fast["log"] == slow["log"]
    assert fast["rows"][0][-1] == 1  # the Integer parameter set before initialization, read back
    # fmi2GetRealStatus(fmi2LastSuccessfulTime) after 5 steps of 1 ms, and after a doStep refused (NaN input)
    assert fast["last_successful_time"] == slow["last_successful_time"] == [0, 5e-3]
    assert fast["nan_step"] == slow["nan_step"] == 3
    assert fast["last_successful_time_after_refusal"] == slow["last_successful_time_after_refusal"] == 5e-3


def test_reset_takes_the_new_instance(both):
    fast, slow = both
    # after fmi2Reset the start values are back (stiffness_model 0) and the new m_cargo is in effect
    assert fast["taken_after_reset"] and not slow["taken_after_reset"]
    assert fast["after_reset"][:2] == [2000.0, 0] and fast["after_reset"] == slow["after_reset"]
    assert fast["after_reset_rows"] == slow["after_reset_rows"]
    assert fast["after_reset_rows"][-1][1] != 0.0  # the new instance moves: the platform is 2 mm up
