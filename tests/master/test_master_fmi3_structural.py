"""Structural parameters in SSP 2.0 and FMI 3.0: ``tests/support/Gain3`` (C) sizes k, u and y by its structural
parameter n (start 3); SSP 2.0 systems set n = 4 before initialization and connect the arrays at that size.

Gain3 computes y[i] = k[i] u[i] + bias and the local total = sum of k[i] u[i] (``gain3.c``). Two instances, g
then h, with g.y -> h.u and g.total (kind local) -> h.bias: every y is static in time, so at every row

    g.y[i] = kg[i] ug[i] + 0,   h.y[i] = kh[i] g.y[i] + g.total

with the C code's operations in the same order, so the run's values equal these doubles exactly (difference 0).
n = 4 comes (a) from a parameter set on each component, (b) from a system structuralParameter connector bound by
a parameter set, (c) from the constant m = 4 of a third instance c (SSP 2.0 "Element constant -> Element
structuralParameter"). FMPy's ``simulate_fmu`` on the same FMU with the same start values (n set in
Configuration Mode on an instance handed to it) gives the same numbers.
"""

from __future__ import annotations

import shutil
from pathlib import Path
from typing import Dict, List

import pytest

from cargo_cosim.cli import run_ssp_main
from cargo_cosim.errors import SspError
from cargo_cosim.master import SimulationSettings, simulate
from cargo_cosim.master.fmu3 import Fmu3Component
from cargo_cosim.ssp import load_system

from support.structural_reference import fmpy_with_structure

STEP_S, STOP_S = 0.1, 0.3
KG = (0.5, 1.5, 2.5, 3.5)
UG = (1.0, -2.0, 3.0, 0.25)
KH = (2.0, 4.0, 8.0, 16.0)

SSD = '''<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
    xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"
    xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" version="2.0" name="gains">
  <ssd:System name="gains">{system}
    <ssd:Elements>{elements}
    </ssd:Elements>
    <ssd:Connections>{connections}
    </ssd:Connections>
  </ssd:System>
  <ssd:DefaultExperiment startTime="0" stopTime="{stop}"/>
</ssd:SystemStructureDescription>
'''
GAIN_CONNECTORS = (
    '<ssd:Connector name="n" kind="structuralParameter"><ssc:UInt64/></ssd:Connector>'
    '<ssd:Connector name="k" kind="parameter"><ssc:Float64/><ssc:Dimension {size}/></ssd:Connector>'
    '<ssd:Connector name="u" kind="input"><ssc:Float64/><ssc:Dimension {size}/></ssd:Connector>'
    '<ssd:Connector name="y" kind="output"><ssc:Float64/><ssc:Dimension {size}/></ssd:Connector>'
    '<ssd:Connector name="bias" kind="input"><ssc:Float64/></ssd:Connector>'
    '<ssd:Connector name="total" kind="local"><ssc:Float64/></ssd:Connector>')
PAIRS = (("g", "y", "h", "u"), ("g", "total", "h", "bias"))


def _array(name: str, values) -> str:
    text = " ".join(repr(float(v)) for v in values)
    return (f'<ssv:Parameter name="{name}"><ssv:Float64 value="{text}"/>'
            f'<ssc:Dimension size="{len(values)}"/></ssv:Parameter>')


def _n(name: str, value: int) -> str:
    return f'<ssv:Parameter name="{name}"><ssv:UInt64 value="{value}"/></ssv:Parameter>'


def _binding(parameters: str) -> str:
    return ('<ssd:ParameterBindings><ssd:ParameterBinding><ssd:ParameterValues><ssv:ParameterSet version="2.0" '
            f'name="set"><ssv:Parameters>{parameters}</ssv:Parameters></ssv:ParameterSet></ssd:ParameterValues>'
            '</ssd:ParameterBinding></ssd:ParameterBindings>')


def _component(name: str, connectors: str, parameters: str = "") -> str:
    return (f'\n      <ssd:Component name="{name}" source="resources/Gain3.fmu"><ssd:Connectors>{connectors}'
            f'</ssd:Connectors>{_binding(parameters) if parameters else ""}</ssd:Component>')


def _connection(a: str, ca: str, b: str, cb: str) -> str:
    start = f'startElement="{a}" ' if a else ""
    end = f'endElement="{b}" ' if b else ""
    return f'\n      <ssd:Connection {start}startConnector="{ca}" {end}endConnector="{cb}"/>'


