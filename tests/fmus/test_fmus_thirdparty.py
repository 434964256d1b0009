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
import textwrap
from pathlib import Path

import numpy as np
import pytest

from cargo_cosim.physics.cargo_vertical import CargoVertical, CargoVerticalParams
from cargo_cosim.physics.road import SineRoad
from cargo_cosim.physics.suspension import QuarterVehicle

pytestmark = pytest.mark.thirdparty
MODELS = ("RoadProfile", "VehicleSuspension", "CargoSecuring")

LIBCOSIM_SCRIPT = textwrap.dedent('''
    import json, sys
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimExecution import CosimExecution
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
    # This teardown aborted ("corrupted double-linked list", SIGABRT) in a clean-clone CI run, after every result
    # above was printed: pythonfmu's use after free at exit(), which hit FMPy and ecos as well and is worked
    # around in the status shim (6. in its header comment; test_fmus_process_exit.py). Teardown is still skipped
    # here, as in verification/hosts/isolated.py: this test checks the results, not libcosim's teardown.
    import os
    os._exit(0)
''')


@pytest.mark.slow
def test_libcosim_loads_and_steps_each_fmu(built_fmus):
    if importlib.util.find_spec("libcosimpy") is None:
        pytest.skip("libcosimpy is not installed (pip install libcosimpy)")
    args = [sys.executable, "-c", LIBCOSIM_SCRIPT] + [str(built_fmus[m]) for m in MODELS]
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
