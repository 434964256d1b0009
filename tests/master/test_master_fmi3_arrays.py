"""SSP 2.0 arrays beyond whole-array connections: connections restricted to one element (``startIndices``/
``endIndices``), String, Binary and Enumeration array parameters as ``ssv:Value`` elements, and FMI 3.0 String
and Binary arrays exchanged element by element, between two instances of ``tests/support/Arrays3`` (C).

Expected values are the closed forms of ``arrays3.c`` (its header): after step k, x_out = x_in + k,
v_out[i] = v_in[i] + i k, w_out[i] = w_in[i] + 100 k, m_out[r,c] = (10 r + c) k, y_out = y_in + k,
s_out[i] = upper(s_in[i]) + "#k", b_out[i] = b_in[i] + k bytewise, b_len/b_wsum the length and the
position-weighted byte sum of b_in[i], mode_sum = modes[1] + 10 modes[2]; outputs hold their start values (0,
"", empty) before the first step. Gauss-Seidel (a before b): b steps on a's outputs of the same step j = k;
Jacobi: of the step before, j = k - 1. Element indices are 1-based (SSP 2.0 follows FMI 3.0; the attributes'
introduction, modelica/ssp-standard#8, writes A(1,1) as endIndices="1 1").
"""

from __future__ import annotations

import shutil
from pathlib import Path
from typing import List

import pytest

from cargo_cosim.cli import run_ssp_main
from cargo_cosim.errors import SspConnectionError, SspError
from cargo_cosim.master import Algorithm, LoopBackend, SimulationSettings, simulate
from cargo_cosim.ssp import load_system, read_ssd
from cargo_cosim.ssp.reader import parse_ssd
from cargo_cosim.ssp.writer import ssd_to_xml
from cargo_cosim.ssp.xmlsafe import parse_bytes

STEP_S, STOP_S = 0.1, 0.5

SSD = '''<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
    xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"
    xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" version="2.0" name="arrays">
  <ssd:System name="arrays">
    <ssd:ParameterBindings><ssd:ParameterBinding><ssd:ParameterValues>
      <ssv:ParameterSet version="2.0" name="starts"><ssv:Parameters>{parameters}</ssv:Parameters></ssv:ParameterSet>
    </ssd:ParameterValues></ssd:ParameterBinding></ssd:ParameterBindings>
    <ssd:Elements>
      <ssd:Component name="a" source="resources/Arrays3.fmu">
        <ssd:Connectors>{connectors}</ssd:Connectors></ssd:Component>
      <ssd:Component name="b" source="resources/Arrays3.fmu">
        <ssd:Connectors>{connectors}</ssd:Connectors></ssd:Component>
    </ssd:Elements>
    <ssd:Connections>{connections}</ssd:Connections>
  </ssd:System>
  <ssd:Enumerations><ssc:Enumeration name="Mode"><ssc:Item name="off" value="1"/><ssc:Item name="low" value="2"/>
    <ssc:Item name="high" value="5"/></ssc:Enumeration></ssd:Enumerations>
  <ssd:DefaultExperiment startTime="0" stopTime="{stop}"/>
</ssd:SystemStructureDescription>
'''
_ENUM_NAME = {"Enumeration": ' name="Mode"'}  # the SSD's enumeration type (ssd:Enumerations above)
CONNECTORS = "".join(
    f'<ssd:Connector name="{n}" kind="{k}"><ssc:{t}{_ENUM_NAME.get(t, "")}/>'
    + "".join(f'<ssc:Dimension size="{d}"/>' for d in dims) + "</ssd:Connector>"
    for n, k, t, dims in (
        ("x_in", "input", "Float64", ()), ("x_out", "output", "Float64", ()), ("v_in", "input", "Float64", (3,)),
        ("v_out", "output", "Float64", (3,)), ("w_in", "input", "Float64", (2,)),
        ("w_out", "output", "Float64", (2,)), ("m_out", "output", "Float64", (2, 2)),
        ("y_in", "input", "Float64", ()), ("y_out", "output", "Float64", ()), ("s_in", "input", "String", (3,)),
        ("s_out", "output", "String", (3,)), ("b_in", "input", "Binary", (2,)), ("b_out", "output", "Binary", (2,)),
        ("b_len", "output", "Int32", (2,)), ("b_wsum", "output", "Int32", (2,)),
        ("modes", "parameter", "Enumeration", (2,)), ("mode_sum", "output", "Int32", ())))
