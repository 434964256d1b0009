"""Issue 12: the native C FMUs (models/common + models/<Model>, built by cargo_cosim.fmi.native).

Held to the pythonfmu FMU of the same model: the same contract (generated from it, checked here against the
pythonfmu FMU's modelDescription for FMI 2.0 and FMI 3.0), the same numbers on the same inputs, the same
refusals on the same bad calls; plus packaging (validate_fmu, platforms, reproducible, no Python inside).
"""

from __future__ import annotations

import ctypes
import math
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.validation import validate_fmu

from cargo_cosim.fmi.native.build import FMI_VERSIONS, NATIVE_MODELS, build_native_fmu, find_compiler, model_identifier
from cargo_cosim.verification.native_alone import CASES, H_S, Unpacked, run

NATIVE = [(m, v) for m in NATIVE_MODELS for v in FMI_VERSIONS]
IDS = [f"{m}-fmi{v[0]}" for m, v in NATIVE]
_FMI3_TO_FMI2 = {"Float64": "Real", "Int32": "Integer", "Boolean": "Boolean"}
PLATFORMS = {"2.0": ("linux64", "win64"), "3.0": ("x86_64-linux", "x86_64-windows")}


def native_path(built_native_fmus, model: str, version: str) -> Path:
    return built_native_fmus[model_identifier(model, version)]


def interface(md) -> list:
    """(name, vr, type, causality, variability, unit, description, start, min, max, nominal) per variable."""
    def number(x):
        return None if x is None else float(x == "true") if x in ("true", "false") else float(x)

    rows = []
    for v in md.modelVariables:
        if v.causality == "independent":
            continue
        rows.append((v.name, v.valueReference, _FMI3_TO_FMI2.get(v.type, v.type), v.causality, v.variability,
                     v.unit, v.description, *(number(x) for x in (v.start, v.min, v.max, v.nominal))))
    return rows


def structure(unknowns) -> list:
    return [(u.variable.name, None if u.dependencies is None else [d.name for d in u.dependencies])
            for u in unknowns]


@pytest.mark.parametrize(("model", "version"), NATIVE, ids=IDS)
def test_validate_fmu_reports_no_problem(built_native_fmus, model: str, version: str) -> None:
    assert validate_fmu(str(native_path(built_native_fmus, model, version))) == []


@pytest.mark.parametrize(("model", "version"), NATIVE, ids=IDS)
def test_contract_equals_the_pythonfmu_fmu(built_fmus, built_native_fmus, model: str, version: str) -> None:
    native = read_model_description(str(native_path(built_native_fmus, model, version)))
    python = read_model_description(str(built_fmus[model]))
    assert native.fmiVersion == version and native.modelName == python.modelName
    assert interface(native) == interface(python)
    assert structure(native.outputs) == structure(python.outputs)
    assert structure(native.initialUnknowns) == structure(python.initialUnknowns)
    units = lambda md: {u.name: (u.baseUnit.kg, u.baseUnit.m, u.baseUnit.s) for u in md.unitDefinitions}  # noqa: E731
    assert {k: v for k, v in units(native).items() if k in units(python)} == units(python)
    assert (native.defaultExperiment.startTime, native.defaultExperiment.stopTime,
            native.defaultExperiment.stepSize) == (python.defaultExperiment.startTime,
                                                   python.defaultExperiment.stopTime,
                                                   python.defaultExperiment.stepSize)
    assert native.coSimulation.modelIdentifier == model_identifier(model, version)


