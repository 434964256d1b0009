"""Aliases: another name for one variable (FMI 3.0 ``<Alias>``, FMI 2.0 alias sets) is that variable.

FMI 3.0: ``support.alias_fmus.build_gain3_aliased``, Gain3 (y[i] = k[i] u[i] + bias, ``gain3.c``, n = 3) with the
aliases gains (of k), uu (of u), yy (of y) and offset (of bias). Two instances, a then b, with a's start value
gains[2] = 5 (through the alias) and the connections a.yy[3] -> b.offset, a.y[2] -> b.u[1], a.y[1] -> b.uu[2].
Every y is static in time, so at every row (the modelDescription's k = 1 2 3, u = 0.25 0.5 0.75, bias 0):

    a.y = (1 * 0.25, 5 * 0.5, 3 * 0.75) = (0.25, 2.5, 2.25)
    b.u = (a.y[2], a.y[1], 0.75) = (2.5, 0.25, 0.75),  b.bias = a.yy[3] = 2.25
    b.y = (2.5 + 2.25, 2 * 0.25 + 2.25, 3 * 0.75 + 2.25) = (4.75, 2.75, 4.5)

every value a binary fraction, so exact (difference 0). b.u[1] and b.uu[2] set one array, which FMI 3.0 sets whole
from the adapter's one copy of it (``fmu3._bind_element``): a copy per name would set one of them back to its
start value. An alias's elements are the base's (same value references), so a resized array's start values are
complete when each element is given once, by either name.

FMI 2.0: ``support.alias_fmus.alias_fmi2``, MiniGain (y = gain u, computed in ``do_step``) with u_alias and y_alias
on u's and y's value references. g1 (gain 3, start u_alias = 1.5) -> g1.y_alias -> g2.u_alias (gain 2), Gauss-Seidel
without extrapolation: row 0 holds y = 0 (no step yet), every later row g1.y = 4.5, g2.y = 9.
"""

from __future__ import annotations

import csv
from pathlib import Path
from types import SimpleNamespace
from typing import Dict, List

import pytest

from cargo_cosim.cli import run_ssp_main
from cargo_cosim.errors import SspConnectionError, SspError
from cargo_cosim.master import Extrapolation, SimulationSettings, simulate
from cargo_cosim.master.component import Causality, Variability, VariableInfo
from cargo_cosim.master.fmu3 import Fmu3Component
from cargo_cosim.master.validate import default_record
from cargo_cosim.ssp import load_system
from cargo_cosim.ssp.flat import DefaultExperiment, FlatComponent, FlatConnection, FlatSystem, VariableType
from cargo_cosim.ssp.fmuinfo import read_fmu_info

from support.alias_fmus import alias_fmi2, build_gain3_aliased
from support.mini_systems import ref

STEP_S, STOP_S = 0.1, 0.3
CONNECTIONS = (("a.yy[3]", "b.offset"), ("a.y[2]", "b.u[1]"), ("a.y[1]", "b.uu[2]"))
CLOSED_FORM = {"a.y[1]": 0.25, "a.y[2]": 2.5, "a.y[3]": 2.25, "b.y[1]": 4.75, "b.y[2]": 2.75, "b.y[3]": 4.5}


@pytest.fixture(scope="module")
def gain3_aliased(tmp_path_factory) -> Path:
    return build_gain3_aliased(tmp_path_factory.mktemp("gain3_aliased"))


@pytest.fixture(scope="module")
def mini_gain_aliased(mini_fmus, tmp_path_factory) -> Path:
    return alias_fmi2(mini_fmus["MiniGain"], tmp_path_factory.mktemp("mini_alias") / "MiniGainAlias.fmu")


def _gains(fmu: Path, connections=CONNECTIONS, a_starts=None, b_starts=None) -> FlatSystem:
    comps = (FlatComponent("a", fmu, {"gains[2]": 5.0} if a_starts is None else a_starts),
             FlatComponent("b", fmu, b_starts or {}))
    conns = tuple(FlatConnection(ref(s), ref(t)) for s, t in connections)
    return FlatSystem("gains", comps, conns, DefaultExperiment(0.0, STOP_S, STEP_S))


