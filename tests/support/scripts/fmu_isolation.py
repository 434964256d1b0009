"""The pythonfmu FMUs and cargo_cosim in one interpreter, imported in a given order (test_fmus_isolation.py).

argv: the scenario (``fmu-first``, ``cargo-cosim-first``, ``hidden``), then the FMUs. Prints one JSON line.

The script ends with a normal interpreter exit after its output (the teardown itself is checked in
test_fmus_process_exit.py).
"""

import importlib.abc
import json
import sys

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave


def run(path, name, steps=5):
    md = read_model_description(path)
    d = extract(path)
    s = FMU2Slave(guid=md.guid, unzipDirectory=d, modelIdentifier=md.coSimulation.modelIdentifier,
                  instanceName=name)
    s.instantiate()
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.exitInitializationMode()
    for k in range(steps):
        s.doStep(k * 1e-3, 1e-3)
    vr = [v.valueReference for v in md.modelVariables if v.causality == "output" and v.type == "Real"]
    values = s.getReal(vr)
    s.terminate()
    s.freeInstance()
    return str(d), values


def origin(module_name):
    module = sys.modules.get(module_name)
    return getattr(module, "__file__", None)


def fmu_first(paths):
    dirs = [run(p, f"i{i}")[0] for i, p in enumerate(paths)]
    dirs += [run(paths[0], "again")[0]]
    import pythonfmu  # noqa: F401

    import cargo_cosim.master
    import cargo_cosim.physics.road  # noqa: F401
    return {"dirs": dirs, "cargo_cosim": origin("cargo_cosim"), "path": sys.path,
            "road": origin("cargo_cosim.physics.road"), "pythonfmu": origin("pythonfmu"),
            "modules": sorted(m for m in sys.modules if m.startswith("cargo_cosim_"))}


def cargo_cosim_first(paths):
    import pythonfmu  # noqa: F401

    import cargo_cosim.master
    import cargo_cosim.physics.road  # noqa: F401
    results = [run(p, f"i{i}") for i, p in enumerate(paths)]
    bundles = {m: origin(m) for m in sys.modules if m.startswith("cargo_cosim_") and m.endswith("_lib.physics")}
    return {"dirs": [d for d, _ in results], "bundles": bundles,
            "cargo_cosim": origin("cargo_cosim"), "road": origin("cargo_cosim.physics.road")}


class Block(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] in ("cargo_cosim", "pythonfmu"):
            raise ImportError(f"{name} is hidden in this test")
        return None


def hidden(paths):
    sys.meta_path.insert(0, Block())
    values = [run(p, f"i{i}", steps=50)[1] for i, p in enumerate(paths)]
    return {"values": values, "leaked": sorted(m for m in sys.modules
                                               if m.split(".")[0] in ("cargo_cosim", "pythonfmu"))}


SCENARIOS = {"fmu-first": fmu_first, "cargo-cosim-first": cargo_cosim_first, "hidden": hidden}
print(json.dumps(SCENARIOS[sys.argv[1]](sys.argv[2:])))
sys.stdout.flush()
