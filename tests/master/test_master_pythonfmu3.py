"""run_ssp's engine on FMI 3.0 FMUs whose binary nobody here wrote: models of ours
(``tests/support/pythonfmu3_models``, after the Modelica Reference FMUs Feedthrough, BouncingBall and Stair, and
a gain sized by a structural parameter) exported by the third-party tool pythonfmu3 0.3.4, whose prebuilt C++
co-simulation library (cppfmu) is the FMI 3.0 side. It stands in for issue 13's check on the Reference FMUs
themselves, which cannot be built here (no allowed channel ships their sources).

Each FMU alone in an SSP 2.0 system equals ``fmpy.simulate_fmu`` on the same FMU with the same start values,
value for value (difference 0: the same computation, the same step, inputs held over the step). Connected (Stair
and BouncingBall into a Feedthrough a, chained into a Feedthrough b by whole-array, element (``startIndices``/
``endIndices``) and scalar connections of every type) the values follow from the direct feedthrough (an output is
its input at the moment it is read) and the master's semantics (``cargo_cosim.master.engine``): with rows EXACT
(the default) a row holds a's outputs read after a's inputs of that row's time are set, while b is fed a's coupling
value, read when a stepped; with rows STALE every output as its coupling read. At row k, source(j) the source's
row j of its own run alone (j clamped at 0: initialization propagates the start values):

    Gauss-Seidel (stair, ball, a, b), EXACT or STALE:  a.x_out = b.x_out = source(k)
    Jacobi, EXACT:  a.x_out = source(k),      b.x_out = source(k - 1)
    Jacobi, STALE:  a.x_out = source(k - 1),  b.x_out = source(k - 2)

except in the last row, at Stair's end, where the components after Stair in the step hold their row before.

What pythonfmu3 0.3.4 gets wrong is documented by strict xfails at the end.
"""

from __future__ import annotations

import csv
import math
import shutil
import subprocess
import sys
from pathlib import Path
from typing import Dict, Mapping

import numpy as np
import pytest

from cargo_cosim.cli import run_ssp_main
from cargo_cosim.master import Algorithm, Extrapolation, FeedthroughRows, LoopBackend, SimulationSettings, simulate
from cargo_cosim.ssp import load_system

# dyadic: t_k = k h is exact, so FMPy's step t_k+1 - t_k is h exactly, as the master's is (with h = 0.1 the two
# hosts pass steps an ulp apart, and BouncingBall's results differ in the last bits)
STEP_S = 0.125
LOOPS = pytest.mark.parametrize("loop", [LoopBackend.PYTHON, LoopBackend.AUTO], ids=["python", "auto"])
ALGORITHMS = pytest.mark.parametrize("algorithm", [Algorithm.GAUSS_SEIDEL, Algorithm.JACOBI],
                                     ids=["gauss-seidel", "jacobi"])

SSD = '''<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
    xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"
    xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" version="2.0" name="pythonfmu3">
  <ssd:System name="pythonfmu3">
    <ssd:Elements>{elements}
    </ssd:Elements>{connections}
  </ssd:System>
  <ssd:DefaultExperiment startTime="0" stopTime="{stop}"/>
</ssd:SystemStructureDescription>
'''
# Feedthrough's variables: (name stem, SSP type, array size or 0); each has <stem>_in and <stem>_out
FEEDTHROUGH = (("float64", "Float64", 0), ("int32", "Int32", 0), ("int64", "Int64", 0), ("uint64", "UInt64", 0),
               ("boolean", "Boolean", 0), ("string", "String", 0), ("float64_array", "Float64", 3),
               ("int32_array", "Int32", 2), ("int64_array", "Int64", 2), ("uint64_array", "UInt64", 2),
               ("boolean_array", "Boolean", 2))
# start values unlike the model's own, beyond 2^53 for Int64 and 2^63 for UInt64 (scalars; FMPy's recorder rounds
# UInt64 array elements of 2^63 and above through float64, so the array stays below 2^63 for the comparison)
STARTS: Dict[str, object] = {
    "float64_in": -0.1, "int32_in": 2**31 - 1, "int64_in": 2**62 + 1, "uint64_in": 2**64 - 1, "boolean_in": False,
    "string_in": "Grüße, \"SSP\"", "float64_array_in": [1e-300, 2.5, -7.125], "int32_array_in": [-(2**31), 9],
    "int64_array_in": [-(2**63), 2**53 + 1], "uint64_array_in": [2**62 + 3, 0], "boolean_array_in": [False, True]}


