"""run_ssp on an FMI 3.0 FMU of the FMI 3.0 types, ``tests/support/Counter3`` (C), in an SSP 2.0 document,
against ``fmpy.simulate_fmu`` value for value (difference 0, same step), in both stepping loops.

The FMU ends the simulation the FMI 3.0 way: its fmi3DoStep of the step that reaches n_stop returns fmi3OK with
terminateSimulation = true (FMI 3.0.2 section 4.2.1). Expected (DESIGN.md "Master semantics"; FMPy's simulateCS
does the same): the run ends normally with a last row at the end of that step, t_k+1 on the grid.
Its Float32, Int8, UInt16 and Enumeration (Int64) variables travel through conversion buffers
(:mod:`cargo_cosim.master.fmu3`), which the native C loop does not do: ``auto`` falls back to Python and says why.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

from cargo_cosim.master import LoopBackend, SimulationSettings, simulate
from cargo_cosim.master.fmu3 import Fmu3Component
from cargo_cosim.ssp import load_system

SSD = '''<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
    xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"
    xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" version="2.0" name="counter3">
  <ssd:System name="counter3">
    <ssd:Elements>
      <ssd:Component name="counter" source="resources/Counter3.fmu">
        <ssd:Connectors>{connectors}</ssd:Connectors>{bindings}
      </ssd:Component>
    </ssd:Elements>
  </ssd:System>
  <ssd:DefaultExperiment startTime="0" stopTime="3"/>
</ssd:SystemStructureDescription>
'''
CONNECTORS = "".join(f'<ssd:Connector name="{n}" kind="{k}"><ssc:{t}/></ssd:Connector>' for n, k, t in (
    ("u", "input", "Float64"), ("f_in", "input", "Float32"), ("y", "output", "Float64"),
    ("y32", "output", "Float32"), ("k_in", "input", "Int32"), ("count", "output", "Int32"),
    ("triple", "output", "UInt16"), ("b_in", "input", "Boolean"), ("even", "output", "Boolean")))
OUTPUTS = ("y", "y32", "count", "triple", "even", "phase")
# b_in = true inverts `even`, k_in = 2 doubles the count's pace, n_stop (Int8) = 30: all set through the bindings
BINDINGS = '''<ssd:ParameterBindings><ssd:ParameterBinding><ssd:ParameterValues>
  <ssv:ParameterSet version="2.0" name="p"><ssv:Parameters>
    <ssv:Parameter name="b_in"><ssv:Boolean value="true"/></ssv:Parameter>
    <ssv:Parameter name="k_in"><ssv:Int32 value="2"/></ssv:Parameter>
    <ssv:Parameter name="n_stop"><ssv:Int8 value="30"/></ssv:Parameter>
    <ssv:Parameter name="f_in"><ssv:Float32 value="0.75"/></ssv:Parameter>
  </ssv:Parameters></ssv:ParameterSet>
</ssd:ParameterValues></ssd:ParameterBinding></ssd:ParameterBindings>'''
START = {"b_in": True, "k_in": 2, "n_stop": 30, "f_in": 0.75}


@pytest.fixture()
def counter3_system(counter3_fmu, tmp_path) -> Path:
    folder = tmp_path / "counter3"
    (folder / "resources").mkdir(parents=True)
    shutil.copy(counter3_fmu, folder / "resources" / "Counter3.fmu")
    (folder / "SystemStructure.ssd").write_text(SSD.format(connectors=CONNECTORS, bindings=BINDINGS))
    return folder


def fmpy_reference(fmu: Path, step_s: float):
    from fmpy import simulate_fmu

    return simulate_fmu(str(fmu), step_size=step_s, output_interval=step_s, stop_time=3.0, start_values=START,
                        output=list(OUTPUTS))


def _simulate(system, settings, **kwargs):
    """simulate(), and the backend that ran its stepping loop (``on_loop``)."""
    loops = []
    result = simulate(system, settings, on_loop=loops.append, **kwargs)
    return result, loops[0].backend


@pytest.mark.parametrize("loop", [LoopBackend.AUTO, LoopBackend.PYTHON], ids=["auto", "python"])
def test_equal_to_fmpy_including_fmi3_termination(counter3_system, counter3_fmu, loop) -> None:
    result, backend = _simulate(load_system(counter3_system), SimulationSettings(loop=loop, step_size_s=0.1))
    assert result.error is None, result.error
    rows = fmpy_reference(counter3_fmu, 0.1)
    # count = 2 k reaches n_stop = 30 in the step from t_14 = 1.4 s: FMPy samples 0, 0.1, ..., 1.5 (16 rows)
    assert len(rows) == 16 and rows["time"][-1] == 1.5
    np.testing.assert_array_equal(result.time_s, rows["time"])
    for name in OUTPUTS:
        np.testing.assert_array_equal(result.column(f"counter.{name}"), rows[name], err_msg=name)
    assert list(result.column("counter.count"))[-1] == 30 and not result.column("counter.even")[0]
    assert result.terminated_by == "counter" and result.terminated_at_s == 1.5
    assert result.n_steps_done == 14  # the terminating 15th step ended the run (its row is the last one)
    assert backend is LoopBackend.PYTHON
    if loop is LoopBackend.AUTO:
        assert "FMI 3.0" in result.loop_note and "converted in Python" in result.loop_note, result.loop_note


def test_fmi3_types_map_to_the_master_types(counter3_fmu) -> None:
    comp = Fmu3Component("counter", counter3_fmu)
    types = {name: info.type.value for name, info in comp.variables.items()}
    assert types == {"time": "Real", "u": "Real", "f_in": "Real", "y": "Real", "y32": "Real", "k_in": "Integer",
                     "count": "Integer", "n_stop": "Integer", "triple": "Integer", "b_in": "Boolean",
                     "even": "Boolean", "label": "String", "phase": "Enumeration", "end_mode": "Integer",
                     "offset": "Real"}
    assert comp.unsupported == {}


def test_fmpy_validates_the_test_fmu(counter3_fmu) -> None:
    from fmpy.validation import validate_fmu

    assert validate_fmu(str(counter3_fmu)) == []


def test_a_refused_call_fails_the_run_in_one_message_and_frees_the_fmu(counter3_system) -> None:
    """Counter3 refuses to set its output y (fmi3Error and a logged reason, counter3.c): the run fails naming the
    component, the variables and the FMU's own reason, and the instance is freed (a second run in the same process
    works)."""
    result = simulate(load_system(counter3_system, overrides=["counter.y=1.0"]), SimulationSettings(step_size_s=0.1))
    # the Real start values go in one batch (f_in from the binding, y): the message names the batch
    assert result.error == ("component 'counter': setting start values of f_in, y failed (error): value reference 3 "
                            "is not settable (an output or a constant)")
    again = simulate(load_system(counter3_system), SimulationSettings(step_size_s=0.1))
    assert again.error is None and again.terminated_by == "counter"


@pytest.mark.parametrize("loop", [LoopBackend.AUTO, LoopBackend.PYTHON], ids=["auto", "python"])
@pytest.mark.parametrize("end_mode, says", [
    (1, f"fmi3DoStep at t = {14 * 0.1!r} s returned discard (status 2): fmi3DoStep returned earlyReturn = true "
        "although the master instantiated the FMU with earlyReturnAllowed = false"),
    (2, f"fmi3DoStep at t = {14 * 0.1!r} s returned discard (status 2)"),  # t_14 = 14 h, not accumulated
], ids=["early-return-not-allowed", "discard-without-terminate"])
def test_an_fmi3_step_that_does_not_end_the_standard_way_fails_the_run(counter3_system, loop, end_mode, says):
    """Counter3's end_mode 1 (earlyReturn without permission) and 2 (fmi3Discard, no terminateSimulation): the
    run fails at that step (exit 1 in run_ssp) with the rows before it; the message names the FMI 3.0 call."""
    system = load_system(counter3_system, overrides=[f"counter.end_mode={end_mode}"])
    result = simulate(system, SimulationSettings(loop=loop, step_size_s=0.1))
    assert result.error is not None and result.error.startswith("component 'counter': ")
    assert says in result.error, result.error
    assert result.terminated_by is None and len(result.time_s) == 15  # rows 0 .. 1.4 s


@pytest.mark.parametrize("loop", [LoopBackend.AUTO, LoopBackend.PYTHON], ids=["auto", "python"])
def test_a_structural_parameter_is_set_in_configuration_mode(counter3_system, loop) -> None:
    """Counter3's offset is a structural parameter that it accepts in Configuration Mode only (counter3.c): bound
    in the SSP system it is set there, before the other start values, and y shifts by it exactly."""
    base = simulate(load_system(counter3_system), SimulationSettings(loop=loop, step_size_s=0.1))
    shifted = simulate(load_system(counter3_system, overrides=["counter.offset=0.125"]),
                       SimulationSettings(loop=loop, step_size_s=0.1))
    assert base.error is None and shifted.error is None, shifted.error
    y0, y1 = base.column("counter.y"), shifted.column("counter.y")
    np.testing.assert_array_equal(y1[1:], y0[1:] + 0.125)  # every step's y (the start row is y's start value)
    assert y1[0] == y0[0] == 0.0
    # (fmpy.simulate_fmu 0.3.32 sets start values in the Instantiated state, outside Configuration Mode, which
    # this FMU refuses for a structural parameter, as the Reference FMUs' StateSpace does (its model.c))
