"""libcosim loads and steps each FMU given (test_fmus_thirdparty.py)."""

import json
import os
import sys

from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
from libcosimpy.CosimObserver import CosimObserver
from libcosimpy.CosimSlave import CosimLocalSlave

log_output_level(CosimLogLevel.ERROR)
paths = dict(zip(["road", "vehicle", "cargo"], sys.argv[1:4]))
initial = {"road": {}, "vehicle": {"z_road": 0.01}, "cargo": {"z_platform": 1e-3}}
watch = {"road": ["z", "distance"], "vehicle": ["z_platform", "a_platform"], "cargo": ["z_cargo", "tension_1"]}
out = {}
for name, path in paths.items():   # each FMU alone: 1 s with 1 ms steps
    ex = CosimExecution.from_step_size(step_size=1_000_000)
    index = ex.add_local_slave(CosimLocalSlave(fmu_path=path, instance_name=name))
    refs = {v.name.decode(): v.reference for v in ex.slave_variables(index)}
    for var, value in initial[name].items():
        ex.real_initial_value(index, refs[var], value)
    observer = CosimObserver.create_last_value()
    ex.add_observer(observer)
    ok = ex.simulate_until(target_time=1_000_000_000)
    out[name] = {"ok": ok, "time": ex.status().current_time,
                 "values": observer.last_real_values(index, [refs[v] for v in watch[name]])}
ex = CosimExecution.from_step_size(step_size=1_000_000)   # all three connected
idx = {n: ex.add_local_slave(CosimLocalSlave(fmu_path=p, instance_name=n)) for n, p in paths.items()}
refs = {n: {v.name.decode(): v.reference for v in ex.slave_variables(i)} for n, i in idx.items()}
for a, av, b, bv in [("road", "z", "vehicle", "z_road"), ("road", "dz", "vehicle", "dz_road"),
                     ("vehicle", "z_platform", "cargo", "z_platform"),
                     ("vehicle", "v_platform", "cargo", "v_platform"),
                     ("cargo", "F_platform", "vehicle", "F_cargo")]:
    assert ex.connect_real_variables(idx[a], refs[a][av], idx[b], refs[b][bv]) == 0
observer = CosimObserver.create_last_value()
ex.add_observer(observer)
out["coupled"] = {"ok": ex.simulate_until(target_time=1_000_000_000),
                  "values": observer.last_real_values(idx["cargo"], [refs["cargo"]["z_cargo"]])}
print(json.dumps(out), flush=True)
# Teardown is skipped here, as in verification/hosts/isolated.py: this test checks the results, not
# libcosim's teardown (the FMUs' own exit is checked in test_fmus_process_exit.py).
os._exit(0)
