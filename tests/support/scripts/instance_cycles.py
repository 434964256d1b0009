"""Instantiate/free cycles of one FMU in one process, with the resident set size (test_fmus_instance_leak.py)."""

import gc
import json
import sys
from pathlib import Path

from cargo_cosim.master.fmu2 import Fmu2Component


def rss_mib():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * 4096 / 2 ** 20

comp = Fmu2Component("x", Path(sys.argv[1]))
def cycle():
    comp.instantiate()
    comp.setup_experiment(0.0, 1.0)
    comp.enter_initialization_mode()
    comp.exit_initialization_mode()
    assert comp.bind_do_step()(0.0, 1e-3, 1) == 0
    comp.terminate()
    comp._terminated = False  # noqa: SLF001 - a terminated instance may be freed and instantiated again
    comp.free()
for _ in range(20):
    cycle()
gc.collect()
module = next(m for name, m in sys.modules.items() if name.startswith("cargo_cosim_") and "_lib" not in name)
refs0, rss0 = sys.getrefcount(module.__dict__), rss_mib()
for _ in range(int(sys.argv[3])):
    cycle()
gc.collect()
cls = module.__dict__[sys.argv[2]]
print(json.dumps({"rss_growth_mib": rss_mib() - rss0, "dict_refs": sys.getrefcount(module.__dict__) - refs0,
                  "classes": sum(1 for o in gc.get_objects() if isinstance(o, type) and o.__name__ == sys.argv[2])}))