S_IN = ("ab", "Cd", "")
B_IN = (bytes((0x00, 0xFF)), bytes((0x10,)))
STARTS = ('<ssv:Parameter name="a.s_in"><ssv:String>' + "".join(f'<ssv:Value value="{s}"/>' for s in S_IN)
          + '</ssv:String><ssc:Dimension size="3"/></ssv:Parameter>'
          '<ssv:Parameter name="a.b_in"><ssv:Binary>' + "".join(f'<ssv:Value value="{b.hex()}"/>' for b in B_IN)
          + '</ssv:Binary><ssc:Dimension size="2"/></ssv:Parameter>'
          '<ssv:Parameter name="a.modes"><ssv:Enumeration><ssv:Value value="high"/><ssv:Value value="low"/>'
          '</ssv:Enumeration><ssc:Dimension size="2"/></ssv:Parameter>')


def _link(start: str, end: str, start_indices: str = "", end_indices: str = "") -> str:
    indices = (f' startIndices="{start_indices}"' if start_indices else "") + (
        f' endIndices="{end_indices}"' if end_indices else "")
    return f'<ssd:Connection startElement="a" startConnector="{start}" endElement="b" endConnector="{end}"{indices}/>'


# whole String and Binary arrays; element 2 of a 3-array to a scalar; elements 1 and 3 of a 3-array to a 2-array
# (one connection per element: an index list selects one element); a scalar to element 2 of a 3-array (its
# elements 1 and 3 keep their start values); element (2,1) of a 2x2 array to a scalar
LINKS = (_link("s_out", "s_in") + _link("b_out", "b_in") + _link("v_out", "x_in", "2")
         + _link("v_out", "w_in", "1", "1") + _link("v_out", "w_in", "3", "2") + _link("x_out", "v_in", "", "2")
         + _link("m_out", "y_in", "2 1"))


def _system(folder: Path, fmu: Path, connections: str = LINKS, parameters: str = STARTS) -> Path:
    (folder / "resources").mkdir(parents=True)
    shutil.copy(fmu, folder / "resources" / "Arrays3.fmu")
    (folder / "SystemStructure.ssd").write_text(SSD.format(parameters=parameters, connectors=CONNECTORS,
                                                           connections=connections, stop=STOP_S))
    return folder


def test_arrays3_is_a_valid_fmi3_fmu(arrays3_fmu) -> None:
    from fmpy.validation import validate_fmu

    assert validate_fmu(str(arrays3_fmu)) == []


def test_element_connections_and_value_element_parameters_resolve(arrays3_fmu, tmp_path) -> None:
    system = load_system(_system(tmp_path / "arrays", arrays3_fmu))
    assert [f"{c.source} -> {c.target}" for c in system.connections] == (
        [f"a.s_out[{i}] -> b.s_in[{i}]" for i in (1, 2, 3)] + [f"a.b_out[{i}] -> b.b_in[{i}]" for i in (1, 2)]
        + ["a.v_out[2] -> b.x_in", "a.v_out[1] -> b.w_in[1]", "a.v_out[3] -> b.w_in[2]", "a.x_out -> b.v_in[2]",
           "a.m_out[2,1] -> b.y_in"])
    # ssv:Value elements, row-major; Enumeration items as the FMU's values (high = 5, low = 2)
    assert dict(system.component("a").start_values) == {
        "s_in[1]": "ab", "s_in[2]": "Cd", "s_in[3]": "", "b_in[1]": B_IN[0], "b_in[2]": B_IN[1],
        "modes[1]": 5, "modes[2]": 2}