def _one_line(exc: pytest.ExceptionInfo) -> str:
    text = str(exc.value)
    assert "\n" not in text
    return text


def test_the_aliased_gain3s_only_validation_problem_is_fmpys_alias_quirk(gain3_aliased: Path) -> None:
    from fmpy.validation import validate_fmu

    # FMPy 0.3.32 counts the output alias yy as a variable of its own; FMI 3.0 (section 2.4.7.1) does not, and
    # lists none in ModelStructure (support.alias_fmus)
    assert validate_fmu(str(gain3_aliased)) == [
        "ModelStructure/InitialUnknowns does not contain the expected set of variables. Expected {blob_out, "
        "blob_sum, label_out, y, yy} but was {blob_out, blob_sum, label_out, y}."]


def test_an_alias_has_its_variables_kind_and_value_references(gain3_aliased: Path) -> None:
    variables = read_fmu_info(gain3_aliased).variables  # what the SSP connector check sees
    for alias, base in (("offset", "bias"), ("yy", "y"), ("yy[3]", "y[3]"), ("uu[2]", "u[2]"), ("gains", "k")):
        mine, its = variables[alias], variables[base]
        assert mine.alias_of == base and its.alias_of is None
        assert (mine.type, mine.fmi_type, mine.causality, mine.variability, mine.unit, mine.value_reference,
                mine.shape) == (its.type, its.fmi_type, its.causality, its.variability, its.unit,
                                its.value_reference, its.shape)
    component = Fmu3Component("a", gain3_aliased).variables  # the master's: an element's value reference is the base's
    for i in (1, 2, 3):
        assert component[f"yy[{i}]"].value_reference == component[f"y[{i}]"].value_reference
        assert component[f"yy[{i}]"].alias_of == f"y[{i}]"
    assert component["offset"].value_reference == component["bias"].value_reference == 5


def _assert_rows(names, values, expected: Dict[str, float], rows: int = 4) -> None:
    for name, value in expected.items():
        column = [row[names.index(name)] for row in values]
        assert len(column) == rows and all(v == value for v in column), (name, column, value)


def test_connections_and_start_values_through_aliases_give_the_closed_form(gain3_aliased: Path) -> None:
    result = simulate(_gains(gain3_aliased), SimulationSettings())
    assert result.failure is None
    _assert_rows(list(result.names), result.values, CLOSED_FORM)  # difference 0 at every row (module doc)
    # the default record: each value once, under its variable's own name
    assert len(set(result.names)) == len(result.names)
    assert [n for n in result.names if n.split(".")[1].startswith(("yy", "uu", "gains", "offset"))] == []
    assert [n for n in result.names if n.startswith("a.y")] == ["a.y[1]", "a.y[2]", "a.y[3]"]
    # an alias asked for by name is recorded, with the base's values
    asked = simulate(_gains(gain3_aliased), SimulationSettings(record=("a.yy[3]", "a.y[3]", "b.y[1]")))
    assert asked.names == ("a.yy[3]", "a.y[3]", "b.y[1]")
    _assert_rows(list(asked.names), asked.values, {"a.yy[3]": 2.25, "a.y[3]": 2.25, "b.y[1]": 4.75})


@pytest.mark.parametrize("second, says", [
    (("a.y[1]", "b.bias"), "connections a.yy[3] -> b.offset and a.y[1] -> b.bias set one input: b.offset and "
                           "b.bias are aliases of one variable (b.bias), which takes one source"),
    (("a.y[3]", "b.u[2]"), "connections a.y[1] -> b.uu[2] and a.y[3] -> b.u[2] set one input: b.uu[2] and "
                           "b.u[2] are aliases of one variable (b.u[2]), which takes one source"),
], ids=["scalar", "array-element"])
def test_two_sources_through_an_alias_are_refused_in_one_line(second, says: str, gain3_aliased: Path) -> None:
    with pytest.raises(SspConnectionError) as exc:
        simulate(_gains(gain3_aliased, CONNECTIONS + (second,)), SimulationSettings())
    assert _one_line(exc) == f"1 connection problem(s): {says}"