def _text(value: object) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    return str(value)


def _parameter(name: str, kind: str, value: object) -> str:
    if isinstance(value, list):
        return (f'<ssv:Parameter name="{name}"><ssv:{kind} value="{" ".join(_text(v) for v in value)}"/>'
                f'<ssc:Dimension size="{len(value)}"/></ssv:Parameter>')
    text = _text(value).replace("&", "&amp;").replace('"', "&quot;")
    return f'<ssv:Parameter name="{name}"><ssv:{kind} value="{text}"/></ssv:Parameter>'


def _bindings(parameters: str) -> str:
    return ('<ssd:ParameterBindings><ssd:ParameterBinding><ssd:ParameterValues><ssv:ParameterSet version="2.0" '
            f'name="starts"><ssv:Parameters>{parameters}</ssv:Parameters></ssv:ParameterSet></ssd:ParameterValues>'
            '</ssd:ParameterBinding></ssd:ParameterBindings>')


def _connector(name: str, kind: str, ssp_type: str, size: int = 0) -> str:
    dimension = f'<ssc:Dimension size="{size}"/>' if size else ""
    return f'<ssd:Connector name="{name}" kind="{kind}"><ssc:{ssp_type}/>{dimension}</ssd:Connector>'


FEEDTHROUGH_CONNECTORS = "".join(_connector(f"{stem}_{end}", kind, ssp_type, size)
                                 for stem, ssp_type, size in FEEDTHROUGH
                                 for end, kind in (("in", "input"), ("out", "output")))
STARTS_XML = "".join(_parameter(f"{stem}_in", ssp_type, STARTS[f"{stem}_in"]) for stem, ssp_type, _ in FEEDTHROUGH)


def _component(name: str, fmu: str, connectors: str = "", parameters: str = "") -> str:
    connectors = f"<ssd:Connectors>{connectors}</ssd:Connectors>" if connectors else ""
    return (f'\n      <ssd:Component name="{name}" source="resources/{fmu}.fmu">{connectors}'
            f'{_bindings(parameters) if parameters else ""}</ssd:Component>')


def _link(start: str, end: str, start_indices: str = "", end_indices: str = "") -> str:
    (start_element, start_connector), (end_element, end_connector) = start.split("."), end.split(".")
    indices = (f' startIndices="{start_indices}"' if start_indices else "") + (
        f' endIndices="{end_indices}"' if end_indices else "")
    return (f'\n      <ssd:Connection startElement="{start_element}" startConnector="{start_connector}" '
            f'endElement="{end_element}" endConnector="{end_connector}"{indices}/>')


def _system(folder: Path, fmus: Mapping[str, Path], elements: str, connections: str = "",
            stop_s: float = 1.0) -> Path:
    (folder / "resources").mkdir(parents=True)
    for name, fmu in fmus.items():
        shutil.copy(fmu, folder / "resources" / f"{name}.fmu")
    if connections:
        connections = f"\n    <ssd:Connections>{connections}\n    </ssd:Connections>"
    (folder / "SystemStructure.ssd").write_text(SSD.format(elements=elements, connections=connections,
                                                           stop=stop_s), encoding="utf-8")
    return folder


def _fmpy(fmu: Path, stop_s: float, start_values: Mapping[str, object] = (), output=None):
    from fmpy import simulate_fmu

    return simulate_fmu(str(fmu), step_size=STEP_S, output_interval=STEP_S, stop_time=stop_s,
                        start_values=dict(start_values), output=output)


def _run(folder: Path, loop: LoopBackend, algorithm: Algorithm = Algorithm.GAUSS_SEIDEL, overrides=(),
         rows: FeedthroughRows = FeedthroughRows.EXACT):
    # inputs held over the step (no extrapolation), as FMPy and the closed forms have them
    result = simulate(load_system(folder, overrides=list(overrides)),
                      SimulationSettings(step_size_s=STEP_S, algorithm=algorithm, loop=loop,
                                         extrapolation=Extrapolation.NONE, feedthrough_rows=rows))
    assert result.error is None, result.error
    return result


