"""The FMI 3.0 types that no FMI 2.0 type holds exactly (Int64, UInt32, UInt64, Binary) between two instances of
``tests/support/Wide3`` (C) in an SSP 2.0 document, and FMU state (get/set/free/serialize) in both adapters.

Wide3 adds the steps done to its 64-bit inputs and reports their low 20 bits as Int32 outputs (``wide3.c``):
with i64_in = 2^53 + 1 (a double holds 2^53 and 2^53 + 2, not 2^53 + 1) a value that passed through a double on
its way from a to b would show in b's low bits. Gauss-Seidel (a before b): b steps on a's value of the same step,
so after step k b's Int64 input is 2^53 + 1 + k and its low 20 bits are 1 + k (2^53 = 0 mod 2^20); Jacobi: b sees
a's value of the step before (1 + (k - 1) = k, and at step 1 a's start value 0).
"""

from __future__ import annotations

import ctypes
import shutil
import subprocess
import sys
from pathlib import Path
from typing import Dict, List

import pytest

from cargo_cosim.errors import SimulationError, SspConnectionError, SspError
from cargo_cosim.master import Algorithm, LoopBackend, SimulationSettings, simulate
from cargo_cosim.master.fmu2 import Fmu2Component
from cargo_cosim.master.fmu3 import Fmu3Component
from cargo_cosim.master.fmu_base import FmuComponentBase
from cargo_cosim.ssp import load_system
from cargo_cosim.ssp.flat import VariableType

I64_START = 2**53 + 1
U64_START = 2**64 - 100
U32_START = 2**32 - 6
BIN_START = bytes((0x00, 0xFF, 0x10))
STEP_S, STOP_S = 0.1, 1.0

SSD = '''<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
    xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"
    xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" version="2.0" name="wide">
  <ssd:System name="wide">
    <ssd:ParameterBindings><ssd:ParameterBinding><ssd:ParameterValues>
      <ssv:ParameterSet version="2.0" name="starts"><ssv:Parameters>{parameters}</ssv:Parameters></ssv:ParameterSet>
    </ssd:ParameterValues></ssd:ParameterBinding></ssd:ParameterBindings>
    <ssd:Elements>
      <ssd:Component name="a" source="resources/Wide3.fmu"><ssd:Connectors>{connectors}</ssd:Connectors></ssd:Component>
      <ssd:Component name="b" source="resources/Wide3.fmu"><ssd:Connectors>{connectors}</ssd:Connectors></ssd:Component>
    </ssd:Elements>
    <ssd:Connections>{connections}</ssd:Connections>
  </ssd:System>
  <ssd:DefaultExperiment startTime="0" stopTime="{stop}"/>
</ssd:SystemStructureDescription>
'''
CONNECTORS = "".join(f'<ssd:Connector name="{n}" kind="{k}"><ssc:{t}/></ssd:Connector>' for n, k, t in (
    ("i64_in", "input", "Int64"), ("i64_out", "output", "Int64"), ("u32_in", "input", "UInt32"),
    ("u32_out", "output", "UInt32"), ("u64_in", "input", "UInt64"), ("u64_out", "output", "UInt64"),
    ("bin_in", "input", "Binary"), ("bin_out", "output", "Binary"), ("i64_low", "output", "Int32"),
    ("u64_low", "output", "Int32"), ("bin_len", "output", "Int32"), ("bin_sum", "output", "Int32")))
ARRAY_CONNECTORS = "".join(
    f'<ssd:Connector name="{n}" kind="{k}"><ssc:{t}/><ssc:Dimension size="{{{n}}}"/></ssd:Connector>'
    for n, k, t in (("vec_in", "input", "Float64"), ("vec_out", "output", "Float64"),
                    ("gains", "parameter", "Int32")))
STARTS = (f'<ssv:Parameter name="a.i64_in"><ssv:Int64 value="{I64_START}"/></ssv:Parameter>'
          f'<ssv:Parameter name="a.u32_in"><ssv:UInt32 value="{U32_START}"/></ssv:Parameter>'
          f'<ssv:Parameter name="a.u64_in"><ssv:UInt64 value="{U64_START}"/></ssv:Parameter>'
          f'<ssv:Parameter name="a.bin_in"><ssv:Binary value="{BIN_START.hex().upper()}"/></ssv:Parameter>')
