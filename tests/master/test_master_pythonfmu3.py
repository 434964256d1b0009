"""run_ssp's engine on FMI 3.0 FMUs whose binary nobody here wrote: models of ours
(``tests/support/pythonfmu3_models``, after the Modelica Reference FMUs Feedthrough, BouncingBall and Stair, and
a gain sized by a structural parameter) exported by the third-party tool pythonfmu3 0.3.4, whose prebuilt C++
co-simulation library (cppfmu) is the FMI 3.0 side. It stands in for issue 13's check on the Reference FMUs
themselves, which cannot be built here (no allowed channel ships their sources).

Each FMU alone in an SSP 2.0 system equals ``fmpy.simulate_fmu`` on the same FMU with the same start values,
value for value (difference 0: the same computation, the same step). Connected (Stair and BouncingBall into a
Feedthrough a, chained into a Feedthrough b by whole-array, element (``startIndices``/``endIndices``) and scalar
connections of every type) the values follow from the direct feedthrough: a output is its input at the moment it
is read, so at row k

    Gauss-Seidel (stair, ball, a, b):  a.x_out = b.x_out = source(k)
    Jacobi (inputs from the row before): a.x_out = source(k - 1),  b.x_out = source(k - 2)

with source(j) the source's value at row j of its own run alone (row 0 before j < 0: see the tests). What
pythonfmu3 0.3.4 gets wrong is documented by strict xfails at the end.
"""

from __future__ import annotations

import csv
import math
import shutil
from pathlib import Path
from typing import Dict, Mapping

import numpy as np
import pytest

from cargo_cosim.cli import run_ssp_main
from cargo_cosim.master import Algorithm, LoopBackend, SimulationSettings, simulate
from cargo_cosim.ssp import load_system

STEP_S = 0.1
LOOPS = pytest.mark.parametrize("loop", [LoopBackend.PYTHON, LoopBackend.AUTO], ids=["python", "auto"])
ALGORITHMS = pytest.mark.parametrize("algorithm", [Algorithm.GAUSS_SEIDEL, Algorithm.JACOBI],
                                     ids=["gauss-seidel", "jacobi"])

SSD = '''<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
    xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"
    xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" version="2.0" name="pythonfmu3">
  <ssd:System name="pythonfmu3">
    <ssd:Elements>{elements}
    </ssd:Elements>
    <ssd:Connections>{connections}
    </ssd:Connections>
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
    return (f'\n      <ssd:Component name="{name}" source="resources/{fmu}.fmu"><ssd:Connectors>{connectors}'
            f'</ssd:Connectors>{_bindings(parameters) if parameters else ""}</ssd:Component>')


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
    (folder / "SystemStructure.ssd").write_text(SSD.format(elements=elements, connections=connections,
                                                           stop=stop_s), encoding="utf-8")
    return folder


def _fmpy(fmu: Path, stop_s: float, start_values: Mapping[str, object] = (), output=None):
    from fmpy import simulate_fmu

    return simulate_fmu(str(fmu), step_size=STEP_S, output_interval=STEP_S, stop_time=stop_s,
                        start_values=dict(start_values), output=output)


def _run(folder: Path, loop: LoopBackend, algorithm: Algorithm = Algorithm.GAUSS_SEIDEL, overrides=()):
    result = simulate(load_system(folder, overrides=list(overrides)),
                      SimulationSettings(step_size_s=STEP_S, algorithm=algorithm, loop=loop))
    assert result.error is None, result.error
    return result


@pytest.mark.parametrize("model", ["Feedthrough", "BouncingBall", "Stair", "Gain", "ArrayInput"])
def test_the_pythonfmu3_fmus_are_valid_fmi3_fmus_of_its_binary(pythonfmu3_fmus, model) -> None:
    from fmpy import read_model_description
    from fmpy.validation import validate_fmu

    assert validate_fmu(str(pythonfmu3_fmus[model])) == []
    description = read_model_description(str(pythonfmu3_fmus[model]))
    assert description.fmiVersion == "3.0" and description.generationTool == "PythonFMU3 0.3.4"