@pytest.mark.parametrize("model", ["Feedthrough", "BouncingBall", "Stair", "Gain", "ArrayInput"])
def test_the_pythonfmu3_fmus_are_valid_fmi3_fmus_of_its_binary(pythonfmu3_fmus, model) -> None:
    from fmpy import read_model_description
    from fmpy.validation import validate_fmu

    assert validate_fmu(str(pythonfmu3_fmus[model])) == []
    description = read_model_description(str(pythonfmu3_fmus[model]))
    assert description.fmiVersion == "3.0" and description.generationTool == "PythonFMU3 0.3.4"


def _feedthrough_alone(folder: Path, fmus) -> Path:
    return _system(folder, {"Feedthrough": fmus["Feedthrough"]},
                   _component("f", "Feedthrough", FEEDTHROUGH_CONNECTORS, STARTS_XML), stop_s=0.5)


@LOOPS
def test_feedthrough_alone_equals_fmpy_for_every_type(pythonfmu3_fmus, tmp_path, loop) -> None:
    result = _run(_feedthrough_alone(tmp_path / "ft", pythonfmu3_fmus), loop)
    rows = _fmpy(pythonfmu3_fmus["Feedthrough"], 0.5, STARTS)
    assert len(rows) == 5
    np.testing.assert_array_equal(result.time_s, rows["time"])
    for stem, _, size in FEEDTHROUGH:
        if stem == "string":  # FMPy records no String
            continue
        names = [f"f.{stem}_out[{i}]" for i in range(1, size + 1)] if size else [f"f.{stem}_out"]
        ours = np.stack([result.column(n) for n in names], axis=1) if size else result.column(names[0])
        np.testing.assert_array_equal(ours, rows[f"{stem}_out"], err_msg=stem)
        assert ours.dtype == rows[f"{stem}_out"].dtype or stem.startswith("int32"), (stem, ours.dtype)
    # exact beyond the doubles, and the text FMPy does not record
    assert list(result.column("f.int64_out")) == [2**62 + 1] * 5
    assert list(result.column("f.uint64_out")) == [2**64 - 1] * 5
    assert list(result.column("f.int64_array_out[1]")) == [-(2**63)] * 5
    assert list(result.column("f.string_out")) == [STARTS["string_in"]] * 5


# the connected system: Stair and BouncingBall feed Feedthrough a, chained into Feedthrough b
CHAIN = (
    _link("stair.counter", "a.int32_in") + _link("ball.h", "a.float64_in")
    + _link("ball.v", "a.float64_array_in", end_indices="2")  # a.float64_array_in[1] and [3] keep their starts
    + "".join(_link(f"a.{stem}_out", f"b.{stem}_in") for stem, _, size in FEEDTHROUGH
              if stem not in ("int64", "int64_array"))
    + _link("a.int64_array_out", "b.int64_in", start_indices="2")  # one element to a scalar: 2^53 + 1
    + _link("a.int64_out", "b.int64_array_in", end_indices="1"))  # a scalar to one element; [2] keeps its start
A_STARTS = {k: v for k, v in STARTS.items() if k not in ("int32_in", "float64_in")}


def _chain(folder: Path, fmus, stop_s: float) -> Path:
    a_starts = "".join(_parameter(f"{stem}_in", ssp_type, STARTS[f"{stem}_in"]) for stem, ssp_type, _ in FEEDTHROUGH
                       if f"{stem}_in" in A_STARTS)
    elements = (_component("stair", "Stair", _connector("counter", "output", "Int32"))
                + _component("ball", "BouncingBall", _connector("h", "output", "Float64")
                             + _connector("v", "output", "Float64"))
                + _component("a", "Feedthrough", FEEDTHROUGH_CONNECTORS, a_starts)
                + _component("b", "Feedthrough", FEEDTHROUGH_CONNECTORS))
    return _system(folder, fmus, elements, CHAIN, stop_s)


def _delays(algorithm: Algorithm, rows: FeedthroughRows) -> tuple:
    """(a's, b's) delay in rows behind their sources (the module docstring's table)."""
    if algorithm is Algorithm.GAUSS_SEIDEL:
        return 0, 0
    return (0, 1) if rows is FeedthroughRows.EXACT else (1, 2)


