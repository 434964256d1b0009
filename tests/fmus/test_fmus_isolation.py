"""The bundled physics never shadows the installed package (or another FMU's copy), and works without it.

pythonfmu FMUs share the host's interpreter and put their resources folder on sys.path, so each case runs in
a fresh interpreter (subprocess): the order of imports is the thing under test.
"""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

import cargo_cosim

PRELUDE = textwrap.dedent('''
    import json, sys
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    def run(path, name, steps=5):
        md = read_model_description(path)
        d = extract(path)
        s = FMU2Slave(guid=md.guid, unzipDirectory=d, modelIdentifier=md.coSimulation.modelIdentifier,
                      instanceName=name)
        s.instantiate(); s.setupExperiment(startTime=0.0); s.enterInitializationMode(); s.exitInitializationMode()
        for k in range(steps):
            s.doStep(k * 1e-3, 1e-3)
        vr = [v.valueReference for v in md.modelVariables if v.causality == "output" and v.type == "Real"]
        values = s.getReal(vr)
        s.terminate(); s.freeInstance()
        return str(d), values

    def origin(module_name):
        module = sys.modules.get(module_name)
        return getattr(module, "__file__", None)
''')


# Interpreter teardown after pythonfmu FMUs were loaded has aborted now and then ("corrupted double-linked list",
# SIGABRT) after every result was printed: a use after free in pythonfmu's library at exit(), worked around in
# the status shim (6. in its header comment) and tested in test_fmus_process_exit.py, not what these tests check.
# The scripts end with os._exit(0) after their output, as the console scripts do (cargo_cosim.cli.console_main).
EPILOGUE = "\nimport os as _os\nsys.stdout.flush()\n_os._exit(0)\n"


def _run(code: str, *args: str) -> dict:
    done = subprocess.run([sys.executable, "-c", PRELUDE + textwrap.dedent(code) + EPILOGUE, *args],
                          capture_output=True, text=True, timeout=180)
    assert done.returncode == 0, f"subprocess failed:\n{done.stdout}\n{done.stderr}"
    return json.loads(done.stdout.strip().splitlines()[-1])


def _paths(built_fmus) -> list:
    return [str(built_fmus[m]) for m in ("RoadProfile", "VehicleSuspension", "CargoSecuring")]


@pytest.mark.slow
def test_fmu_first_then_import_cargo_cosim_master(built_fmus):
    out = _run('''
        dirs = [run(p, f"i{i}")[0] for i, p in enumerate(sys.argv[1:])]
        dirs += [run(sys.argv[1], "again")[0]]
        import cargo_cosim.master, cargo_cosim.physics.road, pythonfmu
        print(json.dumps({"dirs": dirs, "cargo_cosim": origin("cargo_cosim"), "path": sys.path,
                          "road": origin("cargo_cosim.physics.road"), "pythonfmu": origin("pythonfmu"),
                          "modules": sorted(m for m in sys.modules if m.startswith("cargo_cosim_"))}))
    ''', *_paths(built_fmus))
    installed = str(Path(cargo_cosim.__file__).parent)
    assert out["cargo_cosim"].startswith(installed) and out["road"].startswith(installed)
    assert not any(out["pythonfmu"].startswith(d) for d in out["dirs"])  # the FMUs' private copy is elsewhere
    # pythonfmu puts each instance's resources folder on sys.path; the FMU takes it out again
    assert not any(entry.startswith(d) for entry in out["path"] for d in out["dirs"])
    tops = {m.split(".")[0] for m in out["modules"]}
    assert len([t for t in tops if t.endswith("_lib")]) == 3  # one private bundle per FMU, none shared


@pytest.mark.slow
def test_cargo_cosim_first_then_fmus(built_fmus):
    out = _run('''
        import cargo_cosim.master, cargo_cosim.physics.road, pythonfmu
        results = [run(p, f"i{i}") for i, p in enumerate(sys.argv[1:])]
        bundles = {m: origin(m) for m in sys.modules if m.startswith("cargo_cosim_") and m.endswith("_lib.physics")}
        print(json.dumps({"dirs": [d for d, _ in results], "bundles": bundles,
                          "cargo_cosim": origin("cargo_cosim"), "road": origin("cargo_cosim.physics.road")}))
    ''', *_paths(built_fmus))
    installed = str(Path(cargo_cosim.__file__).parent)
    assert out["cargo_cosim"].startswith(installed) and out["road"].startswith(installed)
    assert len(out["bundles"]) == 3
    for module_file in out["bundles"].values():  # each FMU runs its own bundled physics, from its own folder
        assert any(module_file.startswith(d) for d in out["dirs"])


@pytest.mark.slow
def test_fmus_run_without_cargo_cosim_or_pythonfmu_installed(built_fmus):
    out = _run('''
        import importlib.abc
        class Block(importlib.abc.MetaPathFinder):
            def find_spec(self, name, path=None, target=None):
                if name.split(".")[0] in ("cargo_cosim", "pythonfmu"):
                    raise ImportError(f"{name} is hidden in this test")
                return None
        sys.meta_path.insert(0, Block())
        values = [run(p, f"i{i}", steps=50)[1] for i, p in enumerate(sys.argv[1:])]
        print(json.dumps({"values": values, "leaked": sorted(m for m in sys.modules
                                                             if m.split(".")[0] in ("cargo_cosim", "pythonfmu"))}))
    ''', *_paths(built_fmus))
    assert out["leaked"] == []
    road, vehicle, cargo = out["values"]
    assert abs(road[2] - 50e-3 * 60 / 3.6) < 1e-12  # distance = v t after 50 steps of 1 ms
    assert all(v == v for v in vehicle + cargo)  # finite numbers, no NaN
    assert cargo[3] == 22314.6  # tension_1 at rest = the pretension E A eps0 (Eq. 10)
