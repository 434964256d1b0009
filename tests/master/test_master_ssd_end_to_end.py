"""From an SSD through cargo_cosim.ssp to the master: a binding reaching the FMU, unit conversion and a
LinearTransformation changing the result by the expected factor (issue 4, "Tests")."""

from __future__ import annotations

import shutil

import numpy as np
import pytest

from cargo_cosim.master import Algorithm, Extrapolation, SimulationSettings, simulate
from cargo_cosim.ssp import load_system

SSD = """<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
    xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"
    xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" version="1.0" name="units">
  <ssd:System name="units">
    <ssd:Elements>
      <ssd:Component name="road" source="resources/MiniRoad.fmu">
        <ssd:Connectors><ssd:Connector name="z" kind="output"><ssc:Real unit="m"/></ssd:Connector></ssd:Connectors>
        <ssd:ParameterBindings><ssd:ParameterBinding><ssd:ParameterValues>
          <ssv:ParameterSet version="1.0" name="road"><ssv:Parameters>
            <ssv:Parameter name="amplitude"><ssv:Real value="0.002"/></ssv:Parameter>
            <ssv:Parameter name="frequency"><ssv:Real value="0.5"/></ssv:Parameter>
          </ssv:Parameters></ssv:ParameterSet>
        </ssd:ParameterValues></ssd:ParameterBinding></ssd:ParameterBindings>
      </ssd:Component>
      <ssd:Component name="gain" source="resources/MiniGain.fmu">
        <ssd:Connectors>
          <ssd:Connector name="u" kind="input"><ssc:Real unit="mm"/></ssd:Connector>
          <ssd:Connector name="y" kind="output"><ssc:Real/></ssd:Connector>
        </ssd:Connectors>
        <ssd:ParameterBindings><ssd:ParameterBinding><ssd:ParameterValues>
          <ssv:ParameterSet version="1.0" name="gain"><ssv:Parameters>
            <ssv:Parameter name="gain"><ssv:Real value="3.0"/></ssv:Parameter>
          </ssv:Parameters></ssv:ParameterSet>
        </ssd:ParameterValues></ssd:ParameterBinding></ssd:ParameterBindings>
      </ssd:Component>
    </ssd:Elements>
    <ssd:Connections>
      <ssd:Connection startElement="road" startConnector="z" endElement="gain" endConnector="u">{lt}</ssd:Connection>
    </ssd:Connections>
  </ssd:System>
  <ssd:Units>
    <ssc:Unit name="m"><ssc:BaseUnit m="1"/></ssc:Unit>
    <ssc:Unit name="mm"><ssc:BaseUnit m="1" factor="0.001"/></ssc:Unit>
  </ssd:Units>
  <ssd:DefaultExperiment startTime="0.0" stopTime="1.0"/>
</ssd:SystemStructureDescription>
"""


@pytest.mark.parametrize("lt, factor, offset", [
    ("", 1000.0, 0.0),  # m -> mm
    ('<ssc:LinearTransformation factor="2" offset="0.5"/>', 2000.0, 0.5),  # SSP 1.0: convert, then 2 x + 0.5
])
def test_binding_units_and_linear_transformation_reach_the_fmus(mini_fmus, tmp_path, lt, factor, offset):
    folder = tmp_path / "units"
    (folder / "resources").mkdir(parents=True)
    (folder / "SystemStructure.ssd").write_text(SSD.format(lt=lt))
    for name in ("MiniRoad", "MiniGain"):
        shutil.copy(mini_fmus[name], folder / "resources" / f"{name}.fmu")
    system = load_system(folder)
    settings = SimulationSettings(step_size_s=0.1, algorithm=Algorithm.GAUSS_SEIDEL, extrapolation=Extrapolation.NONE)
    r = simulate(system, settings).raise_if_failed()
    z = 0.002 * np.sin(2 * np.pi * 0.5 * r.time_s)  # bindings amplitude 2 mm, 0.5 Hz reached MiniRoad
    np.testing.assert_allclose(r.column("road.z"), z, atol=1e-15)
    # gain bound to 3; u = factor z + offset over [t_k, t_k+1] is z(t_k+1) under Gauss-Seidel
    np.testing.assert_allclose(r.column("gain.y")[1:], 3.0 * (factor * z[1:] + offset), rtol=1e-12, atol=1e-12)