def test_two_start_values_through_an_alias_must_agree(gain3_aliased: Path) -> None:
    with pytest.raises(SspError) as exc:
        simulate(_gains(gain3_aliased, a_starts={"gains[2]": 5.0, "k[2]": 4.0}), SimulationSettings())
    assert _one_line(exc) == ("component 'a': start values a.gains[2] = 5.0 and a.k[2] = 4.0 differ, but gains[2] "
                              "and k[2] are aliases of one variable (a.k[2]): give one value")
    same = simulate(_gains(gain3_aliased, a_starts={"gains[2]": 5.0, "k[2]": 5.0}), SimulationSettings())
    _assert_rows(list(same.names), same.values, CLOSED_FORM)  # one value through two names: accepted



def test_a_resized_array_takes_its_start_values_through_the_base_or_the_alias(gain3_aliased: Path) -> None:
    # n = 4: an array's start values are all its elements or none (fmu3: no fmi3Get before Initialization Mode);
    # the alias's elements are the base's, so 4 values, by either name, are all of them. y = k u, exact products
    k, u = (0.5, 1.5, 2.5, 3.5), (1.0, -2.0, 3.0, 0.25)
    expected = {f"a.y[{i + 1}]": k[i] * u[i] for i in range(4)}
    for names in (("k",) * 4, ("gains",) * 4, ("k", "gains", "k", "gains")):
        starts = {"n": 4, **{f"{name}[{i + 1}]": k[i] for i, name in enumerate(names)},
                  **{f"uu[{i + 1}]": u[i] for i in range(4)}}
        system = FlatSystem("one", (FlatComponent("a", gain3_aliased, starts),), (),
                            DefaultExperiment(0.0, STOP_S, STEP_S))
        result = simulate(system, SimulationSettings(record=tuple(expected)))
        _assert_rows(list(result.names), result.values, expected)
    with pytest.raises(SspError) as exc:
        Fmu3Component("a", gain3_aliased, None, {"n": 4, "k[1]": 1.0, "gains[2]": 2.0})
    assert "start values for k[1], k[2] but not for the other elements of the array 'k' (size 4" in _one_line(exc)

SSD = '''<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
    xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon" version="2.0" name="gains">
  <ssd:System name="gains">
    <ssd:Elements>
      <ssd:Component name="a" source="resources/Gain3.fmu"><ssd:Connectors>
        <ssd:Connector name="yy" kind="output"><ssc:Float64/><ssc:Dimension size="3"/></ssd:Connector>
        <ssd:Connector name="total" kind="local"><ssc:Float64/></ssd:Connector></ssd:Connectors></ssd:Component>
      <ssd:Component name="b" source="resources/Gain3.fmu"><ssd:Connectors>
        <ssd:Connector name="uu" kind="input"><ssc:Float64/><ssc:Dimension size="3"/></ssd:Connector>
        <ssd:Connector name="offset" kind="input"><ssc:Float64/></ssd:Connector>
        <ssd:Connector name="bias" kind="input"><ssc:Float64/></ssd:Connector></ssd:Connectors></ssd:Component>
    </ssd:Elements>
    <ssd:Connections>
      <ssd:Connection startElement="a" startConnector="yy" endElement="b" endConnector="uu"/>
      <ssd:Connection startElement="a" startConnector="total" endElement="b" endConnector="offset"/>{more}
    </ssd:Connections>
  </ssd:System>
  <ssd:DefaultExperiment startTime="0" stopTime="0.3"/>
</ssd:SystemStructureDescription>
'''


