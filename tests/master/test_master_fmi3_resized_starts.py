"""The elements of a resized FMI 3.0 array that nobody sets keep the FMU's own values: ``tests/support/Gain3`` (C).

FMI 3.0 sets an array whole (``nValues`` = its size), so the master keeps a copy of the array and sets it with one
element changed. The modelDescription's start values of ``k`` and ``u`` are for n = 3; with n = 4 set in
Configuration Mode the master reads the array from the FMU once before its first set (Initialization Mode on), and
refuses start values for some but not all of its elements (they are set in the Instantiated state, where FMI 3.0
allows no ``fmi3Get``).

Expected values, from ``gain3.c``: every element up to N_MAX starts at k[i] = i, u[i] = i/4, label[i] = "L<i>" and
blob[i] = the byte i (so also the one n = 4 adds), bias = 0; y[i] = k[i] u[i] + bias, label_out[i] = label[i] + "!",
blob_out[i] = blob[i] with every byte + 1, blob_sum[i] = 1000 (bytes of blob[i]) + their sum (static, the same at
every row; Binary is not recorded, blob_sum shows blob). A Gain3 ``s`` (n = 3, k = 3 5 7) drives only element 1 of
g's inputs (``startIndices``/``endIndices``): s.y[1] = 3 * 0.25 + 0 = 0.75, so g.y[1] = k[1] * 0.75 + 0 and g.y[i] =
k[i] * i/4 + 0 for i = 2..4; g.label_out = "L1!!", "L2!", ...; g.blob_sum = 1002 (g.blob[1] = s.blob_out[1] = 02),
1002, 1003, ... The numbers are exact in binary, and the C code's operations give exactly these doubles
(difference 0). FMPy's ``simulate_fmu`` (``support.structural_reference``) on Gain3 with n = 4 and u left alone
gives the FMU's own y[2..4] independently of the master.
"""

from __future__ import annotations

import shutil
from pathlib import Path
from typing import Dict, List, Sequence

import pytest

from cargo_cosim.cli import run_ssp_main
from cargo_cosim.errors import SspError
from cargo_cosim.master import SimulationSettings, simulate
from cargo_cosim.ssp import load_system

from support.structural_reference import fmpy_with_structure

STEP_S, STOP_S, ROWS = 0.1, 0.3, 4
S_K = (3.0, 5.0, 7.0)
S_Y1 = S_K[0] * 0.25 + 0.0  # s.y[1] = k[1] u[1] + bias with s's default u[1] = 1/4

SSD = '''<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
    xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"
    xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" version="2.0" name="resized">
  <ssd:System name="resized">
    <ssd:Elements>
      <ssd:Component name="s" source="resources/Gain3.fmu"><ssd:Connectors>
        <ssd:Connector name="k" kind="parameter"><ssc:Float64/><ssc:Dimension size="3"/></ssd:Connector>
        <ssd:Connector name="y" kind="output"><ssc:Float64/><ssc:Dimension size="3"/></ssd:Connector>
        <ssd:Connector name="label_out" kind="output"><ssc:String/><ssc:Dimension size="3"/></ssd:Connector>
        <ssd:Connector name="blob_out" kind="output"><ssc:Binary/><ssc:Dimension size="3"/></ssd:Connector>
      </ssd:Connectors>{s_binding}</ssd:Component>
      <ssd:Component name="g" source="resources/Gain3.fmu"><ssd:Connectors>
        <ssd:Connector name="n" kind="structuralParameter"><ssc:UInt64/></ssd:Connector>
        <ssd:Connector name="k" kind="parameter"><ssc:Float64/><ssc:Dimension sizeConnector="n"/></ssd:Connector>
        <ssd:Connector name="u" kind="input"><ssc:Float64/><ssc:Dimension sizeConnector="n"/></ssd:Connector>
        <ssd:Connector name="y" kind="output"><ssc:Float64/><ssc:Dimension sizeConnector="n"/></ssd:Connector>
        <ssd:Connector name="label" kind="input"><ssc:String/><ssc:Dimension sizeConnector="n"/></ssd:Connector>
        <ssd:Connector name="label_out" kind="output"><ssc:String/><ssc:Dimension sizeConnector="n"/></ssd:Connector>
        <ssd:Connector name="blob" kind="input"><ssc:Binary/><ssc:Dimension sizeConnector="n"/></ssd:Connector>
        <ssd:Connector name="blob_out" kind="output"><ssc:Binary/><ssc:Dimension sizeConnector="n"/></ssd:Connector>
      </ssd:Connectors>{g_binding}</ssd:Component>
    </ssd:Elements>
    <ssd:Connections>
      <ssd:Connection startElement="s" startConnector="y" startIndices="1" endElement="g" endConnector="u"
          endIndices="1"/>
      <ssd:Connection startElement="s" startConnector="label_out" startIndices="1" endElement="g"
          endConnector="label" endIndices="1"/>
      <ssd:Connection startElement="s" startConnector="blob_out" startIndices="1" endElement="g"
          endConnector="blob" endIndices="1"/>
    </ssd:Connections>
  </ssd:System>
  <ssd:DefaultExperiment startTime="0" stopTime="{stop}"/>
</ssd:SystemStructureDescription>
'''


def _parameters(values: Dict[str, Sequence[float]], n: int = 0) -> str:
    """A parameter set binding: n (if not 0), then each name's values (an array, or one element as ``k[1]``)."""
    text = f'<ssv:Parameter name="n"><ssv:UInt64 value="{n}"/></ssv:Parameter>' if n else ""
    for name, numbers in values.items():
        dimension = "" if "[" in name else f'<ssc:Dimension size="{len(numbers)}"/>'
        text += (f'<ssv:Parameter name="{name}"><ssv:Float64 value="{" ".join(repr(float(v)) for v in numbers)}"/>'
                 f'{dimension}</ssv:Parameter>')
    return ('<ssd:ParameterBindings><ssd:ParameterBinding><ssd:ParameterValues><ssv:ParameterSet version="2.0" '
            f'name="set"><ssv:Parameters>{text}</ssv:Parameters></ssv:ParameterSet></ssd:ParameterValues>'
            '</ssd:ParameterBinding></ssd:ParameterBindings>') if text else ""


