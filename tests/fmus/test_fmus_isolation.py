"""The bundled physics never shadows the installed package (or another FMU's copy), and works without it.

Python FMUs share the host's interpreter and import from their resources folder, so each case runs in
a fresh interpreter (subprocess): the order of imports is the thing under test.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

import cargo_cosim

from support import SCRIPTS


def _run(scenario: str, *args: str) -> dict:
    done = subprocess.run([sys.executable, str(SCRIPTS / "fmu_isolation.py"), scenario, *args],
                          capture_output=True, text=True, timeout=180)
    assert done.returncode == 0, f"subprocess failed:\n{done.stdout}\n{done.stderr}"
    return json.loads(done.stdout.strip().splitlines()[-1])


def _paths(built_fmus) -> list:
    return [str(built_fmus[m]) for m in ("RoadProfile", "VehicleSuspension", "CargoSecuring")]


@pytest.mark.slow
def test_fmu_first_then_import_cargo_cosim_master(built_fmus):
    out = _run("fmu-first", *_paths(built_fmus))
    installed = str(Path(cargo_cosim.__file__).parent)
    assert out["cargo_cosim"].startswith(installed) and out["road"].startswith(installed)
    assert not any(out["pythonfmu"].startswith(d) for d in out["dirs"])  # the FMUs' private copy is elsewhere
    # the binary puts the resources folder on sys.path only while it imports the model module
    assert not any(entry.startswith(d) for entry in out["path"] for d in out["dirs"])
    tops = {m.split(".")[0] for m in out["modules"]}
    assert len([t for t in tops if t.endswith("_lib")]) == 3  # one private bundle per FMU, none shared


@pytest.mark.slow
def test_cargo_cosim_first_then_fmus(built_fmus):
    out = _run("cargo-cosim-first", *_paths(built_fmus))
    installed = str(Path(cargo_cosim.__file__).parent)
    assert out["cargo_cosim"].startswith(installed) and out["road"].startswith(installed)
    assert len(out["bundles"]) == 3
    for module_file in out["bundles"].values():  # each FMU runs its own bundled physics, from its own folder
        assert any(module_file.startswith(d) for d in out["dirs"])


@pytest.mark.slow
def test_fmus_run_without_cargo_cosim_or_pythonfmu_installed(built_fmus):
    out = _run("hidden", *_paths(built_fmus))
    assert out["leaked"] == []
    road, vehicle, cargo = out["values"]
    assert abs(road[2] - 50e-3 * 60 / 3.6) < 1e-12  # distance = v t after 50 steps of 1 ms
    assert all(v == v for v in vehicle + cargo)  # finite numbers, no NaN
    assert cargo[3] == 22314.6  # tension_1 at rest = the pretension E A eps0 (Eq. 10)
