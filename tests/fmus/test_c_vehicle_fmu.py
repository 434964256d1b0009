"""The C VehicleSuspension FMU (models/VehicleSuspension, built by cargo_cosim.cargo.c_vehicle.build_c_fmu).

Contract: issue 3 (VehicleSuspension interface) and issue 6 item "Swapping a model" (an independent C build that
a non-Python host loads with no preloading). References used below:

* the physics layer's ``QuarterVehicle`` (scipy.linalg.expm, Van Loan's ZOH: the same model, another code);
* an eigendecomposition ZOH, ``Ad = V exp(Lambda h) V^-1``, ``Bd = A^-1 (Ad - I) B`` (no Pade approximant at all);
* mpmath's 50-digit ``expm`` for the matrix exponential itself.
"""

from __future__ import annotations

import ctypes
import math
import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave
from fmpy.validation import validate_fmu

from cargo_cosim.cargo import c_vehicle as c_fmu
from cargo_cosim.errors import FmuBuildError
from cargo_cosim.physics.suspension import QuarterVehicle, QuarterVehicleParams

# Every test here needs the C vehicle built by cc (~5 s from a fresh cache) or its Python twin: the full suite's.
pytestmark = pytest.mark.slow

H_S = 1e-3  # communication step of most tests (the FMU's DefaultExperiment stepSize)
PARAMS = {"m_tire": 30.0, "k_tire": 400e3, "c_tire": 0.0, "m_platform": 4000.0, "k_suspension": 265e3,
          "c_suspension": 4.2e3, "k_ground": 0.0, "c_ground": 0.0}  # issue 3 / paper Table 3
LITERAL = {"c_tire": 50.0, "k_ground": 8e4, "c_ground": 1.2e3}  # paper's literal Eq. 13 (k3, c3 of Table 3)
INPUTS = ("z_road", "dz_road", "F_cargo")
OUTPUTS = ("z_tire", "z_platform", "v_platform", "a_platform")
PARAMS_FIELD = {
    "m_tire": "m_tire_kg", "k_tire": "k_tire_N_per_m", "c_tire": "c_tire_Ns_per_m", "m_platform": "m_platform_kg",
    "k_suspension": "k_suspension_N_per_m", "c_suspension": "c_suspension_Ns_per_m",
    "k_ground": "k_ground_N_per_m", "c_ground": "c_ground_Ns_per_m",
}


def quarter_vehicle(params: dict) -> QuarterVehicle:
    return QuarterVehicle(QuarterVehicleParams(**{PARAMS_FIELD[k]: v for k, v in params.items()}))


def slave(unzipped: Path, md, instance_name: str) -> FMU2Slave:
    return FMU2Slave(guid=md.guid, unzipDirectory=str(unzipped), modelIdentifier=md.coSimulation.modelIdentifier,
                     instanceName=instance_name)


def signal_inputs(times: np.ndarray) -> np.ndarray:
    """Inputs at the communication points: 1 mm road sine at 1.3 Hz with its exact rate, and a force with a
    0.7 Hz sine on a 300 N offset (non-zero at t = 0, so a_platform's initial value is tested too)."""
    w = 2 * np.pi * 1.3
    return np.column_stack([1e-3 * np.sin(w * times), 1e-3 * w * np.cos(w * times),
                            300.0 + 800.0 * np.sin(2 * np.pi * 0.7 * times)])


def reference_run(params: dict, u: np.ndarray, steps: np.ndarray, method: str) -> np.ndarray:
    """Outputs (len(steps)+1, 4) for inputs u[k] held over step k from rest: x+ = Ad x + Bd u, a_platform from
    the continuous equations at the end state with the held input. ``method``: "physics" (QuarterVehicle, i.e.
    scipy.linalg.expm) or "eigen" (Ad = V exp(Lambda h) V^-1, Bd = A^-1 (Ad - I) B: no Pade approximant)."""
    qv = quarter_vehicle(params)
    a, b, _, _ = qv.state_space()
    lam, vec = np.linalg.eig(a)
    x = np.zeros(4)
    rows = [[0.0, 0.0, 0.0, float((a @ x + b @ u[0])[3])]]
    for k, h in enumerate(steps):
        if method == "physics":
            ad, bd = qv.discrete_matrices(float(h))
        else:
            ad = (vec @ np.diag(np.exp(lam * h)) @ np.linalg.inv(vec)).real
            bd = np.linalg.solve(a, (ad - np.eye(4)) @ b)
        x = ad @ x + bd @ u[k]
        rows.append([x[0], x[2], x[3], float((a @ x + b @ u[k])[3])])
    return np.array(rows)


