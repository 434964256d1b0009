"""SSP signal dictionaries on the mini FMUs: a system wired through a dictionary (inline, an .ssb file beside the
.ssd, an .ssb inside an .ssp archive; SSP 1.0 and 2.0) runs exactly as the same system wired directly, and bad
dictionaries are refused in one line (``run_ssp``: exit 2). The system and its closed form:
``support/signal_dictionary_systems.py``."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

from cargo_cosim.cli import run_ssp_main
from cargo_cosim.errors import SspError
from cargo_cosim.master import Algorithm, Extrapolation, SimulationSettings, simulate
from cargo_cosim.ssp import load_system
from cargo_cosim.ssp.flat import FlatConnection, VariableRef, VariableType
from cargo_cosim.ssp.writer import pack_system

from support.signal_dictionary_systems import dictionary_ssb, dictionary_ssd, direct_ssd, write_system

VERSIONS = ["1.0", "2.0"]
PLACEMENTS = ["inline", "ssb-beside-ssd", "ssb-in-archive"]
SETTINGS = SimulationSettings(step_size_s=0.1, extrapolation=Extrapolation.NONE, algorithm=Algorithm.GAUSS_SEIDEL)


def _system(tmp_path: Path, fmus, version: str, placement: str) -> Path:
    """The dictionary system as ``placement`` says: a folder (inline, or .ssb in resources/) or a packed .ssp."""
    folder = tmp_path / f"dictionary-{version}-{placement}"
    if placement == "inline":
        return write_system(folder, dictionary_ssd(version), fmus)
    write_system(folder, dictionary_ssd(version, "resources/signals.ssb"), fmus, dictionary_ssb(version))
    if placement == "ssb-beside-ssd":
        return folder / "SystemStructure.ssd"  # a bare .ssd: the .ssb resolves beside it
    fmu_names = {f"{name}.fmu": folder / "resources" / f"{name}.fmu" for name in ("MiniRoad", "MiniGain")}
    for fmu in fmu_names.values():  # pack_system takes the FMUs from fmu_paths, the .ssb from resources/
        fmu.rename(fmu.with_suffix(".built"))
    return pack_system(folder, {k: v.with_suffix(".built") for k, v in fmu_names.items()}, tmp_path / "d.ssp")


def _sorted(connections):
    return sorted(connections, key=lambda c: (str(c.target), str(c.source)))


def _ref(text: str) -> VariableRef:
    owner, _, name = text.rpartition(".")
    return VariableRef(owner, name)


# the closed form of support/signal_dictionary_systems.py: g1.u = 6 z + 1499, sub.g2.u = z + 250.25, n mapped 1 -> 7
EXPECTED = _sorted([
    FlatConnection(_ref("road.z"), _ref("g1.u"), VariableType.REAL, 6.0, 1499.0),
    FlatConnection(_ref("road.z"), _ref("sub.g2.u"), VariableType.REAL, 1.0, 250.25),
    FlatConnection(_ref("g1.n_out"), _ref("sub.g2.n_in"), VariableType.INTEGER, mapping={1: 7}),
    FlatConnection(_ref("g1.b_out"), _ref("sub.g2.b_in"), VariableType.BOOLEAN),
])


@pytest.mark.parametrize("placement", PLACEMENTS)
@pytest.mark.parametrize("version", VERSIONS)
def test_a_dictionary_flattens_to_the_closed_form_connections(mini_fmus, tmp_path, version, placement):
    flat = load_system(_system(tmp_path, mini_fmus, version, placement))
    assert _sorted(flat.connections) == EXPECTED  # exact: every factor and offset as the closed form
    direct = load_system(write_system(tmp_path / f"direct-{version}", direct_ssd(version), mini_fmus))
    assert _sorted(direct.connections) == EXPECTED


@pytest.mark.parametrize("placement", PLACEMENTS)
@pytest.mark.parametrize("version", VERSIONS)
def test_through_a_dictionary_runs_exactly_as_wired_directly(mini_fmus, tmp_path, version, placement):
    through = simulate(load_system(_system(tmp_path, mini_fmus, version, placement)), SETTINGS)
    direct = simulate(load_system(write_system(tmp_path / f"direct-{version}", direct_ssd(version), mini_fmus)),
                      SETTINGS)
    assert through.failure is None and direct.failure is None
    assert through.names == direct.names and len(through.time_s) == 11
    np.testing.assert_array_equal(through.values, direct.values)  # difference 0
    # and what the readers get, by hand (Gauss-Seidel, no extrapolation; MiniGain: y = 2 u, n_out = n_in + 1,
    # b_out = not b_in; MiniRoad: z = 0.0005 sin(2 pi 0.33 t))
    z = 0.0005 * np.sin(2 * np.pi * 0.33 * through.time_s[1:])
    np.testing.assert_allclose(through.column("g1.y")[1:], 2.0 * (6.0 * z + 1499.0), rtol=1e-15)
    np.testing.assert_allclose(through.column("sub.g2.y")[1:], 2.0 * (z + 250.25), rtol=1e-15)
    assert through.column("sub.g2.n_out")[1:].tolist() == [8] * 10  # g1.n_out = 1, mapped to 7 by the reader's leg
    assert through.column("sub.g2.b_out")[1:].tolist() == [0] * 10


_WRITE_Z = ('<ssd:Connection startElement="road" startConnector="z" endElement="bus" endConnector="z">\n'
            '        <ssc:LinearTransformation factor="2" offset="0.5"/>\n      </ssd:Connection>')
_SUB_REFERENCE = '<ssd:SignalDictionaryReference name="bus" dictionary="signals">\n            <ssd:Connectors>'

# (edit of the SSP 1.0 inline system, what the one line must say)
BAD = {
    "entry-not-in-dictionary": (
        ('<ssd:Connector name="b" kind="input"/>', '<ssd:Connector name="b" kind="input"/>'
                                                    '<ssd:Connector name="speed" kind="input"/>'),
        "signal dictionary reference 'bus': connector 'speed' names no entry of signal dictionary 'signals' of "
        "system 'top' (entries: z, n, b)"),
    "dictionary-not-found": (
        (_SUB_REFERENCE, _SUB_REFERENCE.replace('"signals"', '"signal"')),
        "signal dictionary reference 'sub.bus': dictionary 'signal' not found in system 'sub' or any system above "
        "it"),
    "two-writers": (
        ('<ssd:Connection startElement="g1" startConnector="n_out"',
         '<ssd:Connection startElement="g1" startConnector="y" endElement="bus" endConnector="z"/>'
         '<ssd:Connection startElement="g1" startConnector="n_out"'),
        "entry 'z' of signal dictionary 'signals' of system 'top' has 2 writers (g1.y, road.z); an entry takes one "
        "writer"),
    "reader-without-writer": (
        (_WRITE_Z, ""),
        "entry 'z' of signal dictionary 'signals' of system 'top' is read by g1.u, sub.g2.u but has no writer"),
    "connector-type-differs-from-entry": (
        ('<ssd:Connector name="n" kind="input"><ssc:Integer/>', '<ssd:Connector name="n" kind="input"><ssc:Real/>'),
        "signal dictionary reference 'bus': connector 'n' (entry 'n' of signal dictionary 'signals' of system "
        "'top'): type mismatch: the connector is Real, the entry Integer"),
    "reader-type-differs-from-entry": (
        ('startElement="bus" startConnector="b" endElement="g2" endConnector="b_in"',
         'startElement="bus" startConnector="n" endElement="g2" endConnector="b_in"'),
        "connection bus.n -> g2.b_in in system 'sub': type mismatch Integer -> Boolean"),
    "unit-differs-from-entry": (
        ('<ssd:Connector name="z" kind="output"><ssc:Real unit="km"/>',
         '<ssd:Connector name="z" kind="output"><ssc:Real unit="m"/>'),
        "signal dictionary reference 'sub.bus': connector 'z' (entry 'z' of signal dictionary 'signals' of system "
        "'top'): unit 'm' differs from the entry's unit 'km'"),
    "dictionary-of-a-subsystem-is-not-seen-above-it": (
        ('<ssd:SignalDictionaryReference name="bus" dictionary="signals">\n        <ssd:Connectors>',
         '<ssd:SignalDictionaryReference name="bus" dictionary="inner">\n        <ssd:Connectors>'),
        "signal dictionary reference 'bus': dictionary 'inner' not found in system 'top' or any system above it"),
}


def _bad_system(tmp_path: Path, fmus, case: str) -> Path:
    (old, new), _ = BAD[case]
    ssd = dictionary_ssd("1.0")
    assert ssd.count(old) == 1, case  # the edit hits exactly one place of the system
    ssd = ssd.replace(old, new)
    if case == "dictionary-of-a-subsystem-is-not-seen-above-it":  # "inner" is defined, but in sub only
        ssd = ssd.replace("</ssd:Connections>\n      </ssd:System>", "</ssd:Connections>\n        "
                          '<ssd:SignalDictionaries><ssd:SignalDictionary name="inner" source="resources/x.ssb"/>'
                          "</ssd:SignalDictionaries>\n      </ssd:System>")
    return write_system(tmp_path / case, ssd, fmus, dictionary_ssb("1.0") if "inner" in ssd else None, "x.ssb")


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_dictionaries_are_refused_in_one_line(mini_fmus, tmp_path, case):
    folder = _bad_system(tmp_path, mini_fmus, case)
    with pytest.raises(SspError) as info:
        load_system(folder)
    message = str(info.value)
    assert BAD[case][1] in message and "\n" not in message
    assert str(folder / "SystemStructure.ssd") in message  # names the file
    assert len(getattr(info.value, "problems", (message,))) == 1  # that problem and no other


def test_a_missing_or_invalid_ssb_is_named(mini_fmus, tmp_path):
    folder = write_system(tmp_path / "missing", dictionary_ssd("1.0", "resources/nope.ssb"), mini_fmus)
    with pytest.raises(SspError, match=r"signal dictionary 'signals' of system 'top': source 'resources/nope.ssb' "
                                       r"not found"):
        load_system(folder)
    folder = write_system(tmp_path / "invalid", dictionary_ssd("1.0", "resources/signals.ssb"), mini_fmus,
                          dictionary_ssb("1.0").replace('" version="1.0">', '">'))
    with pytest.raises(SspError, match=r"signals\.ssb: does not validate against the SSP 1\.0 schema "
                                       r"SystemStructureSignalDictionary\.xsd: .*version"):
        load_system(folder)


def test_a_subsystem_dictionary_shadows_the_one_above(mini_fmus, tmp_path):
    # sub defines its own "signals" (SSD: the lookup starts in the reference's own system): sub.bus now reaches
    # that one, which nobody writes
    ssd = dictionary_ssd("1.0").replace(
        "</ssd:Connections>\n      </ssd:System>",
        '</ssd:Connections>\n        <ssd:SignalDictionaries><ssd:SignalDictionary name="signals" '
        'source="resources/signals.ssb"/></ssd:SignalDictionaries>\n      </ssd:System>')
    folder = write_system(tmp_path / "shadow", ssd, mini_fmus, dictionary_ssb("1.0"))
    with pytest.raises(SspError, match=r"entry 'z' of signal dictionary 'signals' of system 'sub' is read by "
                                       r"sub\.g2\.u but has no writer"):
        load_system(folder)


def test_a_parameter_value_for_a_reference_is_refused(mini_fmus, tmp_path):
    binding = ('<ssd:ParameterBindings><ssd:ParameterBinding><ssd:ParameterValues><ssv:ParameterSet version="1.0" '
               'name="p" xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues"><ssv:Parameters>'
               '<ssv:Parameter name="bus.z"><ssv:Real value="1"/></ssv:Parameter></ssv:Parameters></ssv:ParameterSet>'
               '</ssd:ParameterValues></ssd:ParameterBinding></ssd:ParameterBindings>')
    ssd = dictionary_ssd("1.0").replace('<ssd:System name="top">', '<ssd:System name="top">' + binding, 1)
    folder = write_system(tmp_path / "binding", ssd, mini_fmus)
    with pytest.raises(SspError, match=r"SystemStructure\.ssd: element 'top' binding 1: parameter 'bus\.z' = 1\.0: "
                                       r"'z' of 'bus' is a signal dictionary entry, not a parameter"):
        load_system(folder)


def test_run_ssp_refuses_a_bad_dictionary_with_exit_2(mini_fmus, tmp_path, capsys):
    folder = _bad_system(tmp_path, mini_fmus, "two-writers")
    code = run_ssp_main([str(folder), "--step-size", "0.1", "--output", str(tmp_path / "r.csv")])
    out, err = capsys.readouterr()
    assert code == 2 and "Traceback" not in err
    assert len(err.strip().splitlines()) == 1 and BAD["two-writers"][1] in err
    assert not (tmp_path / "r.csv").exists()


# -- SSP 2.0 array and wide-integer entries (the Wide3 FMU of tests/support: vec_out = vec_in + k gains) ---------------
_WIDE = '''<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
    xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"
    xmlns:ssb="http://ssp-standard.org/SSP1/SystemStructureSignalDictionary" version="2.0" name="wide">
  <ssd:System name="wide">
    <ssd:Elements>{components}{reference}</ssd:Elements>
    <ssd:Connections>{connections}</ssd:Connections>{dictionaries}
  </ssd:System>
  <ssd:DefaultExperiment startTime="0" stopTime="1"/>
</ssd:SystemStructureDescription>
'''
_WIDE_CONNECTORS = ('<ssd:Connectors><ssd:Connector name="vec_{d}" kind="{k}"><ssc:Float64/><ssc:Dimension size="3"/>'
                    '</ssd:Connector><ssd:Connector name="u64_{d}" kind="{k}"><ssc:UInt64/></ssd:Connector>'
                    '</ssd:Connectors>')
_WIDE_COMPONENTS = "".join(
    f'<ssd:Component name="{name}" source="resources/Wide3.fmu">{_WIDE_CONNECTORS.format(d=d, k=k)}</ssd:Component>'
    for name, d, k in (("a", "out", "output"), ("b", "in", "input")))


def _connection(start: str, end: str) -> str:
    (se, sc), (ee, ec) = start.split("."), end.split(".")
    return f'<ssd:Connection startElement="{se}" startConnector="{sc}" endElement="{ee}" endConnector="{ec}"/>'


def _wide_system(folder: Path, wide3_fmu: Path, through_dictionary: bool) -> Path:
    if through_dictionary:
        text = _WIDE.format(
            components=_WIDE_COMPONENTS,
            reference='<ssd:SignalDictionaryReference name="bus" dictionary="wide"><ssd:Connectors>'
                      '<ssd:Connector name="vec" kind="inout"/><ssd:Connector name="u64" kind="inout"/>'
                      '</ssd:Connectors></ssd:SignalDictionaryReference>',
            connections="".join(_connection(s, e) for s, e in (("a.vec_out", "bus.vec"), ("bus.vec", "b.vec_in"),
                                                               ("a.u64_out", "bus.u64"), ("bus.u64", "b.u64_in"))),
            dictionaries='<ssd:SignalDictionaries><ssd:SignalDictionary name="wide"><ssb:SignalDictionary '
                         'version="2.0"><ssb:DictionaryEntry name="vec"><ssc:Float64/><ssc:Dimension size="3"/>'
                         '</ssb:DictionaryEntry><ssb:DictionaryEntry name="u64"><ssc:UInt64/></ssb:DictionaryEntry>'
                         '</ssb:SignalDictionary></ssd:SignalDictionary></ssd:SignalDictionaries>')
    else:
        text = _WIDE.format(components=_WIDE_COMPONENTS, reference="", dictionaries="", connections=(
            _connection("a.vec_out", "b.vec_in") + _connection("a.u64_out", "b.u64_in")))
    (folder / "resources").mkdir(parents=True)
    shutil.copy(wide3_fmu, folder / "resources" / "Wide3.fmu")
    (folder / "SystemStructure.ssd").write_text(text, encoding="utf-8")
    return folder


def test_an_array_and_a_uint64_entry_run_as_wired_directly(wide3_fmu, tmp_path):
    through = load_system(_wide_system(tmp_path / "through", wide3_fmu, True))
    direct = load_system(_wide_system(tmp_path / "direct", wide3_fmu, False))
    assert _sorted(through.connections) == _sorted(direct.connections)
    assert sorted(f"{c.source} -> {c.target}" for c in through.connections) == [
        "a.u64_out -> b.u64_in", "a.vec_out[1] -> b.vec_in[1]", "a.vec_out[2] -> b.vec_in[2]",
        "a.vec_out[3] -> b.vec_in[3]"]  # an array entry: one connection per element, row-major
    settings = SimulationSettings(step_size_s=0.1)
    a, b = simulate(through, settings), simulate(direct, settings)
    assert a.failure is None and a.names == b.names
    np.testing.assert_array_equal(a.values, b.values)
    # b's vec_in is a's vec_out of the same step (Gauss-Seidel): 1 2 3 + k (gains 1 1 1), so b.vec_out[1] = 1 + 2k
    assert a.column("b.vec_out[1]")[1:].tolist() == [1.0 + 2 * k for k in range(1, 11)]


def test_an_array_entry_and_a_scalar_connector_are_refused(wide3_fmu, tmp_path):
    folder = _wide_system(tmp_path / "mismatch", wide3_fmu, True)
    ssd = folder / "SystemStructure.ssd"
    ssd.write_text(ssd.read_text().replace('<ssd:Connector name="vec" kind="inout"/>',
                                           '<ssd:Connector name="vec" kind="inout"><ssc:Float64/>'
                                           '<ssc:Dimension size="2"/></ssd:Connector>'))
    with pytest.raises(SspError, match=r"signal dictionary reference 'bus': connector 'vec' \(entry 'vec' of signal "
                                       r"dictionary 'wide' of system 'wide'\): array size mismatch: the connector "
                                       r"has dimensions 2, the entry 3"):
        load_system(folder)


# -- a writer in the subsystem, its reader one system up, the writer's value reaching the entry through sub's output --
_UPWARD = '''<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
    xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"
    xmlns:ssb="http://ssp-standard.org/SSP1/SystemStructureSignalDictionary" version="1.0" name="upward">
  <ssd:System name="top">
    <ssd:Elements>
      <ssd:Component name="road" source="resources/MiniRoad.fmu">
        <ssd:Connectors><ssd:Connector name="z" kind="output"/></ssd:Connectors>
      </ssd:Component>
      <ssd:Component name="g1" source="resources/MiniGain.fmu">
        <ssd:Connectors><ssd:Connector name="u" kind="input"/></ssd:Connectors>
      </ssd:Component>
      <ssd:SignalDictionaryReference name="bus" dictionary="signals">
        <ssd:Connectors><ssd:Connector name="y" kind="output"/><ssd:Connector name="y2" kind="inout"/></ssd:Connectors>
      </ssd:SignalDictionaryReference>
      <ssd:System name="sub">
        <ssd:Connectors>
          <ssd:Connector name="u" kind="input"/><ssd:Connector name="y2" kind="output"/>
        </ssd:Connectors>
        <ssd:Elements>
          <ssd:Component name="g2" source="resources/MiniGain.fmu">
            <ssd:Connectors>
              <ssd:Connector name="u" kind="input"/><ssd:Connector name="y" kind="output"/>
            </ssd:Connectors>
          </ssd:Component>
          <ssd:SignalDictionaryReference name="bus" dictionary="signals">
            <ssd:Connectors><ssd:Connector name="y" kind="input"/></ssd:Connectors>
          </ssd:SignalDictionaryReference>
        </ssd:Elements>
        <ssd:Connections>
          <ssd:Connection startConnector="u" endElement="g2" endConnector="u"/>
          <ssd:Connection startElement="g2" startConnector="y" endElement="bus" endConnector="y">
            <ssc:LinearTransformation factor="4" offset="0.5"/>
          </ssd:Connection>
          <ssd:Connection startElement="g2" startConnector="y" endConnector="y2"/>
        </ssd:Connections>
      </ssd:System>
    </ssd:Elements>
    <ssd:Connections>
      <ssd:Connection startElement="road" startConnector="z" endElement="sub" endConnector="u"/>
      <ssd:Connection startElement="bus" startConnector="y" endElement="g1" endConnector="u">
        <ssc:LinearTransformation factor="0.25" offset="-1"/>
      </ssd:Connection>
      <ssd:Connection startElement="sub" startConnector="y2" endElement="bus" endConnector="y2"/>
    </ssd:Connections>
    <ssd:SignalDictionaries>
      <ssd:SignalDictionary name="signals">
        <ssb:SignalDictionary version="1.0">
          <ssb:DictionaryEntry name="y"><ssc:Real/></ssb:DictionaryEntry>
          <ssb:DictionaryEntry name="y2"><ssc:Real/></ssb:DictionaryEntry>
        </ssb:SignalDictionary>
      </ssd:SignalDictionary>
    </ssd:SignalDictionaries>
  </ssd:System>
</ssd:SystemStructureDescription>
'''


def test_a_subsystem_writes_an_entry_its_parent_reads(mini_fmus, tmp_path):
    # g1.u = 0.25 (4 g2.y + 0.5) - 1 = g2.y - 0.875 (no units anywhere); y2 is written through sub's output
    # connector (sub.g2.y -> sub.y2 -> bus.y2) and read by nobody: no connection, and no error
    flat = load_system(write_system(tmp_path / "upward", _UPWARD, mini_fmus))
    assert _sorted(flat.connections) == _sorted([
        FlatConnection(_ref("road.z"), _ref("sub.g2.u")),
        FlatConnection(_ref("sub.g2.y"), _ref("g1.u"), VariableType.REAL, 1.0, -0.875),
    ])



def test_an_array_entry_element_with_two_writers_or_none_is_refused(wide3_fmu, tmp_path):
    """Writers are counted per element of an array entry (one writer each); an element read but written by no
    connection is named (the entry with its reader)."""
    folder = _wide_system(tmp_path / "two", wide3_fmu, True)
    ssd = folder / "SystemStructure.ssd"
    text = ssd.read_text()
    # a second Wide3 'c' written into the same entry as a: every element of 'vec' gets two writers
    second = (f'<ssd:Component name="c" source="resources/Wide3.fmu">{_WIDE_CONNECTORS.format(d="out", k="output")}'
              '</ssd:Component>')
    ssd.write_text(text.replace("</ssd:Elements>", second + "</ssd:Elements>").replace(
        _connection("a.vec_out", "bus.vec"), _connection("a.vec_out", "bus.vec") + _connection("c.vec_out", "bus.vec")))
    with pytest.raises(SspError, match=r"entry 'vec' of signal dictionary 'wide'.*\[1\] has 2 writers "
                                       r"\(a\.vec_out\[1\], c\.vec_out\[1\]\)"):
        load_system(folder)
    # only element 2 written (endIndices restrict the writer's end to one element): elements 1 and 3 have no writer
    ssd.write_text(text.replace(
        _connection("a.vec_out", "bus.vec"),
        '<ssd:Connection startElement="a" startConnector="vec_out" startIndices="2" endElement="bus" '
        'endConnector="vec" endIndices="2"/>'))
    with pytest.raises(SspError, match=r"entry 'vec' .* is read by b\.vec_in\[1\], b\.vec_in\[3\] but has no writer"):
        load_system(folder)