@pytest.mark.parametrize("rows", [FeedthroughRows.EXACT, FeedthroughRows.STALE], ids=["exact", "stale"])
@ALGORITHMS
@LOOPS
def test_a_chain_of_feedthroughs_carries_stair_and_ball_with_the_algorithms_delay(pythonfmu3_fmus, tmp_path,
                                                                                  algorithm, loop, rows) -> None:
    result = _run(_chain(tmp_path / "chain", pythonfmu3_fmus, stop_s=12.0), loop, algorithm, rows=rows)
    stair = _fmpy(pythonfmu3_fmus["Stair"], 12.0)
    ball = _fmpy(pythonfmu3_fmus["BouncingBall"], 9.0)
    # Stair ends the run at t = 9 s (stop time 12 s), as it ends FMPy's: 73 rows, the last one at 9.0
    assert len(stair) == 73 and stair["time"][-1] == 9.0
    np.testing.assert_array_equal(result.time_s, stair["time"])
    assert result.terminated_by == "stair" and result.terminated_at_s == 9.0
    np.testing.assert_array_equal(result.column("stair.counter"), stair["counter"])
    np.testing.assert_array_equal(result.column("ball.h"), ball["h"])
    np.testing.assert_array_equal(result.column("ball.v"), ball["v"])

    # the last row, at Stair's end: the components after Stair in the step (ball, a, b) did not do that step, so
    # they hold their values of the row before (cargo_cosim.master.engine: "components earlier in the step have
    # completed the step"); the ball rests on the ground by then (h = v = 0 from t = 2.5 s), so FMPy's ball agrees
    k = np.minimum(np.arange(len(result.time_s)), len(result.time_s) - 2)
    a_delay, b_delay = _delays(algorithm, rows)
    for source, a_name, b_name in ((stair["counter"], "a.int32_out", "b.int32_out"),
                                   (ball["h"], "a.float64_out", "b.float64_out"),
                                   (ball["v"], "a.float64_array_out[2]", "b.float64_array_out[2]")):
        np.testing.assert_array_equal(result.column(a_name), source[np.maximum(k - a_delay, 0)], err_msg=a_name)
        np.testing.assert_array_equal(result.column(b_name), source[np.maximum(k - b_delay, 0)], err_msg=b_name)
    # the constant values: a's start values through a into b, exactly (Int64 beyond 2^53, UInt64 beyond 2^63)
    constant = {
        "b.int64_out": STARTS["int64_array_in"][1],  # a.int64_array_out[2] -> b.int64_in
        "b.int64_array_out[1]": STARTS["int64_in"],  # a.int64_out -> b.int64_array_in[1]
        "b.int64_array_out[2]": 2**53 + 3,  # not connected: b's own start value (feedthrough.py)
        "b.uint64_out": STARTS["uint64_in"], "b.boolean_out": STARTS["boolean_in"],
        "b.string_out": STARTS["string_in"], "b.float64_array_out[1]": STARTS["float64_array_in"][0],
        "b.float64_array_out[3]": STARTS["float64_array_in"][2],
        **{f"b.{stem}_out[{i}]": STARTS[f"{stem}_in"][i - 1] for stem in ("int32_array", "uint64_array",
                                                                      "boolean_array") for i in (1, 2)}}
    for name, value in constant.items():
        assert list(result.column(name)) == [value] * len(result.time_s), name


G_M_PER_S2, H0_M, V_MIN_M_PER_S = 9.81, 1.0, 0.1  # bouncing_ball.py's g, start height and slowest rebound


def ball_closed_form(t_s: float, e: float) -> tuple:
    """(h, v) of the bouncing ball at ``t_s`` from its bounce times, independent of the step: the first impact at
    T_1 = sqrt(2 h0 / g) with speed v_1 = g T_1, then flights of 2 w_n / g at rebound speeds w_n = e^n v_1 until a
    rebound is slower than v_min (the ball then rests, h = v = 0)."""
    impact_s = math.sqrt(2.0 * H0_M / G_M_PER_S2)
    if t_s < impact_s:
        return H0_M - 0.5 * G_M_PER_S2 * t_s * t_s, -G_M_PER_S2 * t_s
    rebound = e * G_M_PER_S2 * impact_s
    while rebound >= V_MIN_M_PER_S:
        flight_s = 2.0 * rebound / G_M_PER_S2
        if t_s < impact_s + flight_s:
            s = t_s - impact_s
            return rebound * s - 0.5 * G_M_PER_S2 * s * s, rebound - G_M_PER_S2 * s
        impact_s += flight_s
        rebound *= e
    return 0.0, 0.0