def fmu_run(unzipped: Path, md, params, u: np.ndarray, steps: np.ndarray) -> np.ndarray:
    """Run one (params: dict) or several (params: list of dicts, stepped interleaved) instances in FMPy."""
    many = isinstance(params, list)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmus = []
    for i, p in enumerate(params if many else [params]):
        fmu = slave(unzipped, md, f"vehicle{i}")
        fmu.instantiate()
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.setReal([vr[n] for n in p], list(p.values()))
        fmu.setReal([vr[n] for n in INPUTS], list(u[0]))
        fmu.exitInitializationMode()
        fmus.append(fmu)
    out_vrs = [vr[n] for n in OUTPUTS]
    results = [[fmu.getReal(out_vrs)] for fmu in fmus]
    times = np.concatenate([[0.0], np.cumsum(steps)])
    for k, h in enumerate(steps):
        for fmu, rows in zip(fmus, results):
            fmu.setReal([vr[n] for n in INPUTS], list(u[k]))
            fmu.doStep(float(times[k]), float(h))
            rows.append(fmu.getReal(out_vrs))
    for fmu in fmus:
        fmu.terminate()
        fmu.freeInstance()
    arrays = [np.array(rows) for rows in results]
    return arrays if many else arrays[0]


def logging_callbacks():
    """FMI callbacks whose logger records (status, message); FMPy's proxy formats the printf-style message."""
    from fmpy.fmi1 import calloc, free
    from fmpy.fmi2 import (
        fmi2CallbackAllocateMemoryTYPE,
        fmi2CallbackFreeMemoryTYPE,
        fmi2CallbackFunctions,
        fmi2CallbackLoggerTYPE,
    )

    messages: list[tuple[int, str]] = []

    def logger(env, instance, status, category, message):
        messages.append((status, message.decode()))

    callbacks = fmi2CallbackFunctions()
    callbacks.logger = fmi2CallbackLoggerTYPE(logger)
    callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
    callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
    try:
        from fmpy.logging import addLoggerProxy

        addLoggerProxy(ctypes.byref(callbacks))
    except Exception:  # noqa: BLE001 - no proxy on this platform: messages arrive unformatted (they contain no '%')
        pass
    return callbacks, messages


class ModelLibrary:
    """quarter_vehicle.c + expm.c compiled alone (no FMI glue), to test the matrix exponential directly."""

    def __init__(self, path: Path) -> None:
        self._lib = ctypes.CDLL(str(path))
        dp = np.ctypeslib.ndpointer(np.float64, flags="C_CONTIGUOUS")
        self._lib.vs_expm.argtypes = [ctypes.c_int, dp, dp]
        self._lib.vs_discretize.argtypes = [dp, ctypes.c_double, dp, dp]

    def expm(self, m: np.ndarray) -> np.ndarray:
        n = m.shape[0]
        out = np.zeros(n * n)
        rc = self._lib.vs_expm(n, np.ascontiguousarray(m, dtype=float), out)
        if rc != 0:
            raise ValueError(f"vs_expm returned status {rc}")
        return out.reshape(n, n)

    def discretize(self, params: dict, h_s: float) -> tuple[np.ndarray, np.ndarray]:
        ad, bd = np.zeros(16), np.zeros(12)
        p = np.array([params[n] for n in PARAMS_FIELD], dtype=float)  # value-reference order 0..7
        assert self._lib.vs_discretize(p, h_s, ad, bd) == 0
        return ad.reshape(4, 4), bd.reshape(4, 3)


def build_model_library(folder: Path) -> ModelLibrary:
    target = folder / "libvsmodel.so"
    src, common = c_fmu.SOURCE_DIR, c_fmu.SOURCE_DIR.parent / "common"  # the physics alone: no FMI glue, no table
    subprocess.run([c_fmu.find_c_compiler(), "-shared", "-fPIC", "-O2", "-std=c99", f"-I{src}", f"-I{common}",
                    str(src / "quarter_vehicle.c"), str(common / "expm.c"), "-o", str(target), "-lm"], check=True)
    return ModelLibrary(target)