@pytest.mark.parametrize(("model", "version"), NATIVE, ids=IDS)
def test_binaries_for_linux_and_windows_and_no_python_inside(built_native_fmus, tmp_path: Path, model: str,
                                                             version: str) -> None:
    import zipfile

    path = native_path(built_native_fmus, model, version)
    identifier = model_identifier(model, version)
    with zipfile.ZipFile(path) as archive:
        names = set(archive.namelist())
        archive.extractall(tmp_path)
    linux, windows = PLATFORMS[version]
    assert f"binaries/{linux}/{identifier}.so" in names
    assert "sources/model.c" in names and "sources/cosim.c" in names
    if version == "3.0":
        assert "sources/buildDescription.xml" in names
    if shutil.which("nm") is None:
        pytest.skip("binutils (nm) not installed")
    library = tmp_path / "binaries" / linux / f"{identifier}.so"
    undefined = subprocess.run(["nm", "-D", "--undefined-only", str(library)],
                               capture_output=True, text=True, check=True).stdout.split()
    assert not [s for s in undefined if s.startswith("Py")], undefined
    if find_compiler("windows") is None:
        pytest.skip("no MinGW-w64 here (apt-get install gcc-mingw-w64-x86-64): the win64 binary was not built")
    dll = tmp_path / "binaries" / windows / f"{identifier}.dll"
    assert dll.is_file()
    objdump = shutil.which("x86_64-w64-mingw32-objdump") or shutil.which("objdump")
    dump = subprocess.run([objdump, "-p", str(dll)], capture_output=True, text=True, check=True).stdout
    imported = sorted(line.split(":")[1].strip() for line in dump.splitlines() if "DLL Name:" in line)
    assert imported == ["KERNEL32.dll", "msvcrt.dll"]  # no pythonXY.dll, no libgcc DLL to ship
    prefix = "fmi2" if version == "2.0" else "fmi3"
    assert f"{prefix}DoStep" in dump and "Py" not in " ".join(imported)


@pytest.mark.parametrize("version", FMI_VERSIONS)
def test_same_sources_build_a_byte_identical_fmu(built_native_fmus, tmp_path: Path, version: str) -> None:
    model = NATIVE_MODELS[0]
    again, _ = build_native_fmu(model, version, tmp_path)
    assert again.read_bytes() == native_path(built_native_fmus, model, version).read_bytes()


@pytest.mark.slow
def test_without_mingw_one_line_says_so_and_linux_is_still_built(tmp_path: Path) -> None:
    import zipfile

    from cargo_cosim.fmi.native.build import build_native_fmus

    result = build_native_fmus(tmp_path, versions=("2.0",), compilers={"linux": find_compiler("linux"),
                                                                        "windows": None})
    assert len(result.notes) == 1 and "gcc-mingw-w64-x86-64" in result.notes[0] and "\n" not in result.notes[0]
    names = zipfile.ZipFile(result.fmus[model_identifier(NATIVE_MODELS[0], "2.0")]).namelist()
    assert any(n.startswith("binaries/linux64/") for n in names)
    assert not any(n.startswith("binaries/win64/") for n in names)


def test_token_comes_from_the_content_and_differs_between_versions(built_native_fmus) -> None:
    model = NATIVE_MODELS[0]
    two = read_model_description(str(native_path(built_native_fmus, model, "2.0")))
    three = read_model_description(str(native_path(built_native_fmus, model, "3.0")))
    assert two.guid != three.guid and two.guid.startswith("{") and three.guid.startswith("{")


# --- the same numbers ------------------------------------------------------------------------------------------

AGREEMENT = CASES
AGREEMENT_CASES = [(case, version) for case in AGREEMENT if case[1] in NATIVE_MODELS for version in FMI_VERSIONS]


_REFERENCES: dict = {}


def _python_reference(fmu: Path, case) -> np.ndarray:
    """The pythonfmu FMU's rows of ``case``, run once per worker for both FMI versions of the native FMU."""
    key = (str(fmu), case[0])
    if key not in _REFERENCES:
        python = Unpacked(fmu)
        try:
            _REFERENCES[key] = run(python, case[2], case[3], case[4], H_S, case[5])
        finally:
            python.close()
    return _REFERENCES[key]


@pytest.mark.parametrize(("case", "version"), AGREEMENT_CASES,
                         ids=[f"{c[0]}-fmi{v[0]}" for c, v in AGREEMENT_CASES])