@pytest.mark.parametrize("e", [0.7, 0.5], ids=["e=0.7", "e=0.5"])
@LOOPS
def test_bouncing_ball_equals_fmpy_and_its_closed_form(pythonfmu3_fmus, tmp_path, loop, e) -> None:
    folder = _system(tmp_path / "ball", {"BouncingBall": pythonfmu3_fmus["BouncingBall"]},
                     _component("ball", "BouncingBall"), stop_s=3.0)
    result = _run(folder, loop, overrides=[f"ball.e={e}"])
    rows = _fmpy(pythonfmu3_fmus["BouncingBall"], 3.0, {"e": e})
    assert len(rows) == 25
    np.testing.assert_array_equal(result.time_s, rows["time"])
    np.testing.assert_array_equal(result.column("ball.h"), rows["h"])
    np.testing.assert_array_equal(result.column("ball.v"), rows["v"])
    expected = np.array([ball_closed_form(t, e) for t in result.time_s])
    # the FMU advances h and v from step to step, the closed form from the last bounce: rounding apart only
    # (measured at most 4.5e-16 m and 2.7e-15 m/s for these two e); the ball bounces (v changes sign) and rests
    np.testing.assert_allclose(result.column("ball.h"), expected[:, 0], rtol=0, atol=1e-14)
    np.testing.assert_allclose(result.column("ball.v"), expected[:, 1], rtol=0, atol=1e-13)
    assert (np.diff(np.sign(result.column("ball.v"))) > 0).any() and result.column("ball.h")[-1] == 0.0


@LOOPS
def test_stair_ends_the_run_at_9_s_with_fmpys_rows(pythonfmu3_fmus, tmp_path, loop) -> None:
    folder = _system(tmp_path / "stair", {"Stair": pythonfmu3_fmus["Stair"]}, _component("stair", "Stair"),
                     stop_s=12.0)
    result = _run(folder, loop)
    rows = _fmpy(pythonfmu3_fmus["Stair"], 12.0)
    assert len(rows) == 73 and len(result.time_s) == 73  # 0 .. 9 s in steps of 1/8 s, not to the stop time 12 s
    np.testing.assert_array_equal(result.time_s, rows["time"])
    np.testing.assert_array_equal(result.column("stair.counter"), rows["counter"])
    assert list(result.column("stair.counter")) == [1 + int(t) for t in result.time_s]  # 1 + whole seconds
    assert result.terminated_by == "stair" and result.terminated_at_s == 9.0 and result.error is None


N = 5  # Gain's structural parameter n (its start value is 3)
KG, UG, KH = (0.5, 1.5, -2.5, 3.5, 1e10), (1.0, -2.0, 3.0, 0.25, 1e-10), (2.0, 4.0, 8.0, 16.0, -1.0)


def _gain(name: str, k: tuple, u: tuple = ()) -> str:
    size = '<ssc:Dimension sizeConnector="n"/>'
    connectors = (_connector("n", "structuralParameter", "UInt64") + _connector("k", "parameter", "Float64")
                  + _connector("u", "input", "Float64") + _connector("y", "output", "Float64"))
    connectors = connectors.replace("<ssc:Float64/>", f"<ssc:Float64/>{size}")
    parameters = (_parameter("n", "UInt64", N) + _parameter("k", "Float64", list(k))
                  + (_parameter("u", "Float64", list(u)) if u else ""))
    return _component(name, "Gain", connectors, parameters)


