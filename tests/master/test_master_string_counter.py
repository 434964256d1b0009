"""run_ssp with an FMU nobody here wrote for this system: ``tests/support/StringCounter`` (C, FMI 2.0), against
``fmpy.simulate_fmu`` value for value.

The FMU ends the simulation the FMI 2.0 way (fmi2DoStep returns fmi2Discard with fmi2Terminated true at the count
n_stop, its state stopped halfway through that step: fmi2LastSuccessfulTime = t_k + h/2), declares a
DefaultExperiment stepSize and has Real, Integer, Boolean, String and Enumeration variables. Expected behaviour
(FMI 2.0.4 section 4.2.3; FMPy's simulateCS does the same): the run ends normally with a last row at the last
successful time. FMPy's recorder keeps no String columns, so its String values are read by the same sample call
(``sampling_get_real``): each FMPy row has the FMU's s_out of that moment.
"""

from __future__ import annotations

import csv
import shutil
from pathlib import Path

import numpy as np
import pytest

from cargo_cosim.cli import run_ssp_main
from cargo_cosim.master import LoopBackend, SimulationSettings, simulate
from cargo_cosim.ssp import load_system

SSD = '''<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
    xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon" version="1.0" name="counters">
  <ssd:System name="counters">
    <ssd:Elements>{elements}</ssd:Elements>{connections}
  </ssd:System>
  <ssd:DefaultExperiment startTime="0" stopTime="3"/>
</ssd:SystemStructureDescription>
'''
COMPONENT = ('<ssd:Component name="{name}" source="resources/StringCounter.fmu" '
             'type="application/x-fmu-sharedlibrary"><ssd:Connectors>{connectors}</ssd:Connectors></ssd:Component>')
CONNECTORS = "".join(f'<ssd:Connector name="{n}" kind="{k}"><ssc:{t}/></ssd:Connector>' for n, k, t in (
    ("u", "input", "Real"), ("y", "output", "Real"), ("k_in", "input", "Integer"), ("count", "output", "Integer"),
    ("b_in", "input", "Boolean"), ("even", "output", "Boolean"), ("s_in", "input", "String"),
    ("s_out", "output", "String")))
CONNECTION = '<ssd:Connection startElement="a" startConnector="{0}" endElement="b" endConnector="{1}"/>'
OUTPUTS = ("y", "count", "phase", "even", "s_out")


def write_system(folder: Path, fmu: Path, names=("counter",), connections=()) -> Path:
    (folder / "resources").mkdir(parents=True)
    shutil.copy(fmu, folder / "resources" / "StringCounter.fmu")
    (folder / "SystemStructure.ssd").write_text(SSD.format(
        elements="".join(COMPONENT.format(name=n, connectors=CONNECTORS) for n in names),
        connections="<ssd:Connections>" + "".join(CONNECTION.format(*c) for c in connections) + "</ssd:Connections>"
        if connections else ""))
    return folder


def fmpy_reference(fmu: Path, step_s: float):
    """``fmpy.simulate_fmu`` of the FMU alone, with each row's s_out read in the same sample."""
    from fmpy import read_model_description, simulate_fmu
    from fmpy.fmi2 import FMU2Slave

    md = read_model_description(str(fmu))
    string_vr = next(v.valueReference for v in md.modelVariables if v.name == "s_out")

    from fmpy import extract

    folder = extract(str(fmu))
    slave = FMU2Slave(guid=md.guid, unzipDirectory=folder, modelIdentifier="StringCounter", instanceName="counter")
    texts: list = []
    get_real = slave.getReal

    def sampling_get_real(vr):
        """FMPy's recorder calls getReal once per sample: read the String output right then."""
        texts.append(slave.getString([string_vr])[0].decode())
        return get_real(vr)

    slave.getReal = sampling_get_real
    slave.instantiate()
    try:
        rows = simulate_fmu(str(fmu), fmi_type="CoSimulation", fmu_instance=slave, model_description=md,
                            step_size=step_s, output_interval=step_s, stop_time=3.0,
                            output=["y", "count", "phase", "even"])
    finally:
        slave.freeInstance()
        slave.freeLibrary()
        shutil.rmtree(folder, ignore_errors=True)
    return rows, texts