def test_native_equals_the_pythonfmu_fmu_to_round_off(built_fmus, built_native_fmus, case, version: str) -> None:
    _, model, parameters, inputs, outputs, n = case
    native = Unpacked(native_path(built_native_fmus, model, version))
    try:
        got = run(native, parameters, inputs, outputs, H_S, n)
    finally:
        native.close()
    ref = _python_reference(built_fmus[model], case)
    span = ref.max(axis=0) - ref.min(axis=0)
    assert np.any(span > 0)  # the case exercises the model
    if "slack" in case[0]:  # the ropes really go slack and come back, and overload, in this case
        slack, overload = ref[:, outputs.index("slack")], ref[:, outputs.index("overload")]
        assert 0 < slack.sum() < len(slack) and overload.any()
    if "sliding" in case[0] or "grid" in case[0]:  # the 6-DOF cargo really slides past the friction onset
        sliding, slip = ref[:, outputs.index("sliding")], ref[:, outputs.index("slip_path")]
        assert 0 < sliding.sum() < len(sliding) and slip[-1] > 1e-3
    # issue 12: the same algorithm, so agreement to round-off: <= 1e-12 of each output's range (an output that
    # does not move at all must be equal)
    assert np.all(np.abs(got - ref) <= 1e-12 * span), np.max(np.abs(got - ref) / np.where(span > 0, span, 1), axis=0)


CALCULATED = {"CargoSecuring": ("pretension", "strength", "required_tension", "k_ropes_vertical"),
              "CargoSecuring6DOF": ("pretension", "strength", "required_tension", "k_ropes_vertical",
                                    "a_sliding_longitudinal", "a_sliding_lateral", "a_tipping_lateral")}


@pytest.mark.parametrize(("model", "version"), [(m, v) for m, v in NATIVE if m in CALCULATED],
                         ids=[f"{m}-fmi{v[0]}" for m, v in NATIVE if m in CALCULATED])
@pytest.mark.parametrize("parameters", [{}, {"cargo_height": 0.8, "gap_x": 0.1, "mu": 0.5, "f_mu": 0.75}],
                         ids=["defaults", "other-geometry"])
def test_calculated_parameters_equal_the_pythonfmu_fmu(built_fmus, built_native_fmus, model: str, version: str,
                                                       parameters: dict) -> None:
    native = Unpacked(native_path(built_native_fmus, model, version))
    python = Unpacked(built_fmus[model])
    try:
        values = []
        for unpacked in (native, python):
            driver = unpacked.instance("calculated").start(parameters)
            values.append(driver.get(CALCULATED[model]))
            driver.close()
    finally:
        native.close()
        python.close()
    # numpy's arcsin/einsum against libm's asin and a loop: equal to a few ulps
    np.testing.assert_allclose(values[0], values[1], rtol=1e-13, atol=0.0)


# --- the same refusals -----------------------------------------------------------------------------------------