@ALGORITHMS
@LOOPS
def test_gain_arrays_sized_by_a_structural_parameter_equal_fmpy_and_k_u(pythonfmu3_fmus, tmp_path, algorithm,
                                                                          loop) -> None:
    """n = 5 set in Configuration Mode sizes k, u and y (``<Dimension valueReference>``) in pythonfmu3's binary;
    g.y -> h.u connects the resized arrays. y is static, so every row holds g.y = kg ug and h.y = kh (kg ug)."""
    from support.structural_reference import fmpy_with_structure

    folder = _system(tmp_path / "gain", {"Gain": pythonfmu3_fmus["Gain"]}, _gain("g", KG, UG) + _gain("h", KH),
                     _link("g.y", "h.u"), stop_s=0.5)
    result = _run(folder, loop, algorithm)
    alone = fmpy_with_structure(pythonfmu3_fmus["Gain"], {"n": N}, {"k": list(KG), "u": list(UG)}, 0.5, STEP_S,
                                ["y"])
    assert len(alone) == len(result.time_s) == 5
    g_y = np.stack([result.column(f"g.y[{i}]") for i in range(1, N + 1)], axis=1)
    h_y = np.stack([result.column(f"h.y[{i}]") for i in range(1, N + 1)], axis=1)
    np.testing.assert_array_equal(g_y, alone["y"])
    kg_ug = np.array(KG) * np.array(UG)
    np.testing.assert_array_equal(g_y, np.tile(kg_ug, (5, 1)))
    np.testing.assert_array_equal(h_y, np.tile(np.array(KH) * kg_ug, (5, 1)))


def test_run_ssp_writes_the_chain_to_csv_with_exact_64_bit_integers(pythonfmu3_fmus, tmp_path, capsys) -> None:
    folder = _chain(tmp_path / "chain", pythonfmu3_fmus, stop_s=12.0)
    csv_path = tmp_path / "chain.csv"
    code = run_ssp_main([str(folder), "--step-size", str(STEP_S), "--extrapolation", "none", "--output",
                         str(csv_path), "--quiet"])
    out, err = capsys.readouterr()
    assert code == 0, err
    with open(csv_path, newline="", encoding="utf-8") as handle:
        header, *rows = list(csv.reader(handle))
    at = {name: [row[j] for row in rows] for j, name in enumerate(header)}
    assert len(rows) == 73 and at["time"][-1] == "9.0"  # Stair ended the run at 9 s: exit 0, not a failure
    assert at["stair.counter"][-1] == "10"
    # the exact integers as text, not doubles (2^53 + 1, 2^62 + 1, 2^64 - 1, -2^63)
    assert set(at["b.int64_out"]) == {"9007199254740993"}
    assert set(at["b.int64_array_out[1]"]) == {"4611686018427387905"}
    assert set(at["b.uint64_out"]) == {"18446744073709551615"}
    assert set(at["a.int64_array_out[1]"]) == {"-9223372036854775808"}
    assert set(at["b.string_out"]) == {STARTS["string_in"]}


# What pythonfmu3 0.3.4 does wrong: each strict xfail fails while the fault is there and turns into a failure
# (XPASS) once a release fixes it, so the pin in pyproject.toml is revisited then.


@pytest.mark.xfail(strict=True, raises=AssertionError,
                   reason="pythonfmu3 0.3.4: Fmi3SlaveBase.get_int64/set_int64 read var.dimensions and call "
                          "var.size(), which its Enumeration class (not Arrayable) lacks: an Enumeration input "
                          "cannot be read (the build, which reads its start value, fails with AttributeError) "
                          "nor set")
def test_an_enumeration_feedthrough_builds_and_runs(tmp_path) -> None:
    from fmpy import simulate_fmu

    from support.pythonfmu3_fmus import ENUMERATION_MODEL, build_pythonfmu3_model

    done = build_pythonfmu3_model(ENUMERATION_MODEL, tmp_path)
    assert done.returncode == 0, (done.stderr.strip().splitlines() or [""])[-1]
    rows = simulate_fmu(str(tmp_path / "EnumerationFeedthrough.fmu"), step_size=STEP_S, stop_time=0.25,
                        start_values={"level_in": 3})
    assert list(rows["level_out"]) == [3, 3, 3]


NUMPY_2_4 = tuple(int(p) for p in np.__version__.split(".")[:2]) >= (2, 4)
RUN_SSP = "import sys; from cargo_cosim.cli import run_ssp_main; sys.exit(run_ssp_main())"


def _array_input_system(folder: Path, fmus) -> Path:
    return _system(folder, {"ArrayInput": fmus["ArrayInput"]},
                   _component("x", "ArrayInput", parameters=_parameter("u", "Float64", [3.0, 4.5])), stop_s=0.25)