@pytest.fixture(scope="module")
def fmu_path(tmp_path_factory: pytest.TempPathFactory) -> Path:
    try:
        c_fmu.find_c_compiler()
    except FmuBuildError as exc:
        pytest.skip(f"no C compiler here: {exc}")
    return c_fmu.build_c_fmu(tmp_path_factory.mktemp("c_fmu"))


@pytest.fixture(scope="module")
def unzipped(fmu_path: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    from fmpy import extract

    return Path(extract(str(fmu_path), str(tmp_path_factory.mktemp("c_fmu_unzipped"))))


@pytest.fixture(scope="module")
def md(fmu_path: Path):
    return read_model_description(str(fmu_path))


# --- packaging -----------------------------------------------------------------------------------------------


def test_validate_fmu_reports_no_problem(fmu_path: Path) -> None:
    assert validate_fmu(str(fmu_path)) == []


def test_interface_matches_the_contract_of_issue_3(md) -> None:
    # (name, causality, variability, unit, start) from issue 3's VehicleSuspension contract
    expected = [
        ("m_tire", "parameter", "fixed", "kg", 30.0),
        ("k_tire", "parameter", "fixed", "N/m", 400e3),
        ("c_tire", "parameter", "fixed", "N.s/m", 0.0),
        ("m_platform", "parameter", "fixed", "kg", 4000.0),
        ("k_suspension", "parameter", "fixed", "N/m", 265e3),
        ("c_suspension", "parameter", "fixed", "N.s/m", 4.2e3),
        ("k_ground", "parameter", "fixed", "N/m", 0.0),
        ("c_ground", "parameter", "fixed", "N.s/m", 0.0),
        ("z_road", "input", "continuous", "m", 0.0),
        ("dz_road", "input", "continuous", "m/s", 0.0),
        ("F_cargo", "input", "continuous", "N", 0.0),
        ("z_tire", "output", "continuous", "m", None),
        ("z_platform", "output", "continuous", "m", None),
        ("v_platform", "output", "continuous", "m/s", None),
        ("a_platform", "output", "continuous", "m/s2", None),
    ]
    got = [
        (v.name, v.causality, v.variability, v.unit, None if v.start is None else float(v.start))
        for v in md.modelVariables
    ]
    assert got == expected
    assert all(len(v.description) > 20 and v.description.endswith(".") for v in md.modelVariables)
    assert [u.variable.name for u in md.outputs] == list(OUTPUTS)
    assert [u.variable.name for u in md.initialUnknowns] == list(OUTPUTS)
    assert (md.modelName, md.coSimulation.modelIdentifier) == ("VehicleSuspension", c_fmu.MODEL_IDENTIFIER)
    assert md.coSimulation.canGetAndSetFMUstate and md.coSimulation.canSerializeFMUstate
    assert (md.defaultExperiment.startTime, md.defaultExperiment.stepSize) == ("0.0", "0.001")
    # SI base-unit exponents (kg, m, s) of every unit used
    exponents = {u.name: (u.baseUnit.kg, u.baseUnit.m, u.baseUnit.s) for u in md.unitDefinitions}
    assert exponents == {
        "kg": (1, 0, 0), "m": (0, 1, 0), "m/s": (0, 1, -1), "m/s2": (0, 1, -2),
        "N": (1, 1, -2), "N/m": (1, 0, -2), "N.s/m": (1, 0, -1),
    }


@pytest.fixture(scope="module")
def python_fmu(tmp_path_factory: pytest.TempPathFactory) -> Path:
    from cargo_cosim.fmi import build

    script = build.model_script_path(build.MODELS_DIR, "VehicleSuspension")
    if not script.is_file():
        pytest.skip(f"the Python VehicleSuspension FMU ({script}) is not in the tree yet")
    return build.build_fmu(script, tmp_path_factory.mktemp("python_fmu"))


def test_interface_equals_the_python_fmu(md, python_fmu: Path) -> None:
    """Issue 6: swapping the component's source must not change its connectors or parameters."""

    def interface(description) -> list:
        return [(v.name, v.valueReference, v.causality, v.variability, v.unit, v.description,
                 *(None if x is None else float(x) for x in (v.start, v.min, v.max, v.nominal)))
                for v in description.modelVariables]

    python_md = read_model_description(str(python_fmu))
    assert interface(md) == interface(python_md)
    assert [u.variable.name for u in md.outputs] == [u.variable.name for u in python_md.outputs]


def test_run_equals_the_python_fmu_run(unzipped: Path, md, python_fmu: Path, tmp_path: Path) -> None:
    from fmpy import extract

    python_dir = Path(extract(str(python_fmu), str(tmp_path / "python")))
    python_md = read_model_description(str(python_fmu))
    times = np.arange(1001) * H_S
    u = signal_inputs(times)
    params = {**PARAMS, **LITERAL}
    got = fmu_run(unzipped, md, params, u, np.full(1000, H_S))
    ref = fmu_run(python_dir, python_md, params, u, np.full(1000, H_S))
    # both are exact ZOH steps of the same model: equal to rounding (1e-10 of each output's range)
    assert np.all(np.abs(got - ref) <= 1e-10 * (ref.max(axis=0) - ref.min(axis=0)))


def test_guid_is_derived_from_the_sources(md, fmu_path: Path, tmp_path: Path) -> None:
    """The GUID is a function of the content: the same tree gives the same GUID, any source change another."""
    same = tmp_path / "c"
    shutil.copytree(c_fmu.SOURCE_DIR.parent, same, ignore=shutil.ignore_patterns("build", "__pycache__"))
    assert read_model_description(str(c_fmu.build_c_fmu(tmp_path / "same", c_root=same))).guid == md.guid
    with open(same / "VehicleSuspension" / "model.c", "a", encoding="utf-8") as f:
        f.write("/* any change */\n")
    changed = read_model_description(str(c_fmu.build_c_fmu(tmp_path / "changed", c_root=same)))
    assert changed.guid != md.guid


def test_same_sources_build_a_byte_identical_fmu(fmu_path: Path, tmp_path: Path) -> None:
    again = c_fmu.build_c_fmu(tmp_path)
    assert again.read_bytes() == fmu_path.read_bytes()


def test_missing_compiler_is_a_clear_build_error(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    monkeypatch.setenv("CC", str(tmp_path / "no-such-cc"))
    with pytest.raises(FmuBuildError, match="no C compiler found"):
        c_fmu.build_c_fmu(tmp_path)


def test_binary_needs_only_libc_and_libm_and_exports_only_fmi2(unzipped: Path) -> None:
    library = unzipped / "binaries" / "linux64" / f"{c_fmu.MODEL_IDENTIFIER}.so"
    if shutil.which("readelf") is None or shutil.which("nm") is None:
        pytest.skip("binutils (readelf, nm) not installed")
    dynamic = subprocess.run(["readelf", "-d", str(library)], capture_output=True, text=True, check=True).stdout
    needed = sorted(line.split("[")[1].rstrip("]") for line in dynamic.splitlines() if "(NEEDED)" in line)
    assert needed == ["libc.so.6", "libm.so.6"]  # in particular no libpython: nothing to preload
    symbols = subprocess.run(["nm", "-D", "--defined-only", str(library)], capture_output=True, text=True,
                             check=True).stdout.split()
    exported = {s for s in symbols if s[0].isalpha() and len(s) > 1}
    assert exported and all(s.startswith("fmi2") for s in exported), exported


def test_declared_source_files_compile_into_a_working_binary(unzipped: Path, md, tmp_path: Path) -> None:
    """<SourceFiles> promises a host on another platform can build the FMU from sources/ and the FMI headers."""
    files = md.buildConfigurations[0].sourceFileSets[0].sourceFiles
    assert sorted(files) == sorted(p.name for p in (unzipped / "sources").glob("*.c"))
    assert {"fmi2.c", "cosim.c", "model.c"} <= set(files)
    library = tmp_path / f"{c_fmu.MODEL_IDENTIFIER}.so"
    # sources/ holds the FMI headers too: nothing else is needed to compile it
    subprocess.run([c_fmu.find_c_compiler(), "-shared", "-fPIC", "-O2", "-I.",
                    *files, "-o", str(library), "-lm"], cwd=unzipped / "sources", check=True)
    rebuilt = tmp_path / "fmu"
    shutil.copytree(unzipped, rebuilt)
    shutil.copy2(library, rebuilt / "binaries" / "linux64" / library.name)
    times = np.arange(201) * H_S
    u = signal_inputs(times)
    assert np.array_equal(fmu_run(rebuilt, md, PARAMS, u, np.full(200, H_S)),
                          fmu_run(unzipped, md, PARAMS, u, np.full(200, H_S)))


# --- the matrix exponential ------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def model_lib(tmp_path_factory: pytest.TempPathFactory, fmu_path: Path) -> ctypes.CDLL:
    return build_model_library(tmp_path_factory.mktemp("model_lib"))


def _column_errors(x: np.ndarray, ref: np.ndarray) -> float:
    return max(np.linalg.norm(x[:, j] - ref[:, j]) / np.linalg.norm(ref[:, j])
               for j in range(ref.shape[1]) if np.linalg.norm(ref[:, j]) > 0)


@pytest.mark.parametrize("overrides", [{}, LITERAL], ids=["table3", "literal_eq13"])
@pytest.mark.parametrize("h_s", [1e-5, 1e-4, 1e-3, 1e-2, 1e-1, 1.0])
def test_discrete_matrices_equal_scipy_expm(model_lib, overrides: dict, h_s: float) -> None:
    params = {**PARAMS, **overrides}
    ad, bd = model_lib.discretize(params, h_s)
    ad_ref, bd_ref = quarter_vehicle(params).discrete_matrices(h_s)
    # issue 6 asks ~1e-12 relative to scipy.linalg.expm; measured <= 6e-14 (h = 1 s), <= 3e-15 for h <= 0.1 s
    assert _column_errors(ad, ad_ref) < 1e-12
    assert _column_errors(bd, bd_ref) < 1e-12


@pytest.mark.parametrize("h_s", [1e-4, 1e-3, 1e-2, 1e-1])
def test_discrete_matrices_equal_50_digit_expm(model_lib, h_s: float) -> None:
    mpmath = pytest.importorskip("mpmath")
    mpmath.mp.dps = 50
    ad, bd = model_lib.discretize(PARAMS, h_s)
    a, b, _, _ = QuarterVehicle().state_space()
    m = np.zeros((7, 7))
    m[:4, :4], m[:4, 4:] = a * h_s, b * h_s
    exact = np.array(mpmath.expm(mpmath.matrix(m.tolist())).tolist(), dtype=float)
    # backward-stable Pade-13 on the balanced matrix: measured <= 3e-15; 1e-14 leaves a 3x margin
    assert _column_errors(ad, exact[:4, :4]) < 1e-14
    assert _column_errors(bd, exact[:4, 4:]) < 1e-14


def test_expm_of_random_matrices_equals_50_digit_expm(model_lib) -> None:
    mpmath = pytest.importorskip("mpmath")
    mpmath.mp.dps = 50
    rng = np.random.default_rng(20261213)
    worst = 0.0
    for n in (1, 2, 3, 5, 7, 8):
        for norm in (1e-3, 0.5, 5.0, 20.0):
            m = rng.standard_normal((n, n))
            m *= norm / np.linalg.norm(m, 1)
            exact = np.array(mpmath.expm(mpmath.matrix(m.tolist())).tolist(), dtype=float)
            worst = max(worst, np.linalg.norm(model_lib.expm(m) - exact, 1) / np.linalg.norm(exact, 1))
    # measured 1.3e-14 worst (||M||_1 = 20, where scipy.linalg.expm itself is off by up to 1e-12)
    assert worst < 1e-13
    assert np.array_equal(model_lib.expm(np.zeros((7, 7))), np.eye(7))
    with pytest.raises(ValueError, match="status -1"):
        model_lib.expm(np.full((3, 3), np.nan))


# --- behaviour in a host ----------------------------------------------------------------------------------------


@pytest.mark.parametrize("overrides", [{}, LITERAL], ids=["table3", "literal_eq13"])
def test_run_equals_physics_layer_and_eigen_reference(unzipped: Path, md, overrides: dict) -> None:
    params = {**PARAMS, **overrides}
    times = np.arange(2001) * H_S
    u = signal_inputs(times)
    got = fmu_run(unzipped, md, params, u, np.full(2000, H_S))
    for method in ("physics", "eigen"):
        ref = reference_run(params, u, np.full(2000, H_S), method=method)
        span = ref.max(axis=0) - ref.min(axis=0)
        # both are exact ZOH steps; matrices agree to 1e-15 (physics, expm) or cond(V) * eps ~ 5e-14 (eigen);
        # a stable system keeps the sum of 2000 per-step roundings below ~1e-11 of the range: 1e-10 is safe
        assert np.all(np.abs(got - ref) <= 1e-10 * span), (method, np.max(np.abs(got - ref) / span, axis=0))


def test_variable_step_sizes_use_the_right_matrices(unzipped: Path, md) -> None:
    # 12 different step sizes in random order: more than the 8 cached, so the cache evicts and recomputes
    rng = np.random.default_rng(7)
    steps = rng.choice([2.5e-4, 5e-4, 1e-3, 1.5e-3, 2e-3, 3e-3, 4e-3, 5e-3, 6e-3, 7.5e-3, 8e-3, 1e-2], size=300)
    times = np.concatenate([[0.0], np.cumsum(steps)])
    u = signal_inputs(times)
    got = fmu_run(unzipped, md, PARAMS, u, steps)
    ref = reference_run(PARAMS, u, steps, method="physics")
    assert np.all(np.abs(got - ref) <= 1e-10 * (ref.max(axis=0) - ref.min(axis=0)))


def test_state_round_trip_and_serialization(unzipped: Path, md) -> None:
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu = slave(unzipped, md, "vehicle")
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    times = np.arange(301) * H_S
    u = signal_inputs(times)
    out_vrs = [vr[n] for n in OUTPUTS]
    in_vrs = [vr["z_road"], vr["dz_road"], vr["F_cargo"]]

    def steps(k0: int, k1: int) -> np.ndarray:
        rows = []
        for k in range(k0, k1):
            fmu.setReal(in_vrs, list(u[k]))
            fmu.doStep(times[k], H_S)
            rows.append(fmu.getReal(out_vrs))
        return np.array(rows)

    steps(0, 100)
    state = fmu.getFMUstate()
    first = steps(100, 300)
    fmu.setFMUstate(state)
    second = steps(100, 300)
    blob = fmu.serializeFMUstate(state)
    fmu.freeFMUstate(state)
    restored = fmu.deSerializeFMUstate(blob)
    fmu.setFMUstate(restored)
    third = steps(100, 300)
    fmu.freeFMUstate(restored)
    fmu.terminate()
    fmu.freeInstance()
    assert np.array_equal(first, second) and np.array_equal(first, third)  # bit-identical: same arithmetic
    assert np.ptp(first[:, 1]) > 1e-5  # the platform did move over these steps


def test_a_platform_has_direct_feedthrough_of_f_cargo(unzipped: Path, md) -> None:
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu = slave(unzipped, md, "vehicle")
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    fmu.setReal([vr["z_road"], vr["F_cargo"]], [1e-3, 500.0])
    fmu.doStep(0.0, H_S)
    a_held = fmu.getReal([vr["a_platform"]])[0]
    fmu.setReal([vr["F_cargo"]], [-1500.0])
    # m2 a2 = ... + F_cargo: a jump of dF / m2 = -2000 N / 4000 kg; the declared dependencies are the pythonfmu
    # FMU's (the contract), which include F_cargo
    assert fmu.getReal([vr["a_platform"]])[0] - a_held == pytest.approx(-0.5, rel=1e-12)
    assert "F_cargo" in [d.name for d in md.outputs[3].dependencies]
    fmu.terminate()
    fmu.freeInstance()


def test_two_instances_in_one_process_are_independent(unzipped: Path, md) -> None:
    times = np.arange(1001) * H_S
    u = signal_inputs(times)
    heavy = {**PARAMS, "m_platform": 6000.0}
    both = fmu_run(unzipped, md, [PARAMS, heavy], u, np.full(1000, H_S))  # interleaved steps
    for params, got in zip([PARAMS, heavy], both):
        ref = reference_run(params, u, np.full(1000, H_S), method="physics")
        assert np.all(np.abs(got - ref) <= 1e-10 * (ref.max(axis=0) - ref.min(axis=0)))
    assert not np.allclose(both[0], both[1])


# --- bad input ------------------------------------------------------------------------------------------------

POSITIVE = ("m_tire", "k_tire", "m_platform", "k_suspension")  # min = 1e-3; the others min = 0
BAD = [(name, value) for name in PARAMS for value in (-1.0, 1e11, math.nan, math.inf)] + [
    (name, 0.0) for name in POSITIVE
]


@pytest.mark.parametrize(("name", "value"), BAD, ids=[f"{n}={v}" for n, v in BAD])
def test_bad_parameter_is_an_error_naming_it_and_the_host_survives(unzipped: Path, md, name: str,
                                                                   value: float) -> None:
    vr = {v.name: v.valueReference for v in md.modelVariables}
    callbacks, messages = logging_callbacks()
    fmu = slave(unzipped, md, "vehicle")
    fmu.instantiate(callbacks=callbacks)
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.setReal([vr[name]], [value])  # also checks that the XML's value reference is this parameter in C
    with pytest.raises(FMICallException) as info:
        fmu.exitInitializationMode()
    assert info.value.status == 3  # fmi2Error
    variable = next(v for v in md.modelVariables if v.name == name)
    allowed = f"in [{float(variable.min)!r}, {float(variable.max)!r}]" if math.isfinite(value) else "finite"
    # the wording of cargo_cosim.physics.errors.ParameterError, as the pythonfmu FMU logs it
    expected = f"vehicle: initialization failed: {name} = {value!r} {variable.unit} is not allowed: must be {allowed}"
    assert expected in [m for status, m in messages if status == 3], messages
    # the host goes on: reset, run with good parameters
    fmu.reset()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    fmu.setReal([vr["F_cargo"]], [1000.0])
    fmu.doStep(0.0, H_S)
    assert fmu.getReal([vr["v_platform"]])[0] > 0.0
    fmu.terminate()
    fmu.freeInstance()


@pytest.mark.parametrize("name", ["z_road", "dz_road", "F_cargo"])
@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf])
def test_non_finite_input_makes_do_step_an_error(unzipped: Path, md, name: str, value: float) -> None:
    vr = {v.name: v.valueReference for v in md.modelVariables}
    callbacks, messages = logging_callbacks()
    fmu = slave(unzipped, md, "vehicle")
    fmu.instantiate(callbacks=callbacks)
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    fmu.setReal([vr["F_cargo"]], [1000.0])
    fmu.doStep(0.0, H_S)
    before = fmu.getReal([vr[n] for n in OUTPUTS])
    state = fmu.getFMUstate()
    fmu.setReal([vr[name]], [value])
    with pytest.raises(FMICallException) as info:
        fmu.doStep(H_S, H_S)
    assert info.value.status == 3
    expected = f"vehicle: input {name} = {value!r} at t = {H_S!r} s is not allowed: must be finite"
    assert expected in [m for s, m in messages if s == 3], messages
    # the state did not advance (a_platform follows its input F_cargo by feedthrough, like the Python FMU)
    assert fmu.getReal([vr[n] for n in OUTPUTS[:3]]) == before[:3]
    with pytest.raises(FMICallException):  # in the error state, no further step ...
        fmu.doStep(H_S, H_S)
    fmu.setFMUstate(state)  # ... until the master rolls back
    fmu.freeFMUstate(state)
    fmu.doStep(H_S, H_S)
    assert np.isfinite(fmu.getReal([vr[n] for n in OUTPUTS])).all()
    fmu.terminate()
    fmu.freeInstance()


