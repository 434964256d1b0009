"""One system of the mini FMUs (``mini_fmu_sources``) wired through an SSP signal dictionary, and the same system
wired directly, as SSP 1.0 or 2.0 files (tests/master/test_signal_dictionaries.py).

Through the dictionary ``signals`` of the top system (entries ``z`` Real in km, ``n`` Integer, ``b`` Boolean):
``road.z`` [m] writes ``z`` through the top system's reference ``bus`` (LinearTransformation 2 x + 0.5 on that
leg); ``g1.u`` [m] reads it in the top system (3 x - 1) and ``sub.g2.u`` [m] reads it inside the subsystem ``sub``
through the subsystem's own reference ``bus``, which finds ``signals`` one system up (0.5 x + 0.25); ``g1.n_out``
and ``g1.b_out`` write ``n`` and ``b``, which ``sub.g2`` reads (``n`` through the IntegerMappingTransformation
1 -> 7). By hand, with z in m and the entry in km (m -> km: x / 1000, km -> m: 1000 x):

    g1.u     = 3 (1000 (2 z / 1000 + 0.5)) - 1    = 6 z + 1499
    sub.g2.u = 0.5 (1000 (2 z / 1000 + 0.5)) + 0.25 = z + 250.25

which :func:`direct_ssd` writes as one LinearTransformation per reader (6 x + 1499 and x + 250.25) on connections
without the dictionary. Every factor is exact in binary floating point except 1/1000, and 2/1000 * 1000 rounds to 2
exactly, so the two systems give bit-identical connections.
"""

from __future__ import annotations

import shutil
from pathlib import Path
from typing import Mapping, Optional

__all__ = ["DICTIONARY_ENTRIES", "dictionary_ssd", "dictionary_ssb", "direct_ssd", "write_system"]

_HEADER = """<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
    xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"
    xmlns:ssb="http://ssp-standard.org/SSP1/SystemStructureSignalDictionary" version="{version}" name="{name}">
"""
_UNITS = """  <ssd:Units>
    <ssc:Unit name="m"><ssc:BaseUnit m="1"/></ssc:Unit>
  </ssd:Units>
  <ssd:DefaultExperiment startTime="0.0" stopTime="1.0"/>
</ssd:SystemStructureDescription>
"""
_GAIN_CONNECTORS = """<ssd:Connectors>
          <ssd:Connector name="u" kind="input"><ssc:{R} unit="m"/></ssd:Connector>
          <ssd:Connector name="y" kind="output"><ssc:{R}/></ssd:Connector>
          <ssd:Connector name="n_{n}" kind="{nk}"><ssc:{I}/></ssd:Connector>
          <ssd:Connector name="b_{n}" kind="{nk}"><ssc:Boolean/></ssd:Connector>
        </ssd:Connectors>"""
_ROAD = """      <ssd:Component name="road" source="resources/MiniRoad.fmu">
        <ssd:Connectors><ssd:Connector name="z" kind="output"><ssc:{R} unit="m"/></ssd:Connector></ssd:Connectors>
      </ssd:Component>
      <ssd:Component name="g1" source="resources/MiniGain.fmu">
        """ + _GAIN_CONNECTORS.replace("{n}", "out").replace("{nk}", "output") + """
      </ssd:Component>
"""
_G2 = """          <ssd:Component name="g2" source="resources/MiniGain.fmu">
            """ + _GAIN_CONNECTORS.replace("{n}", "in").replace("{nk}", "input") + """
          </ssd:Component>
"""

#: the entries of the dictionary ``signals`` (SSP 1.0 type names; :func:`dictionary_ssb` writes SSP 2.0 ones)
DICTIONARY_ENTRIES = """    <ssb:DictionaryEntry name="z"><ssc:{R} unit="km"/></ssb:DictionaryEntry>
    <ssb:DictionaryEntry name="n"><ssc:{I}/></ssb:DictionaryEntry>
    <ssb:DictionaryEntry name="b"><ssc:Boolean/></ssb:DictionaryEntry>
    <ssb:Units><ssc:Unit name="km"><ssc:BaseUnit m="1" factor="1000"/></ssc:Unit></ssb:Units>
"""