PAIRS = (("i64_out", "i64_in"), ("u32_out", "u32_in"), ("u64_out", "u64_in"), ("bin_out", "bin_in"))


def _connections(pairs=PAIRS) -> str:
    return "".join(f'<ssd:Connection startElement="a" startConnector="{s}" endElement="b" endConnector="{t}"/>'
                   for s, t in pairs)


def _system(folder: Path, wide3_fmu: Path, connections: str = "", parameters: str = STARTS,
            sizes: Dict[str, int] = {"vec_in": 3, "vec_out": 3, "gains": 3}) -> Path:  # noqa: B006 -- read only
    (folder / "resources").mkdir(parents=True)
    shutil.copy(wide3_fmu, folder / "resources" / "Wide3.fmu")
    connectors = CONNECTORS + ARRAY_CONNECTORS.format(**sizes)
    (folder / "SystemStructure.ssd").write_text(SSD.format(
        parameters=parameters, connectors=connectors, connections=connections or _connections(), stop=STOP_S))
    return folder


def test_wide3_is_a_valid_fmi3_fmu(wide3_fmu) -> None:
    from fmpy.validation import validate_fmu

    assert validate_fmu(str(wide3_fmu)) == []


@pytest.mark.parametrize("loop", [LoopBackend.PYTHON, LoopBackend.AUTO], ids=["python", "auto"])
@pytest.mark.parametrize("algorithm", [Algorithm.GAUSS_SEIDEL, Algorithm.JACOBI], ids=["gauss-seidel", "jacobi"])
def test_int64_uint32_uint64_and_binary_travel_exactly(wide3_fmu, tmp_path, algorithm, loop) -> None:
    loops: list = []  # the stepping loop the engine compiled (on_loop): which backend ran
    result = simulate(load_system(_system(tmp_path / "wide", wide3_fmu)),
                      SimulationSettings(step_size_s=STEP_S, algorithm=algorithm, loop=loop), on_loop=loops.append)
    assert result.error is None
    rows = range(len(result.time_s))  # row k: after k steps
    assert len(rows) == 11
    # the value b stepped on at step k is a's output after step j: j = k (Gauss-Seidel), k - 1 (Jacobi); a's
    # outputs hold their start value 0 before its first step (and b starts from them). Python ints: exact.
    j = [k if algorithm is Algorithm.GAUSS_SEIDEL else k - 1 for k in rows]

    def fed(value) -> list:
        return [value(jj) if jj >= 1 else 0 for jj in j]

    assert list(result.column("a.i64_low")) == [I64_START % 2**20] * len(rows)
    assert list(result.column("b.i64_low")) == fed(lambda jj: (I64_START + jj) % 2**20)
    assert list(result.column("b.u64_low")) == fed(lambda jj: (U64_START + jj) % 2**20)
    # UInt32 wraps in the FMU (mod 2^32 after 6 steps), and the Int64 buffer carries the wrapped value as it is
    b_u32 = fed(lambda jj: (U32_START + jj) % 2**32)
    assert list(result.column("b.u32_out"))[1:] == [(b_u32[k] + k) % 2**32 for k in rows][1:]
    # Binary: a shifts 00 FF 10 to 01 00 11, b sees those three bytes
    shifted = bytes((x + 1) % 256 for x in BIN_START)
    assert list(result.column("a.bin_sum")) == [sum(BIN_START)] * len(rows)
    assert list(result.column("b.bin_len")) == fed(lambda jj: 3)
    assert list(result.column("b.bin_sum")) == fed(lambda jj: sum(shifted))
    assert "b.bin_out" not in result.names  # no result column holds bytes (default record skips Binary)
    if loop is LoopBackend.AUTO:  # the C loop copies 32-bit ints: the run fell back to Python and says why
        assert loops[0].backend is LoopBackend.PYTHON
        assert "FMI 3.0" in result.loop_note and "Python" in result.loop_note