BAD_CALLS = {
    # id: (model, what to do, words the error message must contain)
    "parameter-below-min": ("VehicleSuspension", ("parameter", "m_tire", -1.0),
                            ("m_tire = -1.0 kg", "[0.001, 100000.0]")),
    "parameter-above-max": ("VehicleSuspension", ("parameter", "k_tire", 1e11), ("k_tire = 100000000000.0 N/m",)),
    "parameter-nan": ("VehicleSuspension", ("parameter", "c_suspension", math.nan), ("c_suspension = nan", "finite")),
    "input-nan": ("VehicleSuspension", ("input", "F_cargo", math.nan), ("input F_cargo = nan at t = 0.001 s",)),
    "input-inf": ("VehicleSuspension", ("input", "z_road", math.inf), ("input z_road = inf", "finite")),
    "input-minus-inf": ("VehicleSuspension", ("input", "dz_road", -math.inf), ("input dz_road = -inf",)),
    "step-before-initialization": ("VehicleSuspension", ("early_step", None, None), ("oStep",)),
    "zero-step-size": ("VehicleSuspension", ("step_size", None, 0.0), ("step size = 0.0 s", "> 0")),
    "integer-parameter-above-max": ("DrivingManoeuvre", ("parameter", "manoeuvre", 7), ("manoeuvre = 7", "[0, 4]")),
    "cornering-without-acceleration": ("DrivingManoeuvre", ("parameters", {"manoeuvre": 2, "lateral_acceleration": 0.0},
                                       None), ("lateral_acceleration = 0.0 m/s^2", "nonzero for CORNERING")),
    "lane-offset-against-acceleration": ("DrivingManoeuvre", ("parameters", {"manoeuvre": 3, "lane_offset": -3.5},
                                         None), ("lane_offset = -3.5 m", "with the sign of the lateral acceleration")),
    "manoeuvre-negative-start-time": ("DrivingManoeuvre", ("start_time", None, -1.0), ("startTime = -1.0 s",)),
    "cargo-stiffness-model-out-of-range": ("CargoSecuring", ("parameter", "stiffness_model", 2),
                                           ("stiffness_model = 2", "[0, 1]")),
    "cargo-rope-modulus-below-min": ("CargoSecuring", ("parameter", "E_rope", 10.0), ("E_rope = 10.0 Pa",)),
    "cargo-input-nan": ("CargoSecuring", ("input", "v_platform", math.nan), ("input v_platform = nan",)),
    "cargo6dof-contact-points-above-max": ("CargoSecuring6DOF", ("parameter", "contact_points_x", 51),
                                           ("contact_points_x = 51", "[2, 50]")),
    "cargo6dof-stick-stiffness-below-min": ("CargoSecuring6DOF", ("parameter", "stick_stiffness", 0.5),
                                            ("stick_stiffness = 0.5 N/m",)),
    "cargo6dof-vertical-ropes-without-friction": ("CargoSecuring6DOF", ("parameters", {"gap_x": 0.0, "gap_y": 0.0,
                                                                                       "mu": 0.0}, None),
                                                  ("gamma_1 (from the geometry)", "< pi/2 when mu = 0")),
    "cargo6dof-input-nan": ("CargoSecuring6DOF", ("input", "a_longitudinal", math.nan),
                            ("input a_longitudinal = nan",)),
    "road-empty-band": ("RoadProfile", ("parameters", {"profile": 1, "n_min": 3.0, "n_max": 2.0}, None),
                        ("n_min = 3.0 1/m", "< n_max = 2.0")),
    "road-class-out-of-range": ("RoadProfile", ("parameter", "road_class", 9), ("road_class = 9", "[1, 8]")),
    "road-negative-start-time": ("RoadProfile", ("start_time", None, -1.0), ("startTime = -1.0 s",)),
}
IMPLEMENTATIONS = ["pythonfmu", "fmi2", "fmi3"]


def implementation_path(built_fmus, built_native_fmus, model: str, implementation: str) -> Path:
    if implementation == "pythonfmu":
        return built_fmus[model]
    return native_path(built_native_fmus, model, "2.0" if implementation == "fmi2" else "3.0")


@pytest.mark.parametrize("implementation", IMPLEMENTATIONS)
@pytest.mark.parametrize("case", list(BAD_CALLS))
def test_bad_call_is_an_error_naming_variable_and_value(built_fmus, built_native_fmus, case: str,
                                                        implementation: str) -> None:
    model, (kind, name, value), words = BAD_CALLS[case]
    if model not in NATIVE_MODELS:
        pytest.skip(f"{model} has no native implementation yet")
    unpacked = Unpacked(implementation_path(built_fmus, built_native_fmus, model, implementation))
    driver = unpacked.instance("bad")
    try:
        driver.instantiate()
        with pytest.raises(FMICallException) as info:
            if kind == "early_step":
                driver.step(0.0, H_S)
            driver.enter_initialization(value if kind == "start_time" else 0.0)
            if kind == "parameter":
                driver.set(**{name: value})
            if kind == "parameters":
                driver.set(**name)
            driver.exit_initialization()
            if kind == "input":
                driver.step(0.0, H_S)
                driver.set(**{name: value})
                driver.step(H_S, H_S)
            if kind == "step_size":
                driver.step(0.0, value)
        assert info.value.status == 3  # fmi2Error / fmi3Error, not fatal
        text = driver.error_text()
        assert all(word in text for word in words), text
    finally:
        driver.slave.freeInstance()
        unpacked.close()


