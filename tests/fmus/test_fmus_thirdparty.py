"""Each FMU loads and steps in the third-party hosts available here: libcosim (libcosimpy) and ecos (ecospy's
native executable). Each host runs in a subprocess so that a host crash cannot take pytest down.

ecos is not a Python program: it needs Debian's libtbb12, libpython preloaded (pythonfmu's binary does not link
libpython) and numpy on PYTHONPATH. The exact command line is built by ``ecos_command`` and printed on failure.
"""

from __future__ import annotations

import csv
import importlib.util
import json
import math
import os
import subprocess
import sys
import sysconfig
from pathlib import Path

import numpy as np
import pytest

from cargo_cosim.physics.cargo_vertical import CargoVertical, CargoVerticalParams
from cargo_cosim.physics.road import SineRoad
from cargo_cosim.physics.suspension import QuarterVehicle

from support import SCRIPTS

pytestmark = pytest.mark.thirdparty
MODELS = ("RoadProfile", "VehicleSuspension", "CargoSecuring")


@pytest.mark.slow
def test_libcosim_loads_and_steps_each_fmu(built_fmus):
    if importlib.util.find_spec("libcosimpy") is None:
        pytest.skip("libcosimpy is not installed (pip install libcosimpy)")
    args = [sys.executable, str(SCRIPTS / "libcosim_steps.py")] + [str(built_fmus[m]) for m in MODELS]
    done = subprocess.run(args, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-3000:]
    out = json.loads(done.stdout.strip().splitlines()[-1])
    for name in ("road", "vehicle", "cargo", "coupled"):
        assert out[name]["ok"], name
    # the same runs on the physics layer (libcosim: t_k = k * 1 ms, inputs held); 1e-9: libcosim converts its
    # integer-nanosecond times to doubles, which may move t and h by an ulp
    t = 1.0
    z, distance = out["road"]["values"]
    assert z == pytest.approx(SineRoad.from_frequency(0.5e-3, 0.33, 60 / 3.6).z_m(t), abs=1e-12)
    assert distance == pytest.approx(60 / 3.6 * t, rel=1e-12)
    vehicle, x = QuarterVehicle(), np.zeros(4)
    for _ in range(1000):
        x = vehicle.step(x, [0.01, 0.0, 0.0], 1e-3)
    assert out["vehicle"]["values"][0] == pytest.approx(x[2], rel=1e-9)
    assert out["vehicle"]["values"][1] == pytest.approx(vehicle.accelerations(x, [0.01, 0.0, 0.0])[1], rel=1e-9)
    cargo, xc = CargoVertical(CargoVerticalParams()), np.zeros(2)
    for _ in range(1000):
        xc = cargo.step(xc, 1e-3, 0.0, 1e-3)
    assert out["cargo"]["values"][0] == pytest.approx(xc[0], rel=1e-9)
    assert out["cargo"]["values"][1] == pytest.approx(cargo.outputs(xc, 1e-3, 0.0).tensions_N[0], rel=1e-9)
    assert math.isfinite(out["coupled"]["values"][0]) and out["coupled"]["values"][0] != 0.0


# ----------------------------------------------------------------------------------------------------- ecos
def _libpython() -> Path | None:
    name = sysconfig.get_config_var("LDLIBRARY") or ""
    path = Path(sysconfig.get_config_var("LIBDIR") or "") / name
    return path if (name.endswith(".so") or ".so." in name) and path.is_file() else None


def ecos_command(ecos: Path, fmu: Path, stop_s: float, step_s: float) -> tuple[list, dict]:
    """The ecos invocation that works here: ``LD_PRELOAD=<libpython> PYTHONPATH=<site-packages> ecos simulate ...``."""
    env = dict(os.environ)
    env["LD_PRELOAD"] = str(_libpython())
    env["PYTHONPATH"] = os.pathsep.join([sysconfig.get_paths()["purelib"], sysconfig.get_paths()["platlib"]])
    cmd = [str(ecos), "simulate", "--path", str(fmu), "--stopTime", repr(stop_s), "--stepSize", repr(step_s),
           "--noParallel", "-l", "warn"]
    return cmd, env


@pytest.fixture(scope="module")
def ecos(ecos_executable) -> Path:
    if _libpython() is None or not _libpython().is_file():
        pytest.skip("this Python has no shared libpython to preload into ecos (build it with --enable-shared)")
    return ecos_executable


def _read_csv(path: Path) -> dict:
    with path.open() as handle:
        rows = list(csv.reader(handle))
    header = [h.strip().split("::")[-1].split("[")[0] for h in rows[0]]
    return {name: np.array([float(r[i]) for r in rows[1:]]) for i, name in enumerate(header)}


@pytest.mark.slow
@pytest.mark.parametrize("model", MODELS)
def test_ecos_loads_and_steps_each_fmu(built_fmus, ecos, tmp_path, model):
    cmd, env = ecos_command(ecos, built_fmus[model], 0.1, 1e-3)
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=180, cwd=tmp_path, env=env)
    shown = f"LD_PRELOAD={env['LD_PRELOAD']} PYTHONPATH={env['PYTHONPATH']} {' '.join(cmd)}"
    assert done.returncode == 0, f"{shown}\n{done.stdout[-2000:]}\n{done.stderr[-2000:]}"
    data = _read_csv(tmp_path / f"{model}.csv")
    # ecos writes %f (6 decimals): compare to 1e-6 absolute; it logs the state before each step, so row k is t_k
    assert data["time"][-1] == pytest.approx(0.099, abs=1e-9), shown
    if model == "RoadProfile":
        road = SineRoad.from_frequency(0.5e-3, 0.33, 60 / 3.6)
        assert np.max(np.abs(data["distance"] - 60 / 3.6 * data["time"])) < 1e-6
        assert np.max(np.abs(data["z"][1:] - road.z_m(data["time"][1:]))) < 1e-6
        assert data["z"][-1] > 1e-4  # really moving: 0.5 mm sin(2 pi 0.33 0.099 s) = 0.1 mm
    elif model == "VehicleSuspension":
        assert np.all(data["z_platform"] == 0.0)  # no input: stays at static equilibrium
    else:
        assert np.all(np.abs(data["tension_1"] - 22314.6) < 1e-6)  # at rest every rope carries T0 (Eq. 10)
        assert np.all(np.abs(data["required_tension"] - 15388.218507) < 1e-6)  # Eq. 12: 15.39 kN