def _ssp(folder: Path, fmu: Path, more: str = "") -> Path:
    (folder / "resources").mkdir(parents=True)
    (folder / "resources" / "Gain3.fmu").write_bytes(fmu.read_bytes())
    (folder / "SystemStructure.ssd").write_text(SSD.format(more=more), encoding="utf-8")
    return folder


def test_run_ssp_connects_alias_connectors_and_records_each_value_once(gain3_aliased: Path, tmp_path: Path,
                                                                       capsys) -> None:
    # a.y = k u = (0.25, 1, 2.25), a.total = 3.5 -> b.bias; b.u = a.y: b.y[i] = k[i] a.y[i] + 3.5
    folder = _ssp(tmp_path / "s", gain3_aliased)
    out = tmp_path / "run.csv"
    assert run_ssp_main([str(folder), "--step-size", "0.1", "--output", str(out), "--quiet"]) == 0, \
        capsys.readouterr().err
    with out.open(newline="") as f:
        rows: List[List[str]] = list(csv.reader(f))
    header = rows[0]
    assert len(set(header)) == len(header) and not any(".yy" in h or ".uu" in h for h in header)
    expected = {"a.y[1]": 0.25, "a.y[2]": 1.0, "a.y[3]": 2.25, "b.y[1]": 3.75, "b.y[2]": 5.5, "b.y[3]": 10.25}
    for name, value in expected.items():
        assert [float(row[header.index(name)]) for row in rows[1:]] == [value] * 4, name  # exact
    asked = tmp_path / "asked.csv"
    assert run_ssp_main([str(folder), "--step-size", "0.1", "--output", str(asked), "--record", "a.yy[2],a.y[2]",
                         "--quiet"]) == 0
    with asked.open(newline="") as f:
        assert next(csv.reader(f)) == ["time", "a.yy[2]", "a.y[2]"]


@pytest.mark.parametrize("more, options, says", [
    ('\n      <ssd:Connection startElement="a" startConnector="total" endElement="b" endConnector="bias"/>', [],
     "connections a.total -> b.offset and a.total -> b.bias set one input: b.offset and b.bias are aliases of one "
     "variable (b.bias), which takes one source"),
    ("", ["--set", "a.bias=1.0", "--set", "a.offset=2.0"],
     "component 'a': start values a.bias = 1.0 and a.offset = 2.0 differ, but bias and offset are aliases of one "
     "variable (a.bias): give one value"),
], ids=["two-sources", "two-start-values"])
def test_run_ssp_exits_2_with_one_line_for_one_variable_set_twice_through_an_alias(
        more: str, options: List[str], says: str, gain3_aliased: Path, tmp_path: Path, capsys) -> None:
    code = run_ssp_main([str(_ssp(tmp_path / "s", gain3_aliased, more)), "--step-size", "0.1", "--quiet", *options])
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert code == 2 and len(lines) == 1 and "Traceback" not in err, err
    assert lines[0].endswith(says), lines[0]



def test_the_ssp_loader_refuses_two_sources_through_an_alias_before_any_fmu_runs(gain3_aliased: Path,
                                                                                 tmp_path: Path) -> None:
    more = '\n      <ssd:Connection startElement="a" startConnector="total" endElement="b" endConnector="bias"/>'
    folder = _ssp(tmp_path / "s", gain3_aliased, more)
    with pytest.raises(SspError) as exc:
        load_system(folder)
    assert _one_line(exc).endswith(
        f"{folder / 'SystemStructure.ssd'}: connections a.total -> b.offset and a.total -> b.bias set one input: "
        "b.offset and b.bias are aliases of one variable (b.bias), which takes one source")