def _write(folder: Path, gain3: Path, source: str, system: str = "", elements: str = "",
           connections=PAIRS, size: str = 'sizeConnector="n"', g_params: str = "", h_params: str = "") -> Path:
    """An SSP 2.0 folder: components g and h (Gain3, their arrays sized by ``size``), ``source`` of n."""
    (folder / "resources").mkdir(parents=True)
    shutil.copy(gain3, folder / "resources" / "Gain3.fmu")
    connectors = GAIN_CONNECTORS.format(size=size)
    g_params = g_params or _array("k", KG) + _array("u", UG)
    h_params = h_params or _array("k", KH)
    if source == "component":
        g_params, h_params = _n("n", 4) + g_params, _n("n", 4) + h_params
    elif source == "system":
        system = ('\n    <ssd:Connectors><ssd:Connector name="N" kind="structuralParameter"><ssc:UInt64/>'
                  '</ssd:Connector></ssd:Connectors>' + _binding(_n("N", 4)) + system)
        connections = tuple(connections) + (("", "N", "g", "n"), ("", "N", "h", "n"))
    elif source == "constant":
        elements += _component("c", '<ssd:Connector name="m" kind="constant"><ssc:UInt64/></ssd:Connector>')
        connections = tuple(connections) + (("c", "m", "g", "n"), ("c", "m", "h", "n"))
    body = (_component("g", connectors, g_params) + _component("h", connectors, h_params) + elements)
    (folder / "SystemStructure.ssd").write_text(SSD.format(
        system=system, elements=body, connections="".join(_connection(*c) for c in connections), stop=STOP_S))
    return folder


def _closed_form(kg=KG, ug=UG, kh=KH) -> Dict[str, float]:
    """The values of every row (module doc), in the C code's order of operations."""
    gy = [k * u + 0.0 for k, u in zip(kg, ug)]
    total = 0.0
    for k, u in zip(kg, ug):
        total += k * u
    hy = [k * y + total for k, y in zip(kh, gy)]
    out = {f"g.y[{i + 1}]": v for i, v in enumerate(gy)}
    out.update({f"h.y[{i + 1}]": v for i, v in enumerate(hy)})
    return out


@pytest.mark.parametrize("source", ["component", "system", "constant"])
def test_n_set_before_initialization_resizes_the_arrays(source: str, gain3_fmu: Path, tmp_path: Path) -> None:
    system = load_system(_write(tmp_path / "s", gain3_fmu, source))
    g = system.component("g")
    assert g.start_values["n"] == 4 and g.start_values["k[4]"] == KG[3] and g.start_values["u[4]"] == UG[3]
    assert system.component("h").start_values["n"] == 4
    # the connection is one per element at the applied size: 4 of g.y -> h.u, and the local total -> h.bias
    assert sorted(f"{c.source} -> {c.target}" for c in system.connections) == sorted(
        [f"g.y[{i}] -> h.u[{i}]" for i in range(1, 5)] + ["g.total -> h.bias"])
    result = simulate(system, SimulationSettings(step_size_s=STEP_S, stop_time_s=STOP_S))
    _assert_rows(result, _closed_form())  # difference 0 at every row


def _assert_rows(result, expected: Dict[str, float], rows: int = 4) -> None:
    assert result.failure is None and set(expected) <= set(result.names)
    for name, value in expected.items():
        column = result.values[:, result.names.index(name)]
        assert len(column) == rows and all(v == value for v in column), (name, list(column), value)


def test_set_on_the_command_line_sizes_the_arrays_too(gain3_fmu: Path, tmp_path: Path) -> None:
    # --set n=5 beats the sets' n = 4; the sets' arrays have 5 elements, an element beyond 4 can be --set too
    kg, ug, kh = KG + (4.5,), UG + (-1.0,), KH + (32.0,)
    folder = _write(tmp_path / "s", gain3_fmu, "component", g_params=_array("k", kg) + _array("u", ug),
                    h_params=_array("k", kh))
    system = load_system(folder, overrides=["g.n=5", "h.n=5", "g.u[5]=-1.0"])
    assert len(system.connections) == 6  # 5 elements of y -> u, and total -> bias
    _assert_rows(simulate(system, SimulationSettings(step_size_s=STEP_S, stop_time_s=STOP_S)),
                 _closed_form(kg, ug, kh))
    four = _write(tmp_path / "t", gain3_fmu, "component")  # sets of 4 elements
    with pytest.raises(SspError, match=r"connection g.y -> h.u in system 'gains': array size mismatch 5 -> 4"):
        load_system(four, overrides=["g.n=5"])
    with pytest.raises(SspError, match=r"parameter 'k' -> g.k: array size mismatch: the parameter has dimensions 4, "
                                       r"the FMU variable 5"):
        load_system(four, overrides=["g.n=5", "h.n=5"])


