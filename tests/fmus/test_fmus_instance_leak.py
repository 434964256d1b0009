"""Instantiate/free cycles of a Python FMU in one process do not leak (issue 15).

pythonfmu 0.7's binary (still the FMUs' win64 one) leaks, per fmi2Instantiate, the MRO list of every class of the
model module's namespace (and, with the class defined in that module, a whole copy of the class), and drops a
reference to the module's dict that it never took (cargo_cosim/fmi/runtime/slave.py, _release_find_class_leak);
the model module is packed so that this does no harm. The linux64 binary is ours (cargo_cosim/fmi/binary): it
imports the model module once and builds each instance with the model's fmi2_instantiate. Measured in a fresh
process: RSS, the number of model classes and the module dict's reference count over many cycles.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from support import SCRIPTS

SRC = Path(__file__).resolve().parents[2] / "src"


def _cycles(fmu: Path, model: str, n: int) -> dict:
    env = dict(os.environ, PYTHONPATH=str(SRC))
    done = subprocess.run([sys.executable, str(SCRIPTS / "instance_cycles.py"), str(fmu), model, str(n)], env=env,
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    return json.loads(done.stdout.strip().splitlines()[-1])


def test_the_model_module_is_one_import_of_the_class(built_fmus):
    with zipfile.ZipFile(built_fmus["RoadProfile"]) as zf:
        module = zf.read("resources/slavemodule.txt").decode().strip()
        text = zf.read(f"resources/{module}.py").decode()
        assert f"resources/{module}_lib/model.py" in zf.namelist()
    code = [line for line in text.splitlines() if line and not line.startswith(("#", " ")) and '"""' not in line]
    assert "class " not in text.split('"""')[-1]  # nothing but imports after the docstring
    assert code[-1] == f"from {module}_lib.model import RoadProfile  # noqa: E402,F401"


@pytest.mark.slow
def test_many_instances_keep_one_class_and_the_module_dict_count(built_fmus):
    out = _cycles(built_fmus["RoadProfile"], "RoadProfile", 200)
    assert out["classes"] == 1  # no copy of the model class survives an instantiation
    assert out["dict_refs"] == 0  # no reference taken or dropped per instance
    assert out["rss_growth_mib"] < 1.5  # with pythonfmu's binary ~2 KiB per cycle remained; ~24 KiB unpatched


@pytest.mark.slow
@pytest.mark.parametrize("model", ["RoadProfile", "VehicleSuspension", "CargoSecuring"])
def test_2000_instantiate_free_cycles_grow_rss_by_less_than_5_mb(built_fmus, model):
    out = _cycles(built_fmus[model], model, 2000)
    assert out["classes"] == 1 and out["dict_refs"] == 0
    assert out["rss_growth_mib"] * 2 ** 20 < 5e6
