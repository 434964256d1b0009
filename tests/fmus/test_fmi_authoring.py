"""The FMU authoring layer (cargo_cosim.fmi) on a tiny model of its own: tests/support/fmu_models/FirstOrderLag.py."""

from __future__ import annotations

import math
import zipfile
from pathlib import Path
from xml.etree import ElementTree

import pytest
from fmpy import simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.validation import validate_fmu

from cargo_cosim.errors import FmuBuildError
from cargo_cosim.fmi.build import build_fmu, module_names, rewrite_imports, source_digest
from cargo_cosim.fmi.runtime.units import UNITS, base_unit_exponents

from support.fmu_test_harness import Unpacked, free, run_steps

LAG = Path(__file__).resolve().parents[1] / "support" / "fmu_models" / "FirstOrderLag.py"


@pytest.fixture(scope="module")
def lag_fmu(tmp_path_factory) -> Path:
    return build_fmu(LAG, tmp_path_factory.mktemp("lag"))


@pytest.fixture
def lag(lag_fmu):
    unpacked = Unpacked(lag_fmu)
    yield unpacked
    unpacked.close()


def test_validates_without_problems(lag_fmu):
    assert validate_fmu(str(lag_fmu)) == []


def test_model_description_is_complete(lag_fmu):
    root = ElementTree.fromstring(zipfile.ZipFile(lag_fmu).read("modelDescription.xml"))
    variables = root.find("ModelVariables").findall("ScalarVariable")
    by_name = {v.get("name"): v for v in variables}
    tau = by_name["tau"].find("Real")
    assert (tau.get("unit"), tau.get("min"), tau.get("max"), tau.get("start")) == ("s", "1e-06", "1000000.0", "0.1")
    assert by_name["k"].get("variability") == "tunable" and by_name["tau"].get("variability") == "fixed"
    # every unit used is defined, with its SI exponents (FMI 2.0 section 2.2.2)
    defined = {u.get("name"): dict(u.find("BaseUnit").attrib) for u in root.find("UnitDefinitions")}
    used = {v.find("Real").get("unit") for v in variables if v.find("Real") is not None}
    assert used == set(defined) == {"s", "m", "1"}
    assert defined["m"] == {"m": "1"} and defined["1"] == {}
    # ModelStructure: every output in Outputs and InitialUnknowns, 1-based indices into ModelVariables
    outputs = [str(i + 1) for i, v in enumerate(variables) if v.get("causality") == "output"]
    structure = root.find("ModelStructure")
    assert [u.get("index") for u in structure.find("Outputs")] == outputs
    assert [u.get("index") for u in structure.find("InitialUnknowns")] == outputs
    assert root.find("DefaultExperiment").get("stepSize") == "0.01"
    assert root.find("CoSimulation").get("canGetAndSetFMUstate") == "true"
    assert root.get("generationDateAndTime") is None  # the one attribute that would differ between builds


@pytest.mark.parametrize("unit, exponents", [
    ("N", {"kg": 1, "m": 1, "s": -2}), ("N/m", {"kg": 1, "s": -2}), ("N.s/m", {"kg": 1, "s": -1}),
    ("Pa", {"kg": 1, "m": -1, "s": -2}), ("J", {"kg": 1, "m": 2, "s": -2}), ("m3", {"m": 3}), ("1/m", {"m": -1}),
    ("m/s2", {"m": 1, "s": -2}),
], ids=lambda x: x if isinstance(x, str) else "")
def test_si_exponents(unit, exponents):
    # SI derived units (BIPM SI brochure, table 4): N = kg m s^-2, Pa = N/m^2, J = N m
    assert base_unit_exponents(unit) == exponents


def test_unknown_unit_is_refused():
    with pytest.raises(KeyError, match="furlong"):
        base_unit_exponents("furlong")
    assert "furlong" not in UNITS


@pytest.mark.slow
def test_same_sources_build_byte_identical_fmus(lag_fmu, tmp_path):
    again = build_fmu(LAG, tmp_path)
    assert zipfile.ZipFile(again).read("modelDescription.xml") == zipfile.ZipFile(lag_fmu).read("modelDescription.xml")
    assert again.read_bytes() == lag_fmu.read_bytes()


@pytest.mark.slow
def test_changed_source_changes_guid_and_module_names(lag_fmu, tmp_path):
    changed = tmp_path / "src" / "FirstOrderLag.py"
    changed.parent.mkdir()
    changed.write_text(LAG.read_text().replace("self.k = 2.0", "self.k = 3.0"))
    other = build_fmu(changed, tmp_path / "out")
    guid = lambda p: ElementTree.fromstring(zipfile.ZipFile(p).read("modelDescription.xml")).get("guid")  # noqa: E731
    assert guid(other) != guid(lag_fmu)
    assert module_names("FirstOrderLag", source_digest(changed)) != module_names("FirstOrderLag", source_digest(LAG))