@pytest.mark.parametrize("loop", [LoopBackend.PYTHON, LoopBackend.AUTO], ids=["python", "auto"])
@pytest.mark.parametrize("algorithm", [Algorithm.GAUSS_SEIDEL, Algorithm.JACOBI], ids=["gauss-seidel", "jacobi"])
def test_array_elements_strings_and_binaries_travel_as_the_closed_form_says(arrays3_fmu, tmp_path, algorithm,
                                                                            loop) -> None:
    result = simulate(load_system(_system(tmp_path / "arrays", arrays3_fmu)),
                      SimulationSettings(step_size_s=STEP_S, algorithm=algorithm, loop=loop))
    assert result.error is None
    rows = range(len(result.time_s))
    assert len(rows) == 6

    def col(name: str) -> List[object]:
        return list(result.column(name))

    def a_v_out(k: int, i: int) -> float:  # v_in = 1 2 3 (the FMU's start values)
        return i + i * k if k else 0.0

    def a_x_out(k: int) -> float:  # x_in = 0.5
        return 0.5 + k if k else 0.0

    def a_s_out(k: int, i: int) -> str:
        return f"{S_IN[i - 1].upper()}#{k}" if k else ""

    def a_b_out(k: int, i: int) -> bytes:
        return bytes((x + k) % 256 for x in B_IN[i - 1]) if k else b""

    def wsum(data: bytes) -> int:
        return sum((m + 1) * x for m, x in enumerate(data))

    # component a: its inputs are not connected (start values and the .ssv's)
    assert col("a.x_out") == [a_x_out(k) for k in rows]
    for i in (1, 2, 3):
        assert col(f"a.v_out[{i}]") == [a_v_out(k, i) for k in rows]
        assert col(f"a.s_out[{i}]") == [a_s_out(k, i) for k in rows]
    for r, c in ((1, 1), (1, 2), (2, 1), (2, 2)):
        assert col(f"a.m_out[{r},{c}]") == [float((10 * r + c) * k) for k in rows]
    for i in (1, 2):
        assert col(f"a.b_len[{i}]") == [len(B_IN[i - 1]) if k else 0 for k in rows]
        assert col(f"a.b_wsum[{i}]") == [wsum(B_IN[i - 1]) if k else 0 for k in rows]
    assert col("a.mode_sum") == [5 + 10 * 2 if k else 0 for k in rows]  # modes = high low from ssv:Value
    # component b, row k >= 1: stepped on a's outputs after step j (before row 1 under Jacobi: their starts)
    for k in rows[1:]:
        j = k if algorithm is Algorithm.GAUSS_SEIDEL else k - 1
        at = {name: result.column(name)[k] for name in result.names if name.startswith("b.")}
        assert at["b.x_out"] == a_v_out(j, 2) + k
        assert [at[f"b.w_out[{i}]"] for i in (1, 2)] == [a_v_out(j, 1) + 100 * k, a_v_out(j, 3) + 100 * k]
        # v_in[2] from a.x_out; v_in[1] and v_in[3] keep the FMU's start values 1 and 3
        assert [at[f"b.v_out[{i}]"] for i in (1, 2, 3)] == [1.0 + k, a_x_out(j) + 2 * k, 3.0 + 3 * k]
        assert at["b.y_out"] == 21.0 * j + k
        assert [at[f"b.s_out[{i}]"] for i in (1, 2, 3)] == [f"{a_s_out(j, i).upper()}#{k}" for i in (1, 2, 3)]
        assert [at[f"b.b_len[{i}]"] for i in (1, 2)] == [len(a_b_out(j, i)) for i in (1, 2)]
        assert [at[f"b.b_wsum[{i}]"] for i in (1, 2)] == [wsum(a_b_out(j, i)) for i in (1, 2)]
        assert at["b.mode_sum"] == 1 + 10 * 2  # b's modes keep their start values off low
    assert col("b.s_out[1]")[0] == "" and col("b.x_out")[0] == 0.0  # start values before the first step
    if loop is LoopBackend.AUTO:  # Strings and array elements are exchanged in Python: the run fell back, saying why
        assert "String" in result.loop_note


