"""Flat systems of the mini FMUs (``mini_fmu_sources``): what the master tests on real pythonfmu FMUs run."""

from __future__ import annotations

from cargo_cosim.ssp.flat import DefaultExperiment, FlatComponent, FlatConnection, FlatSystem, VariableRef, VariableType


def ref(text):
    return VariableRef(*text.split(".", 1))


def gain_system(fmus, gain=3.0, fail_at=1e9, factor=1.0, offset=0.0, stop=1.0, step=0.1):
    comps = (
        FlatComponent("road", fmus["MiniRoad"], {"amplitude": 2.0, "frequency": 0.25}),
        FlatComponent("g1", fmus["MiniGain"], {"gain": gain, "fail_at": fail_at}),
        FlatComponent("g2", fmus["MiniGain"], {"gain": 1.0}),
    )
    conns = (
        FlatConnection(ref("road.z"), ref("g1.u"), factor=factor, offset=offset),
        FlatConnection(ref("g1.y"), ref("g2.u")),
        FlatConnection(ref("g1.n_out"), ref("g2.n_in"), type=VariableType.INTEGER, mapping={1: 7}),
        FlatConnection(ref("g1.b_out"), ref("g2.b_in"), type=VariableType.BOOLEAN),
    )
    return FlatSystem("mini", comps, conns, DefaultExperiment(0.0, stop, step))


def road_gain_ssd(name: str) -> str:
    """An SSD of the mini FMUs (support/mini_fmu_sources.py: FMUs that are not ours, as a third party's SSP would
    be): MiniRoad's z into MiniGain's u, system ``name``; the FMUs go in ``resources/``."""
    return _ROAD_GAIN_SSD.replace("third-party", name)


_ROAD_GAIN_SSD = """<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
    xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon" version="1.0" name="third-party">
  <ssd:System name="third-party">
    <ssd:Elements>
      <ssd:Component name="road" source="resources/MiniRoad.fmu">
        <ssd:Connectors><ssd:Connector name="z" kind="output"><ssc:Real/></ssd:Connector></ssd:Connectors>
      </ssd:Component>
      <ssd:Component name="gain" source="resources/MiniGain.fmu">
        <ssd:Connectors>
          <ssd:Connector name="u" kind="input"><ssc:Real/></ssd:Connector>
          <ssd:Connector name="y" kind="output"><ssc:Real/></ssd:Connector>
        </ssd:Connectors>
      </ssd:Component>
    </ssd:Elements>
    <ssd:Connections>
      <ssd:Connection startElement="road" startConnector="z" endElement="gain" endConnector="u"/>
    </ssd:Connections>
  </ssd:System>
  <ssd:DefaultExperiment startTime="0.0" stopTime="1.0"/>
</ssd:SystemStructureDescription>
"""