def test_an_integer_feeds_an_int64_exactly_and_a_narrowing_connection_is_refused(wide3_fmu, tmp_path) -> None:
    # UInt32 -> Int64 widens (every UInt32 is an Int64): accepted
    widening = _connections((("u32_out", "i64_in"),))
    system = load_system(_system(tmp_path / "widen", wide3_fmu, widening))
    assert system.connections[0].type is VariableType.INT64
    result = simulate(system, SimulationSettings(step_size_s=STEP_S, stop_time_s=0.3))
    assert result.error is None
    assert list(result.column("b.i64_low")) == [0] + [(U32_START + k) % 2**20 for k in (1, 2, 3)]
    # Int64 -> UInt32 narrows (same master type, but negative or large values would wrap): refused
    narrowing = _connections((("i64_out", "u32_in"),))
    with pytest.raises(SspConnectionError, match=r"connection a\.i64_out -> b\.u32_in in system 'wide': type "
                                                 r"mismatch Int64 -> UInt32: Int64 values outside "
                                                 r"\[0, 4294967295\] do not fit UInt32"):
        load_system(_system(tmp_path / "narrow", wide3_fmu, narrowing))
    # and on the command line: one line, exit 2
    folder = tmp_path / "narrow"
    done = subprocess.run([sys.executable, "-c", "from cargo_cosim.cli import console_run_ssp as m; m()",
                           str(folder), "--quiet"], capture_output=True, text=True, timeout=300, cwd=tmp_path)
    lines = [line for line in done.stderr.splitlines() if line.strip()]
    assert done.returncode == 2 and len(lines) == 1 and "Int64 -> UInt32" in lines[0], done.stderr


def test_a_start_value_outside_the_variables_type_is_refused_naming_it(wide3_fmu, tmp_path) -> None:
    too_big = f'<ssv:Parameter name="a.u32_in"><ssv:Int64 value="{2**32}"/></ssv:Parameter>'
    with pytest.raises(SspError, match=r"parameter 'a\.u32_in' = 4294967296 -> a\.u32_in: outside the range of "
                                       r"the variable's type UInt32 \[0, 4294967295\]"):
        load_system(_system(tmp_path / "big", wide3_fmu, parameters=too_big))


# -- FMU state -------------------------------------------------------------------------------------------------
def _start(component: FmuComponentBase) -> None:
    component.instantiate()
    component.set_start_values({})
    component.setup_experiment(0.0, 10.0)
    component.enter_initialization_mode()
    component.exit_initialization_mode()


def _steps(component: FmuComponentBase, start_k: int, n: int, output: str) -> List[float]:
    """n steps of 10 ms from t = start_k * 10 ms; the output after each."""
    step = component.bind_do_step()
    info = component.variables[output]
    buffer = (ctypes.c_double * 1)()
    get = component.bind_get(VariableType.REAL, [info.value_reference], buffer)
    out = []
    for k in range(start_k, start_k + n):
        assert step(k * 0.01, 0.01, 0) == 0
        assert get() == 0
        out.append(buffer[0])
    return out


@pytest.mark.parametrize("fmu_name, output", [("RoadProfileC3", "z"), ("VehicleSuspensionC3", "z_platform"),
                                              ("RoadProfile", "z")], ids=["fmi3-road", "fmi3-vehicle", "fmi2-road"])
def test_fmu_state_restores_and_serializes(built_fmus, built_native_fmus, fmu_name, output) -> None:
    fmus: Dict[str, Path] = {**built_fmus, **built_native_fmus}
    kind = Fmu3Component if fmu_name.endswith("C3") else Fmu2Component
    component = kind("unit", fmus[fmu_name])
    assert component.can_get_and_set_state and component.can_serialize_state
    _start(component)
    try:
        if fmu_name == "VehicleSuspensionC3":  # a moving input, so the state is not the rest position
            info = component.variables["z_road"]
            buffer = (ctypes.c_double * 1)(0.01)
            assert component.bind_set(VariableType.REAL, [info.value_reference], buffer)() == 0
        _steps(component, 0, 5, output)
        state = component.get_state()
        ahead = _steps(component, 5, 5, output)
        component.set_state(state)
        assert _steps(component, 5, 5, output) == ahead  # the same values, bit for bit
        data = component.serialize_state(state)
        assert isinstance(data, bytes) and data
        component.free_state(state)
        restored = component.deserialize_state(data)
        component.set_state(restored)
        assert _steps(component, 5, 5, output) == ahead
        component.free_state(restored)
        with pytest.raises(SimulationError, match="not a live FMU state of this component"):
            component.set_state(restored)  # freed
    finally:
        component.terminate()
        component.free()
        component.unload()