def test_misuse_is_refused_with_a_message(unzipped: Path, md) -> None:
    vr = {v.name: v.valueReference for v in md.modelVariables}
    callbacks, messages = logging_callbacks()
    fmu = slave(unzipped, md, "vehicle")
    fmu.instantiate(callbacks=callbacks)
    with pytest.raises(FMICallException):
        fmu.doStep(0.0, H_S)  # before initialization
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    with pytest.raises(FMICallException):
        fmu.setReal([vr["m_tire"]], [40.0])  # fixed parameter after initialization
    with pytest.raises(FMICallException):
        fmu.setReal([vr["z_tire"]], [1.0])  # an output
    with pytest.raises(FMICallException):
        fmu.getReal([99])
    with pytest.raises(FMICallException):
        fmu.doStep(0.0, 0.0)  # zero step size (the FMU is in the error state afterwards)
    text = "\n".join(m for s, m in messages if s == 3)
    for expected in ("fmi2DoStep is not allowed in the state 'instantiated'", "m_tire is a fixed parameter",
                     "z_tire is an output", "unknown value reference 99",
                     "vehicle: communication step size = 0.0 s is not allowed: must be > 0 and finite"):
        assert expected in text
    fmu.freeInstance()


# --- third-party hosts -------------------------------------------------------------------------------------------


