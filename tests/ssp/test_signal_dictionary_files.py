"""SSP signal dictionaries as files (no FMU opened): inline ``ssd:SignalDictionaries`` and .ssb files read into the
model (types, units, SSP 2.0 dimensions), written back (read -> write -> read gives the same system), and the
malformed ones refused in one line naming the file and element.

Source: SSP 2.0 sections "SignalDictionaries", "SignalDictionaryReference" and "SSB"; the SSB schemas (SSP 1.0:
FMPy's copy; SSP 2.0: src/cargo_cosim/ssp/schema/ssp2). The system is support/signal_dictionary_systems.py.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import pytest

from cargo_cosim.errors import SspSchemaError
from cargo_cosim.ssp import read_ssb, ssb_to_xml, write_ssb
from cargo_cosim.ssp.flat import VariableType
from cargo_cosim.ssp.model import (
    BaseUnit,
    ConnectorKind,
    DictionaryEntry,
    EnumerationType,
    SignalDictionary,
    SignalDictionaryReference,
    System,
    Unit,
)
from cargo_cosim.ssp.reader import parse_ssb, parse_ssd
from cargo_cosim.ssp.writer import ssd_to_xml
from cargo_cosim.ssp.xmlsafe import parse_bytes

from support.signal_dictionary_systems import dictionary_ssb, dictionary_ssd

_SSB = 'xmlns:ssb="http://ssp-standard.org/SSP1/SystemStructureSignalDictionary"'


def _ssd(text: str):
    return parse_ssd(parse_bytes(text.encode(), "test.ssd"), None)


@pytest.mark.parametrize("source", [None, "resources/signals.ssb"], ids=["inline", "ssb-source"])
@pytest.mark.parametrize("version", ["1.0", "2.0"])
def test_the_reader_sees_the_dictionary_and_the_references(version, source):
    ssd = _ssd(dictionary_ssd(version, source))
    top = ssd.system
    (definition,) = top.signal_dictionaries
    assert (definition.name, definition.source) == ("signals", source)
    bus = top.element("bus")
    assert isinstance(bus, SignalDictionaryReference) and bus.dictionary == "signals"
    assert [(c.name, c.kind) for c in bus.connectors] == [("z", ConnectorKind.INOUT), ("n", ConnectorKind.INPUT),
                                                          ("b", ConnectorKind.INPUT)]
    sub = top.element("sub")
    assert isinstance(sub, System) and isinstance(sub.element("bus"), SignalDictionaryReference)
    if source is None:
        assert definition.inline is not None and definition.inline.version == version
        real, integer = ("Float64", "Int32") if version == "2.0" else (None, None)
        assert definition.inline.entries == (DictionaryEntry("z", VariableType.REAL, "km", None, real),
                                             DictionaryEntry("n", VariableType.INTEGER, None, None, integer),
                                             DictionaryEntry("b", VariableType.BOOLEAN))
        assert definition.inline.units == (Unit("km", BaseUnit(m=1, factor=1000.0)),)
    else:
        assert definition.inline is None


@pytest.mark.parametrize("source", [None, "resources/signals.ssb"], ids=["inline", "ssb-source"])
@pytest.mark.parametrize("version", ["1.0", "2.0"])
def test_round_trip_read_write_read_gives_the_same_system(version, source):
    first = _ssd(dictionary_ssd(version, source))
    written = ssd_to_xml(first)
    again = parse_ssd(parse_bytes(written, "written.ssd"), None)
    assert again.system == first.system and again.version == version
    assert ssd_to_xml(again) == written  # and writing it again gives the same bytes
    if source is None:
        assert b"<ssb:SignalDictionary" in written  # the ssb prefix, as libcosim-style readers match names


# an SSP 2.0 dictionary with what SSP 2.0 adds: array entries (ssc:Dimension), FMI 3.0 types, an enumeration
SSB_2 = f"""<?xml version="1.0" encoding="UTF-8"?>
<ssb:SignalDictionary {_SSB} xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon" version="2.0">
  <ssb:DictionaryEntry name="pose"><ssc:Float64 unit="m"/><ssc:Dimension size="2"/><ssc:Dimension size="3"/>
  </ssb:DictionaryEntry>
  <ssb:DictionaryEntry name="count"><ssc:UInt32/></ssb:DictionaryEntry>
  <ssb:DictionaryEntry name="gear"><ssc:Enumeration name="Gear"/></ssb:DictionaryEntry>
  <ssb:Enumerations><ssc:Enumeration name="Gear"><ssc:Item name="low" value="1"/><ssc:Item name="high" value="2"/>
  </ssc:Enumeration></ssb:Enumerations>
  <ssb:Units><ssc:Unit name="m"><ssc:BaseUnit m="1"/></ssc:Unit></ssb:Units>