def test_fmu_state_refused_when_the_fmu_does_not_declare_it(counter3_fmu) -> None:
    component = Fmu3Component("counter", counter3_fmu)
    _start(component)
    try:
        with pytest.raises(SimulationError, match=r"component 'counter' \(Counter3.fmu\): fmi3GetFMUState "
                                                  r"refused: the FMU does not declare canGetAndSetFMUState=\"true\""):
            component.get_state()
    finally:
        component.terminate()
        component.free()
        component.unload()


# -- arrays ----------------------------------------------------------------------------------------------------
GAINS = '<ssv:Parameter name="a.gains"><ssv:Int32 value="1 -2 5"/><ssc:Dimension size="3"/></ssv:Parameter>'


@pytest.mark.parametrize("algorithm", [Algorithm.GAUSS_SEIDEL, Algorithm.JACOBI], ids=["gauss-seidel", "jacobi"])
def test_array_connectors_connections_and_parameters_element_by_element(wide3_fmu, tmp_path, algorithm) -> None:
    # a.vec_out (Float64[3]) -> b.vec_in, a.gains (Int32[3]) = 1 -2 5 from the .ssv value list; vec_in starts at
    # 1 2 3 (the FMU's start values), b's gains at 1 1 1. vec_out[i] = vec_in[i] + k gains[i] after step k.
    system = load_system(_system(tmp_path / "arrays", wide3_fmu, _connections((("vec_out", "vec_in"),)),
                                 parameters=GAINS))
    assert [str(c.source) + " -> " + str(c.target) for c in system.connections] == [
        f"a.vec_out[{i}] -> b.vec_in[{i}]" for i in (1, 2, 3)]
    assert {k: v for k, v in system.component("a").start_values.items()} == {
        "gains[1]": 1, "gains[2]": -2, "gains[3]": 5}
    result = simulate(system, SimulationSettings(step_size_s=STEP_S, algorithm=algorithm))
    assert result.error is None
    gains_a, start = (1, -2, 5), (1.0, 2.0, 3.0)
    for k in range(len(result.time_s)):
        a_out = [start[i] + k * gains_a[i] for i in range(3)] if k else [0.0] * 3
        j = k if algorithm is Algorithm.GAUSS_SEIDEL else k - 1  # the step of a's output that b stepped on
        b_in = [start[i] + j * gains_a[i] for i in range(3)] if j >= 1 else [0.0] * 3
        b_out = [b_in[i] + k for i in range(3)] if k else [0.0] * 3
        assert [result.column(f"a.vec_out[{i}]")[k] for i in (1, 2, 3)] == a_out
        assert [result.column(f"b.vec_out[{i}]")[k] for i in (1, 2, 3)] == b_out


@pytest.mark.parametrize("change, says", [
    ({"sizes": {"vec_in": 2, "vec_out": 3, "gains": 3}},
     r"connector 'b\.vec_in': array size mismatch: the connector has dimensions 2, the FMU variable 3"),
    ({"parameters": '<ssv:Parameter name="a.gains"><ssv:Int32 value="1 2"/><ssc:Dimension size="2"/>'
                    '</ssv:Parameter>'},
     r"parameter 'a\.gains' -> a\.gains: array size mismatch: the parameter has dimensions 2, the FMU variable 3"),
    ({"parameters": '<ssv:Parameter name="a.gains"><ssv:Int32 value="1 2"/><ssc:Dimension size="3"/>'
                    '</ssv:Parameter>'},
     r"parameter 'a\.gains': array size mismatch: 2 values for dimensions 3 \(3 elements\)"),
], ids=["connector", "parameter-dimensions", "parameter-values"])
def test_array_size_mismatch_refused_in_one_line_naming_the_element(wide3_fmu, tmp_path, change, says) -> None:
    folder = _system(tmp_path / "bad", wide3_fmu, _connections((("vec_out", "vec_in"),)), **change)
    with pytest.raises(SspError, match=says):
        load_system(folder)
    done = subprocess.run([sys.executable, "-c", "from cargo_cosim.cli import console_run_ssp as m; m()",
                           str(folder), "--quiet"], capture_output=True, text=True, timeout=300, cwd=tmp_path)
    lines = [line for line in done.stderr.splitlines() if line.strip()]
    assert done.returncode == 2 and len(lines) == 1, done.stderr