_FMA_CHECK = r"""
#include "cargo6dof.c"
#include <stdio.h>
static uint64_t st = 88172645463325252ull;
static uint64_t xr(void) { st ^= st << 13; st ^= st >> 7; st ^= st << 17; return st; }
static double rnd(void) {
    double m = (double)(xr() >> 11) / 9007199254740992.0;
    return ldexp(m + 0.5, (int)(xr() % 80) - 40) * ((xr() & 1) ? -1.0 : 1.0);
}
int main(void) {
    long bad = 0;
    for (long i = 0; i < 1000000; ++i) {
        double a = rnd(), b = rnd(), c;
        switch (i % 4) {  /* random, exact cancellation, near cancellation, a tiny addend */
        case 0: c = rnd(); break;
        case 1: c = -(a * b); break;
        case 2: c = -(a * b) * (1 + ldexp(1, -50)); break;
        default: c = ldexp(rnd(), -60) * a * b + a * b;
        }
        bad += c6_fma_exported(a, b, c) != fma(a, b, c);
    }
    printf("%ld\n", bad);
    return 0;
}
"""


@pytest.mark.slow
def test_6dof_fused_multiply_add_is_correctly_rounded(tmp_path: Path) -> None:
    """The 6-DOF model's own fma (MinGW-w64's libm fma rounds twice) equals glibc's correctly rounded fma on
    10^6 random and cancelling cases."""
    compiler = find_compiler("linux")
    if compiler is None:
        pytest.skip("no C compiler (cc/gcc or $CC)")
    source = tmp_path / "fma_check.c"
    source.write_text(_FMA_CHECK)
    folder = Path(__file__).resolve().parents[2] / "models" / "CargoSecuring6DOF"
    subprocess.run([compiler, "-O2", "-std=c99", f"-I{folder}", str(source), "-o", str(tmp_path / "fma_check"),
                    "-lm"], check=True, capture_output=True)
    out = subprocess.run([str(tmp_path / "fma_check")], check=True, capture_output=True, text=True).stdout
    assert out.split() == ["0"]


@pytest.mark.parametrize("version", FMI_VERSIONS)
def test_6dof_fmu_state_holds_the_whole_state(built_native_fmus, version: str) -> None:
    """get/set and serialize/deserialize of the native 6-DOF FMU's state while it slides: the continuation
    from a restored state (same instance, and a fresh one from the serialized bytes) repeats the run exactly."""
    case = next(c for c in CASES if c[0] == "cargo6dof-braking-sliding")
    _, model, parameters, inputs, outputs, _ = case
    unpacked = Unpacked(native_path(built_native_fmus, model, version))
    fmi3 = version == "3.0"
    get_state, set_state = ("getFMUState", "setFMUState") if fmi3 else ("getFMUstate", "setFMUstate")
    serialize, deserialize = (("serializeFMUState", "deserializeFMUState") if fmi3
                              else ("serializeFMUstate", "deSerializeFMUstate"))

    def advance(driver, k0: int, k1: int) -> np.ndarray:
        rows = []
        for k in range(k0, k1):
            driver.set(**inputs(k * H_S))
            driver.step(k * H_S, H_S)
            rows.append(driver.get(outputs))
        return np.array(rows)

    first, second = unpacked.instance("a"), unpacked.instance("b")
    try:
        first.start(parameters)
        advance(first, 0, 200)  # sliding starts near 0.16 s
        state = getattr(first.slave, get_state)()
        data = getattr(first.slave, serialize)(state)
        reference = advance(first, 200, 400)
        assert reference[:, outputs.index("sliding")].any()
        getattr(first.slave, set_state)(state)
        np.testing.assert_array_equal(advance(first, 200, 400), reference)
        second.start(parameters)
        getattr(second.slave, set_state)(getattr(second.slave, deserialize)(data))
        np.testing.assert_array_equal(advance(second, 200, 400), reference)
    finally:
        first.close()
        second.close()
        unpacked.close()