def _write(folder: Path, gain3: Path, g_binding: str) -> Path:
    (folder / "resources").mkdir(parents=True)
    shutil.copy(gain3, folder / "resources" / "Gain3.fmu")
    (folder / "SystemStructure.ssd").write_text(SSD.format(
        s_binding=_parameters({"k": S_K}), g_binding=g_binding, stop=STOP_S))
    return folder


def _g_outputs(folder: Path) -> Dict[str, List[List[object]]]:
    """g.y, g.label_out and g.blob_sum: per element 1..n, its value at every row of the run of ``folder``."""
    result = simulate(load_system(folder), SimulationSettings(step_size_s=STEP_S, stop_time_s=STOP_S))
    assert result.failure is None and len(result.time_s) == ROWS
    out: Dict[str, List[List[object]]] = {}
    for array in ("y", "label_out", "blob_sum"):
        prefix = f"g.{array}["
        columns = sorted((c for c in result.names if c.startswith(prefix)), key=lambda c: int(c[len(prefix):-1]))
        out[array] = [list(result.column(name)) for name in columns]
    return out


def _texts(n: int) -> Dict[str, List[List[object]]]:
    """g.label_out and g.blob_sum at every row (module doc): element 1 through s, the others g's own defaults."""
    labels = ["L1!!"] + [f"L{i}!" for i in range(2, n + 1)]
    sums = [1000.0 + 2] + [1000.0 + i for i in range(2, n + 1)]
    return {"label_out": [[v] * ROWS for v in labels], "blob_sum": [[v] * ROWS for v in sums]}


def _fmu_own_y(gain3: Path, n: int, start_values: Dict[str, List[float]]) -> List[List[float]]:
    """y[1..n] per row of FMPy's simulate_fmu on Gain3 alone, u left at the FMU's own values."""
    rows = fmpy_with_structure(gain3, {"n": n}, start_values, STOP_S, STEP_S, ["y"])["y"]
    assert len(rows) == ROWS
    return [[float(row[i]) for row in rows] for i in range(n)]


@pytest.mark.parametrize("k", [None, (0.5, 1.5, 2.5, 3.5)], ids=["k-default", "k-all-four-given"])
def test_the_elements_nobody_drives_keep_the_fmus_values(k, gain3_fmu: Path, tmp_path: Path) -> None:
    # n = 4: u's modelDescription start values (3 of them) are for n = 3; only u[1] is connected
    folder = _write(tmp_path / "s", gain3_fmu, _parameters({"k": k} if k else {}, n=4))
    gains = k or (1.0, 2.0, 3.0, 4.0)  # gain3.c's defaults k[i] = i
    expected = [gains[0] * S_Y1 + 0.0] + [gains[i] * (0.25 * (i + 1)) + 0.0 for i in range(1, 4)]
    outputs = _g_outputs(folder)
    ours = outputs.pop("y")
    assert ours == [[value] * ROWS for value in expected]  # difference 0; with zeros for u[2..4], y[2..4] = 0
    reference = _fmu_own_y(gain3_fmu, 4, {"k": list(k)} if k else {})
    assert ours[1:] == reference[1:]  # difference 0 to FMPy for the elements nobody drives
    assert outputs == _texts(4)  # with empty values for label[2..4], blob[2..4]: "!" and 0


def test_start_values_for_some_elements_of_a_resized_array_are_refused(gain3_fmu: Path, tmp_path: Path,
                                                                      capsys) -> None:
    folder = _write(tmp_path / "s", gain3_fmu, _parameters({"k[1]": [10.0]}, n=4))
    with pytest.raises(SspError) as exc:
        simulate(load_system(folder), SimulationSettings(step_size_s=STEP_S, stop_time_s=STOP_S))
    text = str(exc.value)
    assert "\n" not in text
    assert text.startswith("component 'g' (Gain3.fmu): start values for k[1] but not for the other elements of the "
                           "array 'k' (size 4, set by the structural parameter n = 4)"), text
    code = run_ssp_main([str(folder), "--quiet"])
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert code == 2 and len(lines) == 1 and "Traceback" not in err, err
    assert "start values for k[1] but not for the other elements of the array 'k' (size 4" in lines[0]


@pytest.mark.parametrize("n", [0, 3], ids=["n-unset", "n-3-as-declared"])
def test_partial_start_values_of_an_array_that_was_not_resized_keep_the_declared_starts(
        n: int, gain3_fmu: Path, tmp_path: Path) -> None:
    # n = 3 is the size k's start values "1 2 3" are written for: only k[1] is given, k[2], k[3] stay 2 and 3
    folder = _write(tmp_path / "s", gain3_fmu, _parameters({"k[1]": [10.0]}, n=n))
    outputs = _g_outputs(folder)
    ours = outputs.pop("y")
    expected = [10.0 * S_Y1 + 0.0, 2.0 * 0.5 + 0.0, 3.0 * 0.75 + 0.0]  # u[1] from s, u[2], u[3] their starts
    assert ours == [[value] * ROWS for value in expected]  # difference 0
    assert outputs == _texts(3)
    assert ours[1:] == _fmu_own_y(gain3_fmu, 3, {"k": [10.0, 2.0, 3.0]})[1:]  # FMPy with k set whole