@pytest.mark.parametrize("connections, says", [
    (_link("v_out", "x_in", "4"), r"connection a\.v_out\[4\] -> b\.x_in in system 'arrays': startIndices='4': "
                                  r"index 4 is outside 1\.\.3 of connector 'a\.v_out'"),
    (_link("v_out", "x_in", "0"), r"startIndices='0': index 0 is outside 1\.\.3 of connector 'a\.v_out' "
                                  r"\(dimensions 3; indices are 1-based"),
    (_link("m_out", "y_in", "1 3"), r"startIndices='1 3': index 3 is outside 1\.\.2 of connector 'a\.m_out'"),
    (_link("v_out", "w_in", "1 3"), r"connection a\.v_out\[1,3\] -> b\.w_in in system 'arrays': "
                                    r"startIndices='1 3' gives 2 index\(es\) for connector 'a\.v_out' of "
                                    r"dimensions 3: one index per dimension selects one element"),
    (_link("x_out", "y_in", "1"), r"startIndices='1' gives 1 index\(es\) for connector 'a\.x_out' of dimensions "
                                  r"scalar"),
    (_link("v_out", "w_in", "2"), r"connection a\.v_out\[2\] -> b\.w_in in system 'arrays': array size mismatch "
                                  r"scalar -> 2"),
    (_link("x_out", "v_in", "", "2") + _link("v_out", "v_in"), r"'b\.v_in\[2\]' has 2 sources \(a\.x_out, "
                                                                r"a\.v_out\[2\]\)"),
], ids=["out-of-range", "zero", "out-of-range-2d", "count", "indices-on-a-scalar", "element-to-array",
        "two-sources-for-one-element"])
def test_bad_element_connections_are_refused_naming_the_connection_and_the_index(arrays3_fmu, tmp_path,
                                                                                  connections, says) -> None:
    with pytest.raises(SspConnectionError, match=says) as info:
        load_system(_system(tmp_path / "bad", arrays3_fmu, connections))
    assert "\n" not in str(info.value) and len(info.value.problems) == 1


@pytest.mark.parametrize("parameter, says", [
    ('<ssv:Parameter name="a.s_in"><ssv:String value="x"><ssv:Value value="y"/></ssv:String>'
     '<ssc:Dimension size="1"/></ssv:Parameter>',
     r"parameter 'a\.s_in': String \(line \d+\) has both a value attribute and 1 ssv:Value elements"),
    ('<ssv:Parameter name="a.modes"><ssv:Enumeration value="high low"/><ssc:Dimension size="2"/></ssv:Parameter>',
     r"parameter 'a\.modes': Enumeration array of 2 elements \(dimensions 2\) gives its values in the value "
     r"attribute \(line \d+\); SSP 2.0 requires one ssv:Value element per element"),
    ('<ssv:Parameter name="a.s_in"><ssv:String><ssv:Value value="p"/><ssv:Value value="q"/></ssv:String>'
     '<ssc:Dimension size="3"/></ssv:Parameter>',
     r"parameter 'a\.s_in': array size mismatch: 2 values for dimensions 3 \(3 elements\)"),
    ('<ssv:Parameter name="a.b_in"><ssv:Binary><ssv:Value value="01"/><ssv:Value value=""/><ssv:Value value="ff"/>'
     '</ssv:Binary><ssc:Dimension size="3"/></ssv:Parameter>',
     r"parameter 'a\.b_in' -> a\.b_in: array size mismatch: the parameter has dimensions 3, the FMU variable 2"),
], ids=["value-and-value-elements", "enumeration-list-in-value", "value-count", "dimensions"])
def test_bad_array_parameters_are_refused_in_one_line(arrays3_fmu, tmp_path, parameter, says) -> None:
    folder = _system(tmp_path / "bad", arrays3_fmu, parameters=parameter)
    with pytest.raises(SspError, match=says) as info:
        load_system(folder)
    # the message names the file and the element that holds the inline parameter set
    assert str(info.value).startswith(f"{folder / 'SystemStructure.ssd'}: ") and "\n" not in str(info.value)


def test_run_ssp_refuses_an_index_out_of_range_with_exit_2(arrays3_fmu, tmp_path, capsys) -> None:
    folder = _system(tmp_path / "bad", arrays3_fmu, _link("v_out", "x_in", "4"))
    code = run_ssp_main([str(folder), "--quiet"])
    out, err = capsys.readouterr()
    lines = err.strip().splitlines()
    assert code == 2 and len(lines) == 1 and "Traceback" not in err, err
    assert lines[0].startswith("run_ssp: error: ") and "startIndices='4': index 4 is outside 1..3" in lines[0]