def test_a_structural_parameter_in_a_subsystem_takes_the_value_bound_above(gain3_fmu: Path, tmp_path: Path) -> None:
    # root binding sub.N = 4 -> the subsystem's structuralParameter connector N -> g.n and h.n inside it
    folder = _write(tmp_path / "s", gain3_fmu, "system")
    text = (folder / "SystemStructure.ssd").read_text()
    inner_start, inner_end = text.index("<ssd:System name=\"gains\">"), text.index("</ssd:System>")
    inner = text[inner_start:inner_end].replace('<ssd:System name="gains">', '<ssd:System name="sub">')
    inner = inner.replace(_binding(_n("N", 4)), "")
    outer = ('<ssd:System name="gains">' + _binding(_n("sub.N", 4)) + "<ssd:Elements>" + inner
             + "</ssd:System></ssd:Elements>")
    (folder / "SystemStructure.ssd").write_text(text[:inner_start] + outer + text[inner_end:])
    system = load_system(folder)
    assert system.component("sub.g").start_values["n"] == 4 and system.component("sub.h").start_values["n"] == 4
    expected = {name.replace("g.", "sub.g.").replace("h.", "sub.h.") if name.startswith(("g.", "h.")) else name: v
                for name, v in _closed_form().items()}
    _assert_rows(simulate(system, SimulationSettings(step_size_s=STEP_S, stop_time_s=STOP_S)), expected)


def test_a_system_connector_sized_by_the_system_structural_parameter(gain3_fmu: Path, tmp_path: Path) -> None:
    # the system's output Y, sized by its structuralParameter N (bound to 4), takes g.y (4 elements)
    y = ('<ssd:Connector name="Y" kind="output"><ssc:Float64/><ssc:Dimension sizeConnector="N"/></ssd:Connector>'
         '</ssd:Connectors>')
    folder = _write(tmp_path / "s", gain3_fmu, "system", connections=PAIRS + (("g", "y", "", "Y"),))
    ssd = folder / "SystemStructure.ssd"
    ssd.write_text(ssd.read_text().replace("</ssd:Connectors>", y, 1))
    assert len(load_system(folder).connections) == 5
    ssd.write_text(ssd.read_text().replace(_binding(_n("N", 4)), ""))
    with pytest.raises(SspError) as exc:  # N unbound: no size for Y
        load_system(folder)
    assert "connector 'Y': ssc:Dimension sizeConnector='N': the system connector 'N' has no value" in _one_line(exc)


@pytest.mark.parametrize("connector, says", [
    ('<ssd:Connector name="n" kind="parameter">', "connector 'g.n': kind 'parameter' does not match the FMU "
     "variable's causality 'structuralParameter'"),
    ('<ssd:Connector name="bias" kind="constant">', "connector 'g.bias': kind 'constant' needs an FMU variable of "
     "variability 'constant', not 'continuous'"),
    ('<ssd:Connector name="total" kind="output">', "connector 'g.total': kind 'output' does not match the FMU "
     "variable's causality 'local'"),
], ids=["structural-as-parameter", "constant-on-a-continuous-input", "local-as-output"])
def test_a_kind_that_does_not_match_the_fmu_variable_is_refused(connector: str, says: str, gain3_fmu: Path,
                                                                tmp_path: Path) -> None:
    # fixed sizes: a sizeConnector naming n of kind parameter would be refused first, for that
    folder = _write(tmp_path / "s", gain3_fmu, "component", size='size="4"')
    ssd = folder / "SystemStructure.ssd"
    name = connector.split('"')[1]
    original = next(c for c in GAIN_CONNECTORS.split("</ssd:Connector>") if f'name="{name}"' in c)
    text = ssd.read_text()
    first = text.index(original.split(">")[0])
    ssd.write_text(text[:first] + connector + text[first + len(original.split(">")[0]) + 1:])
    with pytest.raises(SspError) as exc:
        load_system(folder)
    assert says in _one_line(exc)


def test_a_constant_feeds_an_input_as_its_start_value(gain3_fmu: Path, tmp_path: Path) -> None:
    # SSP 2.0 "Element constant -> Element input": c.half = 0.5 is h.bias's start value, not a run-time copy
    elements = _component("c", '<ssd:Connector name="half" kind="constant"><ssc:Float64/></ssd:Connector>')
    system = load_system(_write(tmp_path / "s", gain3_fmu, "component", elements=elements,
                                connections=(PAIRS[0], ("c", "half", "h", "bias"))))
    assert system.component("h").start_values["bias"] == 0.5
    assert all(c.source.component != "c" for c in system.connections)
    expected = {f"h.y[{i + 1}]": kh * (kg * ug + 0.0) + 0.5 for i, (kg, ug, kh) in enumerate(zip(KG, UG, KH))}
    _assert_rows(simulate(system, SimulationSettings(step_size_s=STEP_S, stop_time_s=STOP_S)), expected)


def test_gain3_is_a_valid_fmu(gain3_fmu: Path) -> None:
    from fmpy.validation import validate_fmu

    assert validate_fmu(str(gain3_fmu)) == []