def _simulate(system, settings, **kwargs):
    """simulate(), and the backend that ran its stepping loop (``on_loop``)."""
    loops = []
    result = simulate(system, settings, on_loop=loops.append, **kwargs)
    return result, loops[0].backend


@pytest.fixture()
def counter_system(string_counter_fmu, tmp_path) -> Path:
    return write_system(tmp_path / "one", string_counter_fmu)


@pytest.mark.parametrize("loop", ["python", "auto"])
def test_equal_to_fmpy_including_termination_and_strings(counter_system, string_counter_fmu, loop):
    result, backend = _simulate(load_system(counter_system), SimulationSettings(loop=LoopBackend(loop)))
    assert result.error is None
    rows, texts = fmpy_reference(string_counter_fmu, 0.1)
    # FMPy: 0, 0.1, ..., 1.9 on the grid, then the forced sample at the last successful time 1.95 s
    t_end = 19 * 0.1 + 0.1 / 2  # t_19 = 19 h (not accumulated), plus the half step done: 1.9500000000000002
    assert len(rows) == 21 and rows["time"][-1] == t_end
    np.testing.assert_array_equal(result.time_s, rows["time"])
    for name in ("y", "count", "phase", "even"):
        np.testing.assert_array_equal(result.column(f"counter.{name}"), rows[name], err_msg=name)
    assert list(result.column("counter.s_out")) == texts
    assert texts[-1] == "step 20 none"
    assert result.column("counter.count").dtype == np.int64 and result.column("counter.even").dtype == bool
    assert result.terminated_by == "counter" and result.terminated_at_s == t_end
    assert result.step_size_s == 0.1 and "smallest DefaultExperiment stepSize" in result.notes[0]
    # recorded Strings: the Python loop copies their text out of the FMU's buffers, and says why
    assert backend is LoopBackend.PYTHON
    if loop == "auto":
        assert "String" in result.loop_note


def test_native_and_python_loops_end_the_same_way(counter_system, string_counter_fmu):
    record = tuple(f"counter.{n}" for n in ("y", "count", "phase", "even"))
    runs = {loop: _simulate(load_system(counter_system), SimulationSettings(loop=loop, record=record))
            for loop in (LoopBackend.NATIVE, LoopBackend.PYTHON)}
    (native, native_backend), (python, python_backend) = runs[LoopBackend.NATIVE], runs[LoopBackend.PYTHON]
    assert native_backend is LoopBackend.NATIVE and python_backend is LoopBackend.PYTHON
    rows, _ = fmpy_reference(string_counter_fmu, 0.1)
    for run in (native, python):
        assert run.error is None and run.terminated_by == "counter"
        np.testing.assert_array_equal(run.time_s, rows["time"])
        np.testing.assert_array_equal(run.values, python.values)
        np.testing.assert_array_equal(run.column("counter.y"), rows["y"])
        assert run.n_steps_done == 19  # the steps ended on a grid row; the terminating 20th ended at 1.95 s


def test_run_ssp_cli_ends_normally_and_writes_typed_csv(counter_system, tmp_path, capsys):
    out_csv = tmp_path / "r.csv"
    code = run_ssp_main([str(counter_system), "--output", str(out_csv)])
    out, err = capsys.readouterr()
    assert code == 0, err
    lines = out.splitlines()
    assert lines[0].startswith("step size 0.1 s: the smallest DefaultExperiment stepSize of the components")
    assert f"component 'counter' ended the run at t = {19 * 0.1 + 0.05!r} s" in out
    text = out_csv.read_text().splitlines()
    assert text[0] == '"time","counter.y","counter.count","counter.phase","counter.even","counter.s_out"'
    assert text[-1].split(",")[2:] == ["20", "3", "1", '"step 20 none"']
    row = next(csv.reader([text[2]]))  # t = 0.1 s
    assert row[2:] == ["1", "2", "0", "step 1 none"]  # Integer, Enumeration, Boolean as integers; String quoted
    assert '"step 1 none"' in text[2]


