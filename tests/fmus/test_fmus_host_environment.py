"""The Python FMUs in hosts with and without Python: they work where they can, and fail loudly where they cannot.

The FMU's binary calls the Python C API without linking libpython (a host with no Python symbols, such as the
native ``ecos`` executable, could not load it: "undefined symbol: _Py_NoneStruct"). It therefore loads libpython
itself (src/cargo_cosim/fmi/binary/python_embed.c; the failures: fmi2Instantiate in fmi2_python.c)
(RTLD_GLOBAL), and when it cannot, or when the model's Python code does not import, fmi2Instantiate returns NULL
(FMI 2.0 section 2.1.5: "If a null pointer is returned, then instantiation failed") and says why, on the host's
logger and on stderr. ecos 0.7.2 ignores that NULL and every later status and used to write all-zero results with
exit status 0; the binary ends such a process with status 1 at the first call on the NULL instance.

Each host runs in a subprocess with an environment built here (``env -i`` style), so the tests see exactly the
variables they name. The ecos binary ships in the ecospy wheel without the exec bit: a copy is made executable.
"""

from __future__ import annotations

import csv
import importlib.util
import os
import subprocess
import sys
import sysconfig
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description

from cargo_cosim.physics.road import SineRoad

from support import SCRIPTS

pytestmark = pytest.mark.thirdparty
FIX = ("set CARGO_COSIM_PYTHON to a python3 that has numpy and scipy (a venv's bin/python3 works), or preload "
       "libpython3.X.so (LD_PRELOAD) and put numpy and scipy on PYTHONPATH")


def _site_packages() -> str:
    # where numpy and scipy really are (in a virtual environment with --system-site-packages that is the base
    # interpreter's site-packages, not sysconfig's purelib of the venv)
    import numpy
    import scipy

    folders = [str(Path(m.__file__).resolve().parents[1]) for m in (numpy, scipy)]
    paths = sysconfig.get_paths()
    return os.pathsep.join(dict.fromkeys(folders + [paths["purelib"], paths["platlib"]]))


def _broken_package(folder: Path, name: str) -> Path:
    """A folder holding a package ``name`` whose import raises ImportError (put first on PYTHONPATH to hide the
    real one)."""
    package = folder / name
    package.mkdir(parents=True)
    (package / "__init__.py").write_text(f'raise ImportError("{name} deliberately broken for a test")\n')
    return folder


@pytest.fixture(scope="module")
def ecos(ecos_executable) -> Path:
    return ecos_executable


def _run_ecos(ecos: Path, fmu: Path, cwd: Path, env: dict) -> subprocess.CompletedProcess:
    # 0.1 s in 1 ms steps: ecos 0.7.2 divides by (steps / 10) for its progress output, fewer than 10 steps SIGFPE
    cmd = [str(ecos), "simulate", "--path", str(fmu), "--stopTime", "0.1", "--stepSize", "0.001", "--noParallel",
           "-l", "warn"]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=180, cwd=cwd, env=env)


def _csv_rows(path: Path) -> list:
    if not path.is_file():
        return []
    with path.open() as handle:
        return list(csv.reader(handle))


def _columns(rows: list) -> dict:
    header = [h.strip().split("::")[-1].split("[")[0] for h in rows[0]]
    return {name: np.array([float(r[i]) for r in rows[1:]]) for i, name in enumerate(header)}