NESTED = '''<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
    xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon" version="2.0" name="nested">
  <ssd:System name="top">
    <ssd:Elements>
      <ssd:Component name="a" source="resources/Arrays3.fmu"><ssd:Connectors>
        <ssd:Connector name="v_out" kind="output"><ssc:Float64/><ssc:Dimension size="3"/></ssd:Connector>
        <ssd:Connector name="s_out" kind="output"><ssc:String/><ssc:Dimension size="3"/></ssd:Connector>
      </ssd:Connectors></ssd:Component>
      <ssd:System name="sub">
        <ssd:Connectors>
          <ssd:Connector name="V" kind="input"><ssc:Float64/><ssc:Dimension size="3"/></ssd:Connector>
          <ssd:Connector name="S" kind="input"><ssc:String/></ssd:Connector>
        </ssd:Connectors>
        <ssd:Elements>
          <ssd:Component name="b" source="resources/Arrays3.fmu"><ssd:Connectors>
            <ssd:Connector name="x_in" kind="input"><ssc:Float64/></ssd:Connector>
            <ssd:Connector name="w_in" kind="input"><ssc:Float64/><ssc:Dimension size="2"/></ssd:Connector>
            <ssd:Connector name="s_in" kind="input"><ssc:String/><ssc:Dimension size="3"/></ssd:Connector>
          </ssd:Connectors></ssd:Component>
        </ssd:Elements>
        <ssd:Connections>
          <ssd:Connection startConnector="V" startIndices="2" endElement="b" endConnector="x_in"/>
          <ssd:Connection startConnector="V" startIndices="3" endElement="b" endConnector="w_in" endIndices="1"/>
          <ssd:Connection startConnector="S" endElement="b" endConnector="s_in" endIndices="3"/>
        </ssd:Connections>
      </ssd:System>
    </ssd:Elements>
    <ssd:Connections>
      <ssd:Connection startElement="a" startConnector="v_out" endElement="sub" endConnector="V"/>
      <ssd:Connection startElement="a" startConnector="s_out" startIndices="1" endElement="sub" endConnector="S"/>
    </ssd:Connections>
  </ssd:System>
</ssd:SystemStructureDescription>
'''


def test_element_connections_chain_through_system_connectors_element_by_element(arrays3_fmu, tmp_path) -> None:
    # a.v_out drives the whole array connector sub.V; inside, its elements 2 and 3 drive b; a's String element 1
    # drives the scalar sub.S, which drives b.s_in[3]
    folder = tmp_path / "nested"
    (folder / "resources").mkdir(parents=True)
    shutil.copy(arrays3_fmu, folder / "resources" / "Arrays3.fmu")
    (folder / "SystemStructure.ssd").write_text(NESTED)
    system = load_system(folder)
    assert sorted(f"{c.source} -> {c.target}" for c in system.connections) == [
        "a.s_out[1] -> sub.b.s_in[3]", "a.v_out[2] -> sub.b.x_in", "a.v_out[3] -> sub.b.w_in[1]"]
    result = simulate(system, SimulationSettings(step_size_s=STEP_S, stop_time_s=0.2))
    assert result.error is None
    # Gauss-Seidel, a before sub.b: after step k, b.x_out = a.v_out[2] + k = 2 (1 + k) + k, b.w_out[1] =
    # a.v_out[3] + 100 k, b.s_out[3] = "A#k#k" (a.s_in[1] = "a"), b.s_out[1] = "A#k" (its own start "a")
    assert list(result.column("sub.b.x_out")) == [0.0, 5.0, 8.0]
    assert list(result.column("sub.b.w_out[1]")) == [0.0, 106.0, 209.0]
    assert list(result.column("sub.b.w_out[2]")) == [0.0, 120.0, 220.0]  # w_in[2] keeps its start value 20
    assert list(result.column("sub.b.s_out[3]")) == ["", "A#1#1", "A#2#2"]
    assert list(result.column("sub.b.s_out[1]")) == ["", "A#1", "A#2"]


def test_the_arrays_system_round_trips_through_the_writer(arrays3_fmu, tmp_path) -> None:
    first = read_ssd(_system(tmp_path / "arrays", arrays3_fmu) / "SystemStructure.ssd")
    assert any(c.start_indices == (2, 1) for c in first.system.connections)
    again = parse_ssd(parse_bytes(ssd_to_xml(first), "written.ssd"), None)
    assert again.system == first.system
