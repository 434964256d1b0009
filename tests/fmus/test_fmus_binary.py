"""The FMU binary (cargo_cosim/fmi/binary) and the model's declared interface (fmi/runtime/binary_interface.py).

The C binary calls exactly the methods of the Protocol ``Fmi2Model`` and reads no other Python attribute; the
names are written twice (the header's CARGO_FMI2_METHODS, the Protocol) and are held equal here. Through the
binary a model answers bit for bit what the same model object answers when Python calls the declared methods
directly; statuses follow the FMI 2.0 rules the binary documents (fmi2Error for errors, never fmi2Fatal).
"""

from __future__ import annotations

import inspect
import json
import re
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

from cargo_cosim.fmi.build import BINARY_DIR, MODELS, model_scripts
from cargo_cosim.fmi.runtime import CargoSlave
from cargo_cosim.fmi.runtime.binary_interface import Fmi2Model

from support import SCRIPTS

HERE = Path(__file__).resolve().parent
HEADER = BINARY_DIR / "cargo_fmi2.h"


def _declared_in_header() -> set[str]:
    text = HEADER.read_text()
    block = text[text.index("#define CARGO_FMI2_METHODS(X)"):text.index("#define CARGO_FMI2_FACTORY")]
    names = set(re.findall(r'X\(\w+, "(\w+)"\)', block))
    names |= set(re.findall(r'#define CARGO_FMI2_(?:FACTORY|MESSAGES) "(\w+)"', text))
    return names


def _protocol_members() -> set[str]:
    return {name for name, value in vars(Fmi2Model).items()
            if not name.startswith("_") and (inspect.isfunction(value) or isinstance(value, classmethod))}


def test_the_header_and_the_protocol_declare_the_same_methods():
    header, protocol = _declared_in_header(), _protocol_members()
    assert len(header) == 21  # 19 methods, the factory and the message list
    assert header == protocol, f"only in the header: {header - protocol}; only in the Protocol: {protocol - header}"


def test_the_c_sources_read_no_other_python_attribute():
    """Every attribute the C code looks up is a declared method, the model class (compiled in), or the
    ``__name__`` of an exception's type (for the message)."""
    allowed = {"METHOD_NAMES[k]", "CARGO_FMI2_FACTORY", "CARGO_FMI2_MESSAGES", "CARGO_COSIM_MODEL_IDENTIFIER",
               '"__name__"'}
    looked_up = set()
    for source in sorted(BINARY_DIR.glob("*.c")):
        looked_up |= set(re.findall(r"Object_GetAttrString\([^,]+,\s*([^)]+)\)", source.read_text()))
    assert looked_up and looked_up <= allowed, looked_up - allowed


@pytest.mark.parametrize("model", MODELS)
def test_every_model_class_implements_the_interface(model):
    """The bundled class of every FMU is a CargoSlave, and CargoSlave has every declared method with the
    Protocol's parameters."""
    assert f"class {model}(CargoSlave)" in model_scripts()[model].read_text()
    for name in _protocol_members():
        declared = inspect.signature(getattr(Fmi2Model, name))
        implemented = inspect.signature(getattr(CargoSlave, name))
        assert list(implemented.parameters) == list(declared.parameters), name


def test_a_cargo_slave_built_by_the_factory_satisfies_the_protocol(tmp_path):
    script = model_scripts()["RoadProfile"]
    namespace: dict[str, Any] = {}
    exec(compile(script.read_text(), str(script), "exec"), namespace)  # noqa: S102 - the model script itself
    model = namespace["RoadProfile"].fmi2_instantiate("probe", str(tmp_path), False)
    assert isinstance(model, Fmi2Model)
    messages = model.fmi2_messages()
    model.log("hello")
    assert messages == [(0, "logAll", "hello")] and model.fmi2_messages() is messages




@pytest.fixture(scope="module")
def run(built_fmus) -> dict[str, Any]:
    proc = subprocess.run([sys.executable, str(SCRIPTS / "binary_vs_python.py"), str(built_fmus["CargoSecuring"]),
                           str(HERE.parent)], check=False, capture_output=True, text=True, timeout=300)
    line = next((text for text in proc.stdout.splitlines() if text.startswith("RESULT ")), None)
    assert line is not None, proc.stderr[-3000:]
    result: dict[str, Any] = json.loads(line[len("RESULT "):])
    return result


def test_the_binary_answers_what_the_model_answers_in_python(run):
    assert run["rows"] == run["python_rows"]  # bit for bit (JSON of the doubles)
    assert run["rows"][0][-1] == 1  # the Integer parameter set before initialization, read back
    assert run["rows"][-1][0] != 0.0  # and the cargo moved
    assert run["python_messages"] == []


def test_statuses_and_messages(run):
    assert run["set_output"] == 3  # fmi2Error, not fatal
    assert "fmi2SetReal of F_platform" in run["log"]
    assert run["get_string"] == 3 and "get_string failed: TypeError:" in run["log"]  # a model error: fmi2Error
    assert len(run["after_string"]) == 1
    # fmi2GetRealStatus(fmi2LastSuccessfulTime) after 5 steps of 1 ms, and after a doStep refused (NaN input)
    assert run["last_successful_time"] == [0, 5e-3]
    assert run["other_real_status"] == 2  # fmi2Discard: not a Real status kind
    assert run["nan_step"] == 3
    assert run["last_successful_time_after_refusal"] == 5e-3
    assert run["path_clean"]  # resources/ was on sys.path only while the model module was imported


def test_many_value_reference_arrays(run):
    arrays: list[list[float]] = run["many_arrays"]
    assert len(arrays) == 40
    assert all(got == arrays[0][i:] + arrays[0][:i] for i, got in enumerate(arrays))  # the same values, rotated


def test_reset_builds_a_new_model(run):
    # after fmi2Reset the start values are back (stiffness_model 0) and the new m_cargo is in effect
    assert run["after_reset"][:2] == [2000.0, 0]
    assert run["after_reset_rows"][-1][1] != 0.0  # the new object moves: the platform is 2 mm up


@pytest.mark.parametrize("version, accepted", [("0.7.0", True), ("0.7.9", True), ("0.6.9", False), ("0.8.0", False),
                                               ("1.0.0", False), ("dev", False)])
def test_the_pythonfmu_pin_is_checked(version, accepted):
    from cargo_cosim.errors import FmuBuildError
    from cargo_cosim.fmi.build import check_pythonfmu

    if accepted:
        check_pythonfmu(version)
        return
    with pytest.raises(FmuBuildError) as info:
        check_pythonfmu(version)
    assert str(info.value).count("\n") == 0 and f"pythonfmu {version} is installed" in str(info.value)
    assert "pip install 'pythonfmu>=0.7.0,<0.8'" in str(info.value)


def test_build_refuses_a_pythonfmu_outside_the_pin(monkeypatch, tmp_path, capsys):
    from cargo_cosim.cli import main
    from cargo_cosim.fmi import build

    monkeypatch.setattr(build.pythonfmu, "__version__", "0.8.1")
    code = main(["build", "--only", "RoadProfile", "--no-c", "--out-dir", str(tmp_path)])
    err = capsys.readouterr().err.strip()
    assert code == 1 and len(err.splitlines()) == 1, err
    assert "pythonfmu 0.8.1 is installed" in err and list(tmp_path.iterdir()) == []