# ------------------------------------------------------------------------------------- ecos without LD_PRELOAD
@pytest.mark.slow
def test_ecos_runs_the_fmus_with_only_pythonpath_set(built_fmus, ecos, tmp_path):
    """No LD_PRELOAD, no PATH, no HOME: the binary finds <prefix>/lib/libpython3.Y.so from PYTHONPATH."""
    env = {"PYTHONPATH": _site_packages()}
    results = {}
    for model in ("RoadProfile", "VehicleSuspension", "CargoSecuring"):
        cwd = tmp_path / model
        cwd.mkdir()
        done = _run_ecos(ecos, built_fmus[model], cwd, env)
        assert done.returncode == 0, f"{model}: env {env}\n{done.stdout[-2000:]}\n{done.stderr[-2000:]}"
        results[model] = _columns(_csv_rows(cwd / f"{model}.csv"))
    # ecos writes %f (6 decimals, so compare to 1e-6 absolute) and logs the state before each step: row k is t_k
    road = results["RoadProfile"]
    assert road["time"][-1] == pytest.approx(0.099, abs=1e-9)
    sine = SineRoad.from_frequency(0.5e-3, 0.33, 60 / 3.6)  # the RoadProfile defaults (its modelDescription)
    assert np.max(np.abs(road["z"][1:] - sine.z_m(road["time"][1:]))) < 1e-6
    assert road["z"][-1] > 1e-4  # really moving: 0.5 mm sin(2 pi 0.33 Hz 0.099 s) = 0.1 mm
    # the symptom of the bug: every parameter read 0; now each reads its declared start value
    md = read_model_description(str(built_fmus["VehicleSuspension"]))
    starts = {v.name: float(v.start) for v in md.modelVariables if v.causality == "parameter"}
    assert starts["k_tire"] > 0.0
    for name, start in starts.items():
        assert np.all(results["VehicleSuspension"][name] == pytest.approx(start, rel=1e-6, abs=1e-6)), name
    assert np.all(np.abs(results["CargoSecuring"]["tension_1"] - 22314.6) < 1e-6)  # at rest: T0 (paper Eq. 10)


@pytest.mark.slow
def test_ecos_finds_the_libpython_of_python3_on_path(built_fmus, ecos, tmp_path):
    """Only PATH (this interpreter's folder first): the binary asks that python3 for its libpython; numpy is in its
    own site-packages."""
    python3 = Path(sys.executable).parent / "python3"
    if not python3.is_file():
        pytest.skip(f"no python3 next to {sys.executable}")
    env = {"PATH": os.pathsep.join([str(python3.parent), "/usr/bin", "/bin"])}
    done = _run_ecos(ecos, built_fmus["VehicleSuspension"], tmp_path, env)
    assert done.returncode == 0, done.stderr[-2000:]
    data = _columns(_csv_rows(tmp_path / "VehicleSuspension.csv"))
    assert np.all(data["k_tire"] > 0.0)


@pytest.mark.slow
def test_ecos_uses_an_explicit_libpython(built_fmus, ecos, tmp_path):
    """CARGO_COSIM_LIBPYTHON names the library; numpy comes from that Python's own site-packages, or, when this
    interpreter is a virtual environment's (whose numpy the base Python does not see), from PYTHONPATH."""
    libdir, name = sysconfig.get_config_var("LIBDIR"), sysconfig.get_config_var("INSTSONAME")
    library = Path(libdir or "") / (name or "")
    if not library.is_file() or ".so" not in library.name:
        pytest.skip(f"this Python has no shared libpython ({library}); build it with --enable-shared")
    env = {"CARGO_COSIM_LIBPYTHON": str(library)}
    if sys.prefix != sys.base_prefix:
        env["PYTHONPATH"] = _site_packages()
    done = _run_ecos(ecos, built_fmus["VehicleSuspension"], tmp_path, env)
    assert done.returncode == 0, done.stderr[-2000:]
    data = _columns(_csv_rows(tmp_path / "VehicleSuspension.csv"))
    assert np.all(data["k_tire"] > 0.0)


@pytest.mark.slow
def test_ecos_runs_in_the_environment_of_cargo_cosim_python(built_fmus, ecos, tmp_path):
    """CARGO_COSIM_PYTHON names a python3 (this one, a venv's in a plain venv): its libpython is loaded and its
    sys.path used, so numpy comes from where that python3 has it, with no PATH and no PYTHONPATH."""
    env = {"CARGO_COSIM_PYTHON": sys.executable}
    done = _run_ecos(ecos, built_fmus["VehicleSuspension"], tmp_path, env)
    assert done.returncode == 0, done.stderr[-2000:]
    data = _columns(_csv_rows(tmp_path / "VehicleSuspension.csv"))
    assert np.all(data["k_tire"] > 0.0)


def test_ecos_fails_loudly_when_cargo_cosim_python_is_not_a_python(built_fmus, ecos, tmp_path):
    bogus = tmp_path / "no_such_python3"
    done = _run_ecos(ecos, built_fmus["VehicleSuspension"], tmp_path, {"CARGO_COSIM_PYTHON": str(bogus)})
    assert done.returncode == 1, done.stderr[-2000:]
    assert f"cannot load the libpython of CARGO_COSIM_PYTHON={bogus}" in done.stderr and FIX in done.stderr
    assert len(_csv_rows(tmp_path / "VehicleSuspension.csv")) <= 1