@pytest.mark.slow
def test_two_builds_of_one_model_coexist_in_one_process(lag_fmu, tmp_path):
    # Different sources => different module names, so the second FMU does not reuse the first one's class.
    changed = tmp_path / "src" / "FirstOrderLag.py"
    changed.parent.mkdir()
    changed.write_text(LAG.read_text().replace("self.k = 2.0", "self.k = 3.0"))
    other = build_fmu(changed, tmp_path / "out")
    a, b = Unpacked(lag_fmu), Unpacked(other)
    try:
        ia, ib = a.instantiate("a", {"u": 1.0}), b.instantiate("b", {"u": 1.0})
        run_steps(ia, 0.0, 10.0, 1)
        run_steps(ib, 0.0, 10.0, 1)
        # tau = 0.1 s, 10 s step: y = k u to within exp(-100)
        assert ia.get("y")[0] == pytest.approx(2.0, abs=1e-12)
        assert ib.get("y")[0] == pytest.approx(3.0, abs=1e-12)
        free(ia), free(ib)
    finally:
        a.close(), b.close()


def test_fmpy_simulation_matches_closed_form(lag_fmu):
    # y(t) = k u (1 - exp(-t / tau)) for a step input u = 1 from y(0) = 0; the step is exact (ZOH), so the
    # agreement is to rounding (1e-12).
    result = simulate_fmu(str(lag_fmu), stop_time=0.5, output_interval=0.01, start_values={"u": 1.0})
    expected = 2.0 * (1.0 - (lambda t: math.e ** (-t / 0.1))(result["time"]))
    assert max(abs(result["y"] - expected)) < 1e-12


def test_out_of_range_parameter_is_fmi2error_naming_variable_value_and_range(lag):
    instance = lag.instantiate(parameters={"tau": -1.0}, initialize=False)
    with pytest.raises(FMICallException) as info:
        instance.slave.exitInitializationMode()
    assert info.value.status == 3  # fmi2Error, not fmi2Fatal: the instance and the host live on
    assert "tau = -1.0 s is not allowed: must be in [1e-06, 1000000.0]" in instance.log_text()
    with pytest.raises(FMICallException) as info:  # a step after a failed initialization is refused too
        instance.slave.doStep(0.0, 0.1)
    assert info.value.status == 3 and "initialization failed" in instance.log_text()
    free(instance)
    healthy = lag.instantiate("healthy", {"u": 1.0})  # the process and the FMU still work
    run_steps(healthy, 0.0, 0.1, 1)
    assert healthy.get("y")[0] == pytest.approx(2.0 * (1.0 - math.exp(-1.0)), rel=1e-12)
    free(healthy)


@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf], ids=["nan", "inf", "-inf"])
def test_non_finite_input_makes_dostep_fmi2error(lag, value):
    instance = lag.instantiate()
    instance.set(u=value)
    with pytest.raises(FMICallException) as info:
        instance.slave.doStep(0.0, 0.1)
    assert info.value.status == 3
    assert f"input u = {value!r} at t = 0.0 s is not allowed: must be finite" in instance.log_text()
    assert math.isfinite(instance.get("y")[0])  # the output was not touched
    free(instance)


def test_state_round_trip_includes_rng_and_counter(lag):
    instance = lag.instantiate(parameters={"noise": 0.5, "seed": 7, "u": 1.0})
    run_steps(instance, 0.0, 0.01, 5)
    state = instance.slave.getFMUstate()
    first = run_steps(instance, 0.05, 0.01, 5, outputs=("y", "y_noisy", "steps"))
    instance.slave.setFMUstate(state)
    second = run_steps(instance, 0.05, 0.01, 5, outputs=("y", "y_noisy", "steps"))
    assert first == second  # bit-identical: the noise generator's state was restored as well
    serialized = instance.slave.serializeFMUstate(state)
    restored = instance.slave.deSerializeFMUstate(serialized)
    instance.slave.setFMUstate(restored)
    third = run_steps(instance, 0.05, 0.01, 5, outputs=("y", "y_noisy", "steps"))
    assert third == first
    instance.slave.freeFMUstate(state)
    instance.slave.freeFMUstate(restored)
    free(instance)


def test_foreign_serialized_state_is_refused_with_fmi2error(lag):
    instance = lag.instantiate()
    bogus = instance.slave.deSerializeFMUstate(b"cargo-cosim-fmu-state/1\n" + b"\x80\x04not a pickle")
    with pytest.raises(FMICallException) as info:
        instance.slave.setFMUstate(bogus)
    assert info.value.status == 3 and "corrupt or foreign" in instance.log_text()
    free(instance)


def test_imports_outside_the_bundle_are_refused():
    with pytest.raises(FmuBuildError, match="cargo_cosim.master"):
        rewrite_imports("from cargo_cosim.master import run\n", "x.py", "bundle", "bundle._pythonfmu")


def test_import_rewrite_touches_import_lines_only():
    source = ('from cargo_cosim.physics.road import SineRoad\nfrom pythonfmu import Fmi2Slave\n'
              'NAME = "cargo_cosim.physics"\n')
    out = rewrite_imports(source, "x.py", "B", "B._pythonfmu")
    assert out == ('from B.physics.road import SineRoad\nfrom B._pythonfmu import Fmi2Slave\n'
                   'NAME = "cargo_cosim.physics"\n')