@pytest.mark.parametrize("source", ["component", "system", "constant"])
def test_the_run_equals_fmpy_with_the_same_start_values(source: str, gain3_fmu: Path, tmp_path: Path) -> None:
    result = simulate(load_system(_write(tmp_path / "s", gain3_fmu, source)),
                      SimulationSettings(step_size_s=STEP_S, stop_time_s=STOP_S))
    # FMPy runs g and h one by one; h's inputs are g's (static) outputs
    g = fmpy_with_structure(gain3_fmu, {"n": 4}, {"k": list(KG), "u": list(UG)}, STOP_S, STEP_S, ["y", "total"])
    g_y, g_total = [float(v) for v in g["y"][-1]], float(g["total"][-1])
    h = fmpy_with_structure(gain3_fmu, {"n": 4}, {"k": list(KH), "u": g_y, "bias": g_total}, STOP_S, STEP_S, ["y"])
    assert len(g) == len(result.time_s) == 4
    for component, reference in (("g", g), ("h", h)):
        for i in range(4):
            ours = result.values[:, result.names.index(f"{component}.y[{i + 1}]")]
            assert list(ours) == [float(row[i]) for row in reference["y"]], (component, i)  # difference 0


def test_the_component_lists_its_elements_at_the_applied_size(gain3_fmu: Path) -> None:
    sized = Fmu3Component("g", gain3_fmu, None, {"n": 5})
    assert [name for name in sized.variables if name.startswith("u[")] == [f"u[{i}]" for i in range(1, 6)]
    with pytest.raises(SspError, match=r"component 'g' \(Gain3.fmu\): n = -1 sizes the array 'k': an array size "
                                       r"must be an integer >= 0"):
        Fmu3Component("g", gain3_fmu, None, {"n": -1})
    default = Fmu3Component("g", gain3_fmu)  # no structural value given: the modelDescription's n = 3
    assert [name for name in default.variables if name.startswith("y[")] == ["y[1]", "y[2]", "y[3]"]
    default.instantiate()
    try:
        with pytest.raises(SspError, match=r"structural parameter n = 4 differs from 3, the size its arrays"):
            default.set_start_values({"n": 4})
    finally:
        default.free()


def _one_line(exc: pytest.ExceptionInfo) -> str:
    text = str(exc.value)
    assert "\n" not in text
    return text


def test_a_time_varying_output_cannot_drive_a_structural_parameter(gain3_fmu: Path, tmp_path: Path) -> None:
    folder = _write(tmp_path / "s", gain3_fmu, "component", connections=PAIRS + (("h", "y", "g", "n"),))
    with pytest.raises(SspError) as exc:
        load_system(folder)
    assert "'h.y' (kind 'output') cannot drive the structural parameter 'g.n'" in _one_line(exc)
    assert "Configuration Mode" in str(exc.value)


def test_a_size_connector_naming_no_connector_is_refused(gain3_fmu: Path, tmp_path: Path) -> None:
    with pytest.raises(SspError) as exc:
        load_system(_write(tmp_path / "s", gain3_fmu, "component", size='sizeConnector="nn"'))
    text = _one_line(exc)
    assert "connector 'g.k': ssc:Dimension sizeConnector='nn' names no connector of 'g'" in text


def test_a_fixed_connector_size_that_the_structural_parameter_changes_is_refused(gain3_fmu: Path,
                                                                                 tmp_path: Path) -> None:
    with pytest.raises(SspError) as exc:
        load_system(_write(tmp_path / "s", gain3_fmu, "component", size='size="3"'))
    text = _one_line(exc)
    assert "connector 'g.u': array size mismatch: the connector has dimensions 3, the FMU variable 4" in text


def test_run_ssp_exits_2_with_one_line_for_a_size_mismatch(gain3_fmu: Path, tmp_path: Path, capsys) -> None:
    folder = _write(tmp_path / "s", gain3_fmu, "system", size='size="3"')
    code = run_ssp_main([str(folder), "--quiet"])
    out, err = capsys.readouterr()
    lines: List[str] = err.strip().splitlines()
    assert code == 2 and len(lines) == 1 and "Traceback" not in err, err
    assert "array size mismatch" in lines[0] and "the FMU variable 4" in lines[0]


def test_a_structural_value_outside_the_fmu_range_is_refused_before_any_array_is_sized(gain3_fmu: Path,
                                                                                      tmp_path: Path) -> None:
    folder = _write(tmp_path / "s", gain3_fmu, "", g_params=_n("n", 17) + _array("k", KG) + _array("u", UG))
    with pytest.raises(SspError) as exc:
        load_system(folder)
    assert "structural parameter g.n = 17 is above the FMU's maximum (allowed [1, 16])" in _one_line(exc)