</ssb:SignalDictionary>
"""


def test_an_ssb_file_round_trips_with_dimensions_types_and_enumerations(tmp_path):
    path = tmp_path / "bus.ssb"
    path.write_text(SSB_2, encoding="utf-8")
    first = read_ssb(path)
    assert first == SignalDictionary(
        entries=(DictionaryEntry("pose", VariableType.REAL, "m", None, "Float64", (2, 3)),
                 DictionaryEntry("count", VariableType.INT64, None, None, "UInt32"),
                 DictionaryEntry("gear", VariableType.ENUMERATION, None, "Gear")),
        units=(Unit("m", BaseUnit(m=1)),), enumerations=(EnumerationType("Gear", (("low", 1), ("high", 2))),),
        version="2.0", source_file=path)
    out = write_ssb(first, tmp_path / "again.ssb")
    assert read_ssb(out) == replace(first, source_file=out)
    assert ssb_to_xml(read_ssb(out)) == out.read_bytes()


def test_the_ssb_schema_follows_the_version():
    # ssc:Dimension exists in SSP 2.0 only: a schema error under version="1.0"
    text = SSB_2.replace('version="2.0">', 'version="1.0">', 1).replace("Float64", "Real")
    with pytest.raises(SspSchemaError, match=r"bus\.ssb: does not validate against the SSP 1\.0 schema "
                                             r"SystemStructureSignalDictionary\.xsd"):
        parse_ssb(parse_bytes(text.encode(), "bus.ssb"), Path("bus.ssb"))
    assert parse_ssb(parse_bytes(dictionary_ssb("1.0").encode(), "ok.ssb"), None).version == "1.0"


_INLINE_OPEN = '<ssd:SignalDictionary name="signals">'

BAD = {
    "source-and-inline": ((_INLINE_OPEN, '<ssd:SignalDictionary name="signals" source="resources/signals.ssb">'),
                          "system 'top': signal dictionary 'signals': needs either a source or inline "
                          "ssb:SignalDictionary content (both given)"),
    "neither": ((' source="resources/signals.ssb"', ""),
                "signal dictionary 'signals': needs either a source or inline ssb:SignalDictionary content "
                "(neither given)"),
    "other-type": ((_INLINE_OPEN, '<ssd:SignalDictionary name="signals" type="text/csv">'),
                   "signal dictionary 'signals': type 'text/csv' is not supported (only "
                   "application/x-ssp-signal-dictionary)"),
    "duplicate-entry": (('<ssb:DictionaryEntry name="b">', '<ssb:DictionaryEntry name="n">'),
                        "signal dictionary 'signals': duplicate dictionary entry names ['n']"),
    "inline-not-ssb": (('<ssb:SignalDictionary version="1.0">', f'<ssb:Other {_SSB}><ssb:SignalDictionary '
                                                                 'version="1.0">'),
                       "inline content must be an ssb:SignalDictionary element"),
    "inline-invalid": (('<ssb:SignalDictionary version="1.0">', "<ssb:SignalDictionary>"),
                       "does not validate against the SSP 1.0 schema SystemStructureSignalDictionary.xsd"),
}


def _bad(case: str) -> str:
    (old, new), _ = BAD[case]
    text = dictionary_ssd("1.0", "resources/signals.ssb" if case == "neither" else None)
    assert text.count(old) == 1, case
    return text.replace(old, new)


@pytest.mark.parametrize("case", sorted(BAD))
def test_malformed_dictionaries_are_refused_in_one_line(case):
    text = _bad(case)
    if case == "inline-not-ssb":
        text = text.replace("</ssb:SignalDictionary>\n      </ssd:SignalDictionary>",
                            "</ssb:SignalDictionary></ssb:Other>\n      </ssd:SignalDictionary>")
    with pytest.raises(SspSchemaError) as info:
        _ssd(text)
    assert BAD[case][1] in str(info.value) and "\n" not in str(info.value)


def test_parameter_bindings_on_a_reference_are_refused():
    text = dictionary_ssd("1.0").replace(
        '<ssd:Connector name="b" kind="input"/>\n        </ssd:Connectors>',
        '<ssd:Connector name="b" kind="input"/>\n        </ssd:Connectors><ssd:ParameterBindings>'
        '<ssd:ParameterBinding source="resources/x.ssv"/></ssd:ParameterBindings>', 1)
    with pytest.raises(SspSchemaError, match=r"signal dictionary reference 'bus': ParameterBindings on a signal "
                                             r"dictionary reference are not supported"):
        _ssd(text)


def test_a_clock_entry_is_refused_naming_it():
    text = dictionary_ssd("2.0").replace('<ssb:DictionaryEntry name="b"><ssc:Boolean/>',
                                         '<ssb:DictionaryEntry name="b"><ssc:Clock/>')
    with pytest.raises(SspSchemaError, match=r"signal dictionary 'signals': dictionary entry 'b': clocks are not "
                                             r"supported"):
        _ssd(text)