def _run_ssp_elsewhere(*argv: str) -> subprocess.CompletedProcess:
    """run_ssp in a process of its own: after a fatal Python exception pythonfmu3 0.3.4's binary leaves the
    interpreter corrupted (a later garbage collection crashes it), which must not happen to the test session."""
    return subprocess.run([sys.executable, "-c", RUN_SSP, *argv], capture_output=True, text=True, timeout=120,
                          check=False)


@pytest.mark.slow  # a fresh interpreter
@pytest.mark.xfail(NUMPY_2_4, strict=True, raises=AssertionError,
                   reason="pythonfmu3 0.3.4's default setter of an array variable calls np.reshape(v, newshape=...), "
                          "a keyword NumPy 2.4 removed: every fmi3Set of an array of a model that relies on it "
                          "fails with fmi3Fatal (our other models pass their own setter)")
def test_an_array_input_with_pythonfmu3s_default_setter_can_be_set(pythonfmu3_fmus, tmp_path) -> None:
    folder = _array_input_system(tmp_path / "array", pythonfmu3_fmus)
    csv_path = tmp_path / "array.csv"
    done = _run_ssp_elsewhere(str(folder), "--step-size", str(STEP_S), "--output", str(csv_path), "--quiet")
    assert done.returncode == 0, done.stderr.strip()
    with open(csv_path, newline="", encoding="utf-8") as handle:
        assert [row[1] for row in csv.reader(handle)] == ["x.total", "7.5", "7.5", "7.5"]


@pytest.mark.slow  # two fresh interpreters
@pytest.mark.skipif(not NUMPY_2_4, reason="the default array setter of pythonfmu3 0.3.4 fails only with NumPy 2.4+")
def test_a_fatal_python_exception_in_pythonfmu3s_binary_fails_the_run_in_one_line(pythonfmu3_fmus, tmp_path) -> None:
    """The strict xfail above, seen from the master and from run_ssp: the binary logs the exception over two lines;
    the failure quotes it on one, naming the component and the variables, and run_ssp exits 1. The instance is
    not freed after the fatal (FMI 3.0.2 section 2.2.3: no call after fmi3Fatal; this binary, which released its
    Python objects at the fatal, releases them again in fmi3FreeInstance and crashed the process)."""
    import json

    from support import SCRIPTS

    folder = _array_input_system(tmp_path / "array", pythonfmu3_fmus)
    done = subprocess.run([sys.executable, str(SCRIPTS / "pythonfmu3_fatal.py"), str(folder), str(STEP_S)],
                          capture_output=True, text=True, timeout=120, check=False)
    assert done.returncode == 0, done.stderr
    result = json.loads(next(line for line in done.stdout.splitlines() if line.startswith("RESULT "))[7:])
    error = ("component 'x': setting start values of u[1], u[2] failed (fatal): Fatal py exception encountered: "
             "[setFloat64] PyObject_CallMethod \"reshape() got an unexpected keyword argument 'newshape'\"")
    assert result == {"error": error, "freed": []}
    cli = _run_ssp_elsewhere(str(folder), "--step-size", str(STEP_S), "--quiet")
    assert cli.returncode == 1 and "Traceback" not in cli.stderr, cli.stderr
    assert [line for line in cli.stderr.splitlines() if "newshape" in line] == [f"run_ssp: simulation failed: {error}"]


@pytest.mark.xfail(strict=True, reason="pythonfmu3 0.3.4's fmi3SetUInt64 accepts a fixed structural parameter in "
                                       "Step Mode (FMI 3.0: only in Configuration Mode; fmi3Error otherwise), and "
                                       "its arrays then change size under the importer")
def test_a_structural_parameter_is_refused_outside_configuration_mode(pythonfmu3_fmus) -> None:
    from fmpy import extract, read_model_description
    from fmpy.fmi1 import FMICallException
    from fmpy.fmi3 import FMU3Slave

    fmu = str(pythonfmu3_fmus["Gain"])
    md = read_model_description(fmu)
    n_vr = next(v.valueReference for v in md.modelVariables if v.name == "n")
    slave = FMU3Slave(guid=md.instantiationToken, unzipDirectory=extract(fmu), modelIdentifier="Gain")
    slave.instantiate()
    try:
        slave.enterInitializationMode()
        slave.exitInitializationMode()
        with pytest.raises(FMICallException):
            slave.setUInt64([n_vr], [4])
    finally:
        slave.terminate()
        slave.freeInstance()