_DICTIONARY_SYSTEM = """  <ssd:System name="top">
    <ssd:Elements>
""" + _ROAD + """      <ssd:SignalDictionaryReference name="bus" dictionary="signals">
        <ssd:Connectors>
          <ssd:Connector name="z" kind="inout"/>
          <ssd:Connector name="n" kind="input"><ssc:{I}/></ssd:Connector>
          <ssd:Connector name="b" kind="input"/>
        </ssd:Connectors>
      </ssd:SignalDictionaryReference>
      <ssd:System name="sub">
        <ssd:Elements>
""" + _G2 + """          <ssd:SignalDictionaryReference name="bus" dictionary="signals">
            <ssd:Connectors>
              <ssd:Connector name="z" kind="output"><ssc:{R} unit="km"/></ssd:Connector>
              <ssd:Connector name="n" kind="output"/>
              <ssd:Connector name="b" kind="output"/>
            </ssd:Connectors>
          </ssd:SignalDictionaryReference>
        </ssd:Elements>
        <ssd:Connections>
          <ssd:Connection startElement="bus" startConnector="z" endElement="g2" endConnector="u">
            <ssc:LinearTransformation factor="0.5" offset="0.25"/>
          </ssd:Connection>
          <ssd:Connection startElement="bus" startConnector="n" endElement="g2" endConnector="n_in">
            <ssc:IntegerMappingTransformation><ssc:MapEntry source="1" target="7"/></ssc:IntegerMappingTransformation>
          </ssd:Connection>
          <ssd:Connection startElement="bus" startConnector="b" endElement="g2" endConnector="b_in"/>
        </ssd:Connections>
      </ssd:System>
    </ssd:Elements>
    <ssd:Connections>
      <ssd:Connection startElement="road" startConnector="z" endElement="bus" endConnector="z">
        <ssc:LinearTransformation factor="2" offset="0.5"/>
      </ssd:Connection>
      <ssd:Connection startElement="bus" startConnector="z" endElement="g1" endConnector="u">
        <ssc:LinearTransformation factor="3" offset="-1"/>
      </ssd:Connection>
      <ssd:Connection startElement="g1" startConnector="n_out" endElement="bus" endConnector="n"/>
      <ssd:Connection startElement="g1" startConnector="b_out" endElement="bus" endConnector="b"/>
    </ssd:Connections>
    <ssd:SignalDictionaries>
      <ssd:SignalDictionary name="signals"{source}>{inline}</ssd:SignalDictionary>
    </ssd:SignalDictionaries>
  </ssd:System>
"""

_DIRECT_SYSTEM = """  <ssd:System name="top">
    <ssd:Elements>
""" + _ROAD + """      <ssd:System name="sub">
        <ssd:Connectors>
          <ssd:Connector name="z" kind="input"><ssc:{R} unit="m"/></ssd:Connector>
          <ssd:Connector name="n" kind="input"><ssc:{I}/></ssd:Connector>
          <ssd:Connector name="b" kind="input"><ssc:Boolean/></ssd:Connector>
        </ssd:Connectors>
        <ssd:Elements>
""" + _G2 + """        </ssd:Elements>
        <ssd:Connections>
          <ssd:Connection startConnector="z" endElement="g2" endConnector="u"/>
          <ssd:Connection startConnector="n" endElement="g2" endConnector="n_in"/>
          <ssd:Connection startConnector="b" endElement="g2" endConnector="b_in"/>
        </ssd:Connections>
      </ssd:System>
    </ssd:Elements>
    <ssd:Connections>
      <ssd:Connection startElement="road" startConnector="z" endElement="g1" endConnector="u">
        <ssc:LinearTransformation factor="6" offset="1499"/>
      </ssd:Connection>
      <ssd:Connection startElement="road" startConnector="z" endElement="sub" endConnector="z">
        <ssc:LinearTransformation factor="1" offset="250.25"/>
      </ssd:Connection>
      <ssd:Connection startElement="g1" startConnector="n_out" endElement="sub" endConnector="n">
        <ssc:IntegerMappingTransformation><ssc:MapEntry source="1" target="7"/></ssc:IntegerMappingTransformation>
      </ssd:Connection>
      <ssd:Connection startElement="g1" startConnector="b_out" endElement="sub" endConnector="b"/>
    </ssd:Connections>
  </ssd:System>
"""


def _types(text: str, version: str) -> str:
    real, integer = ("Float64", "Int32") if version == "2.0" else ("Real", "Integer")
    return text.replace("{R}", real).replace("{I}", integer)


def dictionary_ssb(version: str) -> str:
    """The dictionary ``signals`` as an .ssb file of SSP ``version`` ("1.0" or "2.0")."""
    return ('<?xml version="1.0" encoding="UTF-8"?>\n<ssb:SignalDictionary '
            'xmlns:ssb="http://ssp-standard.org/SSP1/SystemStructureSignalDictionary" '
            f'xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon" version="{version}">\n'
            + _types(DICTIONARY_ENTRIES, version) + "</ssb:SignalDictionary>\n")


def dictionary_ssd(version: str, source: Optional[str] = None) -> str:
    """The system through the dictionary; ``source`` the .ssb URI, None for the dictionary inline."""
    if source is None:
        inline = (f'\n        <ssb:SignalDictionary version="{version}">\n' + DICTIONARY_ENTRIES
                  + "        </ssb:SignalDictionary>\n      ")
        system = _DICTIONARY_SYSTEM.replace("{source}", "").replace("{inline}", inline)
    else:
        system = _DICTIONARY_SYSTEM.replace("{source}", f' source="{source}"').replace("{inline}", "")
    return _types(_HEADER.format(version=version, name="dictionary") + system + _UNITS, version)


def direct_ssd(version: str) -> str:
    """The same system wired directly (the module doc's closed-form transformations)."""
    return _types(_HEADER.format(version=version, name="direct") + _DIRECT_SYSTEM + _UNITS, version)


def write_system(folder: Path, ssd: str, fmus: Mapping[str, Path], ssb: Optional[str] = None,
                 ssb_name: str = "signals.ssb") -> Path:
    """``folder`` with ``SystemStructure.ssd``, the mini FMUs in ``resources/`` and the .ssb (when given) there."""
    (folder / "resources").mkdir(parents=True, exist_ok=True)
    (folder / "SystemStructure.ssd").write_text(ssd, encoding="utf-8")
    for name in ("MiniRoad", "MiniGain"):
        shutil.copy(fmus[name], folder / "resources" / f"{name}.fmu")
    if ssb is not None:
        (folder / "resources" / ssb_name).write_text(ssb, encoding="utf-8")
    return folder