def test_ecos_fails_loudly_when_libpython_cannot_be_loaded(built_fmus, ecos, tmp_path):
    missing = tmp_path / "no_such_dir" / "libpython3.11.so"
    done = _run_ecos(ecos, built_fmus["VehicleSuspension"], tmp_path, {"CARGO_COSIM_LIBPYTHON": str(missing)})
    assert done.returncode == 1, done.stderr[-2000:]
    assert "fmi2Instantiate failed" in done.stderr and f"CARGO_COSIM_LIBPYTHON={missing}" in done.stderr
    assert FIX in done.stderr
    assert "called with a NULL instance after fmi2Instantiate failed" in done.stderr
    assert len(_csv_rows(tmp_path / "VehicleSuspension.csv")) <= 1  # a header at most: not one row of results


@pytest.mark.slow
def test_ecos_fails_loudly_when_the_model_cannot_import_numpy(built_fmus, ecos, tmp_path):
    """libpython loads, but numpy does not import: fmi2Instantiate fails, the reason reaches stderr."""
    fake = _broken_package(tmp_path / "fake", "numpy")
    env = {"PYTHONPATH": os.pathsep.join([str(fake), _site_packages()])}
    done = _run_ecos(ecos, built_fmus["CargoSecuring"], tmp_path, env)
    assert done.returncode == 1, done.stderr[-2000:]
    assert "numpy deliberately broken for a test" in done.stderr
    assert "the model's Python code did not load in the Python of" in done.stderr and FIX in done.stderr
    assert len(_csv_rows(tmp_path / "CargoSecuring.csv")) <= 1


# ------------------------------------------------------------------------------------------ Python hosts


@pytest.mark.slow
def test_fmpy_ignores_the_libpython_search(built_fmus, tmp_path):
    """In a Python host libpython is already global: CARGO_COSIM_LIBPYTHON (here bogus) is never looked at."""
    env = dict(os.environ, CARGO_COSIM_LIBPYTHON=str(tmp_path / "bogus.so"))
    done = subprocess.run([sys.executable, str(SCRIPTS / "fmpy_simulate_one.py"), str(built_fmus["RoadProfile"])],
                          capture_output=True, text=True, timeout=180, env=env)
    assert done.returncode == 0, done.stderr[-2000:]
    z = float(done.stdout.split("Z", 1)[1])
    assert z == pytest.approx(SineRoad.from_frequency(0.5e-3, 0.33, 60 / 3.6).z_m(0.1), abs=1e-12)


@pytest.mark.slow
def test_fmpy_reports_a_model_that_cannot_import(built_fmus, tmp_path):
    """FMPy honours the NULL: it raises, and the binary's message (cause and fix) is on stderr."""
    # the vehicle's physics imports scipy (scipy.linalg.expm), FMPy does not; the road no longer needs scipy at all
    fake = _broken_package(tmp_path / "fake", "scipy")
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(fake), os.environ.get("PYTHONPATH", "")]))
    done = subprocess.run([sys.executable, str(SCRIPTS / "fmpy_simulate_one.py"),
                           str(built_fmus["VehicleSuspension"]), "z_platform"],
                          capture_output=True, text=True, timeout=180, env=env)
    assert done.returncode == 3, f"{done.stdout}\n{done.stderr[-2000:]}"
    assert "REFUSED" in done.stdout
    assert "scipy deliberately broken for a test" in done.stderr and FIX in done.stderr


def test_libcosim_reports_a_model_that_cannot_import(built_fmus, tmp_path):
    if importlib.util.find_spec("libcosimpy") is None:
        pytest.skip("libcosimpy is not installed (pip install libcosimpy)")
    fake = _broken_package(tmp_path / "fake", "scipy")
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(fake), os.environ.get("PYTHONPATH", "")]))
    done = subprocess.run([sys.executable, str(SCRIPTS / "libcosim_create.py"), str(built_fmus["VehicleSuspension"])],
                          capture_output=True, text=True, timeout=180, env=env)
    assert done.returncode == 0, done.stderr[-2000:]
    # libcosim saw the NULL from fmi2Instantiate and refused the slave (its logger also writes to stdout)
    assert done.stdout.strip().splitlines()[-1] == "REFUSED"
    assert "scipy deliberately broken for a test" in done.stderr and FIX in done.stderr