# -- FMI 2.0 alias sets -------------------------------------------------------------------------------------------
def test_the_fmi2_alias_set_adds_no_validation_problem(mini_fmus, mini_gain_aliased: Path) -> None:
    from fmpy.validation import validate_fmu

    # pythonfmu writes no InitialUnknowns (FMPy's one problem with MiniGain); the aliases add y_alias to the
    # outputs it expects there and nothing else
    plain = validate_fmu(str(mini_fmus["MiniGain"]))
    assert plain == ["ModelStructure/InitialUnknowns does not contain the expected set of variables. Expected "
                     "{b_out, n_out, y} but was {}."]
    assert validate_fmu(str(mini_gain_aliased)) == [plain[0].replace("n_out, y}", "n_out, y, y_alias}")]
    variables = read_fmu_info(mini_gain_aliased).variables
    assert (variables["u_alias"].alias_of, variables["y_alias"].alias_of) == ("u", "y")
    assert variables["y_alias"].value_reference == variables["y"].value_reference == 3



def test_an_output_in_the_alias_set_of_a_local_is_still_recorded_by_default() -> None:
    # FMI 2.0 exporters put an output in the alias set of an internal variable listed before it: the value is
    # recorded once, under the output's name (the local is no output)
    def variable(name: str, causality: Causality, alias_of=None) -> VariableInfo:
        return VariableInfo(name, 7, VariableType.REAL, causality, Variability.CONTINUOUS, alias_of=alias_of)

    component = SimpleNamespace(name="c", variables={
        "x": variable("x", Causality.LOCAL), "y": variable("y", Causality.OUTPUT, "x"),
        "y2": variable("y2", Causality.OUTPUT, "x"), "z": variable("z", Causality.OUTPUT)})
    assert [e.info.name for e in default_record([component])] == ["y", "z"]

def _minis(fmu: Path, connections, g1_starts=None) -> FlatSystem:
    comps = (FlatComponent("g1", fmu, g1_starts or {"gain": 3.0, "u_alias": 1.5}),
             FlatComponent("g2", fmu, {"gain": 2.0}))
    conns = tuple(FlatConnection(ref(s), ref(t)) for s, t in connections)
    return FlatSystem("minis", comps, conns, DefaultExperiment(0.0, STOP_S, STEP_S))


def test_an_fmi2_alias_set_is_recorded_once_and_connects_by_either_name(mini_gain_aliased: Path) -> None:
    settings = SimulationSettings(extrapolation=Extrapolation.NONE)
    result = simulate(_minis(mini_gain_aliased, [("g1.y_alias", "g2.u_alias")]), settings)
    assert result.names == ("g1.y", "g1.n_out", "g1.b_out", "g2.y", "g2.n_out", "g2.b_out")  # no y_alias
    assert list(result.values[:, 0]) == [0.0, 4.5, 4.5, 4.5] and list(result.values[:, 3]) == [0.0, 9.0, 9.0, 9.0]
    asked = simulate(_minis(mini_gain_aliased, [("g1.y_alias", "g2.u_alias")]),
                     SimulationSettings(extrapolation=Extrapolation.NONE, record=("g1.y_alias", "g1.y")))
    assert list(asked.values[:, 0]) == list(asked.values[:, 1]) == [0.0, 4.5, 4.5, 4.5]


def test_two_sources_or_two_start_values_through_an_fmi2_alias_set_are_refused(mini_gain_aliased: Path) -> None:
    with pytest.raises(SspConnectionError) as exc:
        simulate(_minis(mini_gain_aliased, [("g1.y", "g2.u"), ("g1.y_alias", "g2.u_alias")]), SimulationSettings())
    assert _one_line(exc) == ("1 connection problem(s): connections g1.y -> g2.u and g1.y_alias -> g2.u_alias set "
                              "one input: g2.u and g2.u_alias are aliases of one variable (g2.u), which takes one "
                              "source")
    with pytest.raises(SspError) as exc:
        simulate(_minis(mini_gain_aliased, [], {"u": 1.0, "u_alias": 2.0}), SimulationSettings())
    assert _one_line(exc) == ("component 'g1': start values g1.u = 1.0 and g1.u_alias = 2.0 differ, but u and "
                              "u_alias are aliases of one variable (g1.u): give one value")