@pytest.mark.parametrize("version", FMI_VERSIONS)
def test_wrong_token_is_refused_with_a_message(built_native_fmus, version: str) -> None:
    unpacked = Unpacked(native_path(built_native_fmus, NATIVE_MODELS[0], version))
    driver = unpacked.instance("bad", token="{00000000-1111-2222-3333-444444444444}")
    try:
        with pytest.raises(Exception, match="nstantiate"):
            driver.instantiate()
        assert "{00000000-1111-2222-3333-444444444444}" in driver.error_text()
        assert "does not match" in driver.error_text()
    finally:
        unpacked.close()


def test_fmi2_null_callbacks_give_null_not_a_crash(built_native_fmus) -> None:
    unpacked = Unpacked(native_path(built_native_fmus, NATIVE_MODELS[0], "2.0"))
    try:
        library = ctypes.CDLL(str(Path(unpacked.unzip_dir) / "binaries" / "linux64" /
                                  f"{model_identifier(NATIVE_MODELS[0], '2.0')}.so"))
        library.fmi2Instantiate.restype = ctypes.c_void_p
        library.fmi2Instantiate.argtypes = [ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_char_p,
                                            ctypes.c_void_p, ctypes.c_int, ctypes.c_int]
        assert library.fmi2Instantiate(b"x", 1, unpacked.md.guid.encode(), b"", None, 0, 0) is None
        # a NULL instance is refused by every function
        library.fmi2DoStep.argtypes = [ctypes.c_void_p, ctypes.c_double, ctypes.c_double, ctypes.c_int]
        assert library.fmi2DoStep(None, 0.0, 1e-3, 1) == 3
    finally:
        unpacked.close()


def test_fmi3_null_logger_is_allowed_and_errors_still_return_error(built_native_fmus) -> None:
    unpacked = Unpacked(native_path(built_native_fmus, NATIVE_MODELS[0], "3.0"))
    try:
        library = ctypes.CDLL(str(Path(unpacked.unzip_dir) / "binaries" / "x86_64-linux" /
                                  f"{model_identifier(NATIVE_MODELS[0], '3.0')}.so"))
        f = library.fmi3InstantiateCoSimulation
        f.restype = ctypes.c_void_p
        f.argtypes = [ctypes.c_char_p, ctypes.c_char_p, ctypes.c_char_p, ctypes.c_bool, ctypes.c_bool,
                      ctypes.c_bool, ctypes.c_bool, ctypes.c_void_p, ctypes.c_size_t, ctypes.c_void_p,
                      ctypes.c_void_p, ctypes.c_void_p]
        assert f(b"x", b"{wrong}", b"", False, False, False, False, None, 0, None, None, None) is None
        instance = f(b"x", unpacked.md.guid.encode(), b"", False, False, False, False, None, 0, None, None, None)
        assert instance
        library.fmi3DoStep.argtypes = [ctypes.c_void_p, ctypes.c_double, ctypes.c_double, ctypes.c_bool,
                                       ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p]
        assert library.fmi3DoStep(instance, 0.0, 1e-3, True, None, None, None, None) == 3  # not initialized
        library.fmi3FreeInstance.argtypes = [ctypes.c_void_p]
        library.fmi3FreeInstance(instance)
    finally:
        unpacked.close()