# ------------------------------------------------------------------------------------------ a plain C host
COUPLING = [("road", "z", "vehicle", "z_road"), ("vehicle", "z_platform", "cargo", "z_platform"),
            ("vehicle", "v_platform", "cargo", "v_platform"), ("cargo", "F_platform", "vehicle", "F_cargo")]
RECORDED = [("vehicle", "z_platform"), ("cargo", "z_cargo"), ("cargo", "tension_1"), ("cargo", "F_platform")]
MODELS = {"road": "RoadProfile", "vehicle": "VehicleSuspension", "cargo": "CargoSecuring"}


def _jacobi_in_fmpy(folders: dict, h: float, n: int) -> np.ndarray:
    """fmi2_host.c's algorithm (verification/fmi2_host: initial propagation, Jacobi, inputs held, t_k = k h, a
    row per point), call for call, through FMPy in this process: the reference for the C host."""
    from fmpy.fmi2 import FMU2Slave

    slaves, refs = {}, {}
    for name, folder in folders.items():
        md = read_model_description(str(folder / "modelDescription.xml"))
        refs[name] = {v.name: v.valueReference for v in md.modelVariables}
        slaves[name] = FMU2Slave(guid=md.guid, unzipDirectory=str(folder), modelIdentifier=MODELS[name],
                                 instanceName=name)
        slaves[name].instantiate()
        slaves[name].setupExperiment(startTime=0.0)
        slaves[name].enterInitializationMode()
    for s in slaves.values():
        s.exitInitializationMode()
    links = [(slaves[a], refs[a][x], slaves[b], refs[b][y]) for a, x, b, y in COUPLING]
    for _ in range(len(links) + 1):
        for src, sv, dst, dv in links:
            dst.setReal([dv], src.getReal([sv]))
    rows = []
    for k in range(n + 1):
        if k > 0:
            values = [src.getReal([sv]) for src, sv, _, _ in links]
            for (_, _, dst, dv), value in zip(links, values):
                dst.setReal([dv], value)
            for s in slaves.values():
                s.doStep(currentCommunicationPoint=(k - 1) * h, communicationStepSize=h)
        rows.append([k * h] + [slaves[c].getReal([refs[c][v]])[0] for c, v in RECORDED])
    for s in slaves.values():
        s.terminate()
        s.freeInstance()
    return np.array(rows)


def test_a_plain_c_host_runs_the_coupled_fmus_bit_for_bit(built_fmus, tmp_path):
    """A non-Python process (verification/fmi2_host, compiled here) loads libpython through the FMUs
    (CARGO_COSIM_PYTHON only), couples road, vehicle and cargo and gets exactly FMPy's numbers."""
    import zipfile

    from cargo_cosim.verification.windows import build_host

    host = build_host("linux", tmp_path / "host")
    folders = {}
    for name, model in MODELS.items():
        folders[name] = tmp_path / name
        with zipfile.ZipFile(built_fmus[model]) as archive:
            archive.extractall(folders[name])
    refs = {name: {v.name: v for v in read_model_description(str(f / "modelDescription.xml")).modelVariables}
            for name, f in folders.items()}
    lines = [f"fmu {name} {folders[name]}/binaries/linux64/{MODELS[name]}.so "
             f"{read_model_description(str(folders[name] / 'modelDescription.xml')).guid}" for name in MODELS]
    lines += [f"connect {a} {refs[a][x].valueReference} {b} {refs[b][y].valueReference}" for a, x, b, y in COUPLING]
    lines += [f"record {c} {refs[c][v].valueReference} {c}.{v}" for c, v in RECORDED]
    lines.append("run 0.001 300")
    (tmp_path / "config.txt").write_text("\n".join(lines) + "\n")
    done = subprocess.run([str(host), str(tmp_path / "config.txt"), str(tmp_path / "out.csv")], capture_output=True,
                          text=True, timeout=300, env={"CARGO_COSIM_PYTHON": sys.executable}, check=False)
    assert done.returncode == 0, done.stderr[-2000:]
    from_c = np.loadtxt(tmp_path / "out.csv", delimiter=",", skiprows=1)
    from_fmpy = _jacobi_in_fmpy(folders, 1e-3, 300)
    assert from_c.shape == (301, 1 + len(RECORDED))
    assert np.array_equal(from_c, from_fmpy)  # %.17g round-trips every double
    assert np.ptp(from_c[:, 2]) > 1e-5  # the cargo moved (sine road, 0.5 mm)