def test_strings_integers_booleans_flow_through_connections(string_counter_fmu, tmp_path, capsys):
    """a -> b: s_out -> s_in (String), count -> k_in (Integer), even -> b_in (Boolean), y -> u (Real).

    Gauss-Seidel (a before b): b steps with a's values of the step's end, so in row r b.s_out is
    "step <b.count[r]> <a.s_out[r]>" and b.count[r] = b.count[r-1] + a.count[r]; b reaches n_stop = 20 first
    (1 + 2 + ... + 6 = 21) and ends the run at 0.5 + 0.05 s."""
    folder = write_system(tmp_path / "two", string_counter_fmu, names=("a", "b"),
                          connections=[("s_out", "s_in"), ("count", "k_in"), ("even", "b_in"), ("y", "u")])
    runs = {loop: _simulate(load_system(folder), SimulationSettings(loop=loop))
            for loop in (LoopBackend.AUTO, LoopBackend.PYTHON)}
    (auto, auto_backend), (python, _) = runs[LoopBackend.AUTO], runs[LoopBackend.PYTHON]
    assert auto_backend is LoopBackend.PYTHON and "String" in auto.loop_note
    np.testing.assert_array_equal(auto.values, python.values)
    assert auto.strings == python.strings
    r = auto
    assert r.error is None and r.terminated_by == "b" and r.terminated_at_s == pytest.approx(0.55, abs=1e-15)
    a_out, b_out = r.column("a.s_out"), r.column("b.s_out")
    b_count, a_count = r.column("b.count"), r.column("a.count")
    assert list(b_count) == [0, 1, 3, 6, 10, 15, 21]
    for k in range(1, len(r.time_s)):
        assert b_out[k] == f"step {b_count[k]} {a_out[k]}"
        assert b_count[k] == b_count[k - 1] + a_count[k]
    # the C loop cannot hold String copies: asking for it is one line, exit 2
    code = run_ssp_main([str(folder), "--loop", "native", "--quiet"])
    out, err = capsys.readouterr()
    assert code == 2
    assert err.strip().count("\n") == 0 and "--loop native is not possible" in err and "Traceback" not in err


def test_no_step_size_anywhere_is_one_line_exit_2(string_counter_fmu, tmp_path, capsys):
    """Neither --step-size, nor an SSD annotation, nor a DefaultExperiment stepSize in any FMU: refused before
    anything is instantiated; with --step-size the same system runs."""
    import zipfile

    bare = tmp_path / "bare" / "StringCounter.fmu"
    bare.parent.mkdir()
    with zipfile.ZipFile(string_counter_fmu) as src, zipfile.ZipFile(bare, "w") as dst:
        for item in src.infolist():
            data = src.read(item)
            if item.filename == "modelDescription.xml":
                data = data.replace(b' stepSize="0.1"', b"")
            dst.writestr(item, data)
    folder = write_system(tmp_path / "sys", bare)
    code = run_ssp_main([str(folder), "--quiet"])
    out, err = capsys.readouterr()
    assert code == 2 and out == ""
    assert err.strip().count("\n") == 0 and "Traceback" not in err
    assert "no step size: give --step-size or a step-size annotation in the SSD" in err
    assert "none of the components counter has a DefaultExperiment stepSize" in err
    assert run_ssp_main([str(folder), "--quiet", "--step-size", "0.1"]) == 0
    assert not capsys.readouterr().out.startswith("step size")  # given: no note


def test_the_smallest_default_step_size_is_taken():
    from types import SimpleNamespace

    from cargo_cosim.errors import OptionError
    from cargo_cosim.master.settings import default_step_size
    from cargo_cosim.ssp.flat import DefaultExperiment

    comps = [SimpleNamespace(name="a", default_step_size_s=0.01), SimpleNamespace(name="b", default_step_size_s=1e-3),
             SimpleNamespace(name="c", default_step_size_s=None), SimpleNamespace(name="fake")]
    experiment, note = default_step_size(SimulationSettings(), DefaultExperiment(0.0, 1.0, None), comps)
    assert experiment == DefaultExperiment(0.0, 1.0, 1e-3) and "of 'b'" in note
    # the SSD's annotation or --step-size win, without a note
    assert default_step_size(SimulationSettings(), DefaultExperiment(0.0, 1.0, 0.5), comps)[1] is None
    assert default_step_size(SimulationSettings(step_size_s=0.2), DefaultExperiment(0.0, 1.0), comps)[1] is None
    with pytest.raises(OptionError, match="none of the components c, fake has"):
        default_step_size(SimulationSettings(), DefaultExperiment(0.0, 1.0), comps[2:])