def test_libcosim_loads_and_steps_two_instances(fmu_path: Path, md) -> None:
    libcosimpy = pytest.importorskip("libcosimpy.CosimExecution")
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    vr = {v.name: v.valueReference for v in md.modelVariables}
    execution = libcosimpy.CosimExecution.from_step_size(step_size=int(H_S * 1e9))  # libcosim time is in ns
    first = execution.add_local_slave(CosimLocalSlave(fmu_path=str(fmu_path), instance_name="vehicle"))
    second = execution.add_local_slave(CosimLocalSlave(fmu_path=str(fmu_path), instance_name="vehicle2"))
    execution.real_initial_value(first, vr["F_cargo"], 1.0e4)
    execution.real_initial_value(second, vr["z_road"], 0.01)
    execution.real_initial_value(second, vr["m_platform"], 6000.0)
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer)
    out_vrs = [vr[n] for n in OUTPUTS]
    for n_steps in (100, 400):
        assert execution.simulate_until(target_time=int(round(n_steps * H_S * 1e9)))
        for index, params, u in ((first, PARAMS, [0.0, 0.0, 1.0e4]),
                                 (second, {**PARAMS, "m_platform": 6000.0}, [0.01, 0.0, 0.0])):
            ref = reference_run(params, np.tile(u, (n_steps + 1, 1)), np.full(n_steps, H_S), method="physics")
            got = np.array(observer.last_real_values(index, out_vrs))
            # same exact ZOH as the reference: agreement to rounding (1e-10 of each value's range)
            assert np.all(np.abs(got - ref[-1]) <= 1e-10 * (ref.max(axis=0) - ref.min(axis=0))), (index, got)


def test_native_ecos_runs_it_with_no_libpython_preload(fmu_path: Path, tmp_path: Path, ecos_executable) -> None:
    ecos = ecos_executable
    scenario = tmp_path / "step.xml"
    # a step on F_cargo and z_road at t = 0; large values because ecos writes its CSV with 6 decimals
    scenario.write_text(
        '<?xml version="1.0" encoding="UTF-8"?>\n'
        '<ecos:Scenario xmlns:ecos="http://github.com/Ecos-platform/libecos/resources/schema/ScenarioConfig">\n'
        '  <ecos:action t="0">\n'
        '    <ecos:variable id="instance::F_cargo"><ecos:real value="1000000"/></ecos:variable>\n'
        '    <ecos:variable id="instance::z_road"><ecos:real value="1"/></ecos:variable>\n'
        "  </ecos:action>\n"
        "</ecos:Scenario>\n",
        encoding="utf-8",
    )
    env = {"PATH": os.environ.get("PATH", "/usr/bin:/bin"), "HOME": str(tmp_path)}  # no LD_PRELOAD, no PYTHON*
    command = [str(ecos), "simulate", "--path", str(fmu_path), "--stopTime", "0.5", "--stepSize", str(H_S),
               "--scenarioConfig", str(scenario), "--noParallel", "-l", "warn"]
    result = subprocess.run(command, cwd=tmp_path, env=env, capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stdout + result.stderr
    table = np.genfromtxt(tmp_path / f"{c_fmu.MODEL_IDENTIFIER}.csv", delimiter=",", names=True, deletechars="")
    columns = {name.strip(): name for name in table.dtype.names}
    times = table[columns["time"]]
    n = len(times) - 1
    assert n >= 499 and np.allclose(times, np.arange(n + 1) * H_S, atol=1e-12)
    ref = reference_run(PARAMS, np.tile([1.0, 0.0, 1.0e6], (n + 1, 1)), np.full(n, H_S), method="physics")
    for j, name in enumerate(OUTPUTS):
        got = table[columns[f"instance::{name}[REAL]"]][1:]  # row 0 is before the scenario's t = 0 action
        # CSV with 6 decimals: rounding 5e-7; the model itself agrees to ~1e-10 of the range
        assert np.max(np.abs(got - ref[1:, j])) < 1e-6, name
