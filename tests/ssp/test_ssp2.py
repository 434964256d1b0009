"""SSP 2.0 documents (issue 13): validated against the vendored SSP 2.0 schemas, the FMI 3.0 connector types
mapped to the master's types, round trip through the writer, and bad input refused in one line (exit 2).

Sources: the SSP 2.0 schemas (modelica/ssp-standard tag v2.0, src/cargo_cosim/ssp/schema/ssp2); the FMI 3.0
native FMUs of this repository (models/<Model>/, built by the ``built_native_fmus`` fixture).
"""

from __future__ import annotations

import io
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from cargo_cosim.cargo.system import PARAMETER_SETS, SSP2_DIR
from cargo_cosim.errors import SspSchemaError
from cargo_cosim.ssp import read_ssd, read_ssv
from cargo_cosim.ssp.flat import VariableType
from cargo_cosim.ssp.reader import parse_ssd, parse_ssv
from cargo_cosim.ssp.writer import ssd_to_xml, ssv_to_xml
from cargo_cosim.ssp.xmlsafe import parse_bytes

from support.ssp_toys import SSD_HEADER

REPO = Path(__file__).resolve().parents[2]
SSP2 = REPO / "ssp" / SSP2_DIR
SCHEMAS = REPO / "src" / "cargo_cosim" / "ssp" / "schema" / "ssp2"


def test_vendored_schemas_keep_their_license() -> None:
    names = sorted(p.name for p in SCHEMAS.glob("*.xsd"))
    assert names == ["SystemStructureCommon.xsd", "SystemStructureDescription.xsd",
                     "SystemStructureDescription11.xsd", "SystemStructureParameterMapping.xsd",
                     "SystemStructureParameterValues.xsd", "SystemStructureSignalDictionary.xsd"]
    for path in SCHEMAS.glob("*.xsd"):
        text = path.read_text(encoding="utf-8")
        assert 'Modelica Association Project "SSP"' in text and "Redistribution and use" in text, path.name
        assert "Version: 2.0" in text, path.name
    assert "BSD" in (SCHEMAS / "LICENSE.txt").read_text(encoding="utf-8")


def test_our_ssp2_files_are_ssp2_with_fmi3_types() -> None:
    ssd = read_ssd(SSP2 / "SystemStructure.ssd")
    assert ssd.version == "2.0"
    road = next(c for c in ssd.system.elements if c.name == "road")
    assert road.source == "resources/RoadProfileC3.fmu"
    z = road.connector("z")
    assert (z.declared_type, z.type, z.unit) == ("Float64", VariableType.REAL, "m")
    mixed = read_ssd(SSP2 / "mixed.ssd")
    vehicle = next(c for c in mixed.system.elements if c.name == "vehicle")
    assert vehicle.source == "resources/VehicleSuspension.fmu"  # FMI 2.0 pythonfmu: SSP 1.0 type names
    assert vehicle.connector("z_road").declared_type is None
    for name in PARAMETER_SETS:
        assert read_ssv(SSP2 / "resources" / f"{name}.ssv").version == "2.0"


@pytest.mark.parametrize("name", ["SystemStructure.ssd", "literal-eq13.ssd", "mixed.ssd"])
def test_round_trip_read_write_read_gives_the_same_system(name: str) -> None:
    first = read_ssd(SSP2 / name)
    written = ssd_to_xml(first)
    assert written == (SSP2 / name).read_bytes()
    again = parse_ssd(parse_bytes(written, name), None)
    assert again.system == first.system and again.version == "2.0"


def _ssd(version: str, connector_type: str) -> bytes:
    return (SSD_HEADER.format(version=version, name="t")
            + '<ssd:System name="s"><ssd:Connectors><ssd:Connector name="x" kind="input">'
            + connector_type + "</ssd:Connector></ssd:Connectors></ssd:System>"
            "</ssd:SystemStructureDescription>").encode()


def test_the_schema_follows_the_document_version() -> None:
    # Float64 exists in SSP 2.0 only: accepted under version="2.0", a schema error under version="1.0"
    ok = parse_ssd(parse_bytes(_ssd("2.0", "<ssc:Float64/>"), "v2"), None)
    assert ok.system.connectors[0].declared_type == "Float64"
    with pytest.raises(SspSchemaError, match="SSP 1.0 schema"):
        parse_ssd(parse_bytes(_ssd("1.0", "<ssc:Float64/>"), "v1"), None)


def test_an_array_connector_keeps_its_dimensions() -> None:
    connector = parse_ssd(parse_bytes(_ssd("2.0", '<ssc:Float64/><ssc:Dimension size="2"/><ssc:Dimension size="3"/>'),
                                      "t.ssd"), None).system.connectors[0]
    assert connector.dimensions == (2, 3) and connector.declared_type == "Float64"


@pytest.mark.parametrize("element, master_type", [
    ("<ssc:Int64/>", VariableType.INT64), ("<ssc:UInt32/>", VariableType.INT64),
    ("<ssc:UInt64/>", VariableType.UINT64), ("<ssc:Binary/>", VariableType.BINARY),
], ids=["int64", "uint32", "uint64", "binary"])
def test_ssp2_wide_integer_and_binary_connectors_keep_their_type(element: str, master_type: VariableType) -> None:
    # each travels in a master type that holds it exactly (VariableType's doc); the element name is kept
    connector = parse_ssd(parse_bytes(_ssd("2.0", element), "t.ssd"), None).system.connectors[0]
    assert connector.type is master_type
    assert connector.declared_type == element[5:-2]


@pytest.mark.parametrize("element, says", [
    ("<ssc:Clock/>", "clocks are not supported"),
    ("<ssc:Float64/><ssc:Dimension/>", "an unspecified array size is not supported"),
    ('<ssc:Float64/><ssc:Dimension size="3" sizeConnector="n"/>', "has both size='3' and sizeConnector='n'"),
], ids=["clock", "array-of-unspecified-size", "size-and-size-connector"])
def test_unsupported_ssp2_connectors_are_refused_naming_the_connector(element: str, says: str) -> None:
    with pytest.raises(SspSchemaError, match=says) as info:
        parse_ssd(parse_bytes(_ssd("2.0", element), "t.ssd"), None)
    assert "connector 'x'" in str(info.value)


# -- arrays: ssv:Value elements (6___ssv.adoc) and connections to one element (5___ssd.adoc startIndices) ------
_SSV2 = ('<ssv:ParameterSet xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" '
         'xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon" version="2.0" name="p"><ssv:Parameters>'
         '{parameters}</ssv:Parameters></ssv:ParameterSet>')
_ARRAYS = ('<ssv:Parameter name="names"><ssv:String><ssv:Value value="a b"/><ssv:Value value=""/>'
           '<ssv:Value value="&#228;"/></ssv:String><ssc:Dimension size="3"/></ssv:Parameter>'
           '<ssv:Parameter name="modes"><ssv:Enumeration><ssv:Value value="high"/><ssv:Value value="low"/>'
           '</ssv:Enumeration><ssc:Dimension size="1"/><ssc:Dimension size="2"/></ssv:Parameter>'
           '<ssv:Parameter name="blobs"><ssv:Binary><ssv:Value value="00ff"/><ssv:Value value=""/></ssv:Binary>'
           '<ssc:Dimension size="2"/></ssv:Parameter>'
           '<ssv:Parameter name="one"><ssv:String><ssv:Value value="only"/></ssv:String></ssv:Parameter>'
           '<ssv:Parameter name="single"><ssv:String value="x y"/><ssc:Dimension size="1"/></ssv:Parameter>'
           '<ssv:Parameter name="gains"><ssv:Float64 value="1.5 -2 3e3"/><ssc:Dimension size="3"/></ssv:Parameter>')


def _ssv(parameters: str):
    return parse_ssv(parse_bytes(_SSV2.format(parameters=parameters).encode(), "p.ssv"), Path("p.ssv"))


def test_ssv_value_elements_give_string_enumeration_and_binary_arrays_and_are_written_back() -> None:
    pset = _ssv(_ARRAYS)
    got = {p.name: (p.type, p.dimensions, p.elements, p.value) for p in pset.parameters}
    assert got == {
        "names": (VariableType.STRING, (3,), ("a b", "", "\u00e4"), "a b"),  # one Value per element, as written
        "modes": (VariableType.ENUMERATION, (1, 2), ("high", "low"), "high"),
        "blobs": (VariableType.BINARY, (2,), (bytes((0, 255)), b""), bytes((0, 255))),
        "one": (VariableType.STRING, (), (), "only"),  # a scalar may use one Value element
        "single": (VariableType.STRING, (1,), ("x y",), "x y"),  # a one-element array may use the attribute
        "gains": (VariableType.REAL, (3,), (1.5, -2.0, 3000.0), 1.5),
    }
    written = ssv_to_xml(pset)
    # arrays of these types as Value elements (SSP 2.0 requires them beyond one element), scalars as the attribute
    assert b'<ssv:Value value="a b"/>' in written and b'<ssv:String value="only"/>' in written
    assert b'<ssv:Value value="00FF"/>' in written and b'<ssv:Float64 value="1.5 -2.0 3000.0"/>' in written
    again = parse_ssv(parse_bytes(written, "again.ssv"), Path("p.ssv"))
    assert again == pset


@pytest.mark.parametrize("parameter, says", [
    ('<ssv:Parameter name="n"><ssv:String value="x"><ssv:Value value="y"/></ssv:String></ssv:Parameter>',
     r"p\.ssv: parameter 'n': String \(line 1\) has both a value attribute and 1 ssv:Value elements \(SSP 2\.0: "
     r"it is an error if both are present\)"),
    ('<ssv:Parameter name="g"><ssv:Float64 value="1"><ssv:Value value="2"/></ssv:Float64></ssv:Parameter>',
     r"p\.ssv: does not validate against the SSP 2\.0 schema SystemStructureParameterValues\.xsd: .*Value"),
    ('<ssv:Parameter name="n"><ssv:String value="a b"/><ssc:Dimension size="2"/></ssv:Parameter>',
     r"parameter 'n': String array of 2 elements \(dimensions 2\) gives its values in the value attribute"),
    ('<ssv:Parameter name="n"><ssv:String><ssv:Value value="a"/><ssv:Value value="b"/></ssv:String>'
     '</ssv:Parameter>', r"parameter 'n': String \(line 1\) gives 2 values for a scalar parameter"),
    ('<ssv:Parameter name="n"><ssv:Binary><ssv:Value value="01"/></ssv:Binary><ssc:Dimension size="2"/>'
     '</ssv:Parameter>', r"parameter 'n': array size mismatch: 1 values for dimensions 2 \(2 elements\)"),
    ('<ssv:Parameter name="n"><ssv:Enumeration/></ssv:Parameter>',
     r"parameter 'n': Enumeration \(line 1\) has neither a value attribute nor ssv:Value elements"),
], ids=["value-and-value-elements", "value-element-on-a-float64", "string-list-in-value", "two-values-for-a-scalar",
        "value-count", "no-value"])
def test_bad_ssv_values_are_refused_in_one_line(parameter: str, says: str) -> None:
    with pytest.raises(SspSchemaError, match=says) as info:
        _ssv(parameter)
    assert "\n" not in str(info.value)


_INDEXED = (SSD_HEADER.format(version="2.0", name="t") + '<ssd:System name="s"><ssd:Elements>'
            '<ssd:Component name="a" source="a.fmu"><ssd:Connectors><ssd:Connector name="m" kind="output">'
            '<ssc:Float64/><ssc:Dimension size="2"/><ssc:Dimension size="3"/></ssd:Connector></ssd:Connectors>'
            '</ssd:Component><ssd:Component name="b" source="b.fmu"><ssd:Connectors>'
            '<ssd:Connector name="v" kind="input"><ssc:Float64/><ssc:Dimension size="4"/></ssd:Connector>'
            '<ssd:Connector name="x" kind="input"><ssc:Float64/></ssd:Connector></ssd:Connectors></ssd:Component>'
            '</ssd:Elements><ssd:Connections>'
            '<ssd:Connection startElement="a" startConnector="m" startIndices="2 3" endElement="b" endConnector="x"/>'
            '<ssd:Connection startElement="a" startConnector="m" startIndices="1 1" endElement="b" endConnector="v" '
            'endIndices="4"/></ssd:Connections></ssd:System></ssd:SystemStructureDescription>')


def test_connection_indices_are_read_and_written_back() -> None:
    first = parse_ssd(parse_bytes(_INDEXED.encode(), "t.ssd"), None)
    to_x, to_v = first.system.connections
    assert (to_x.start_indices, to_x.end_indices, to_x.describe()) == ((2, 3), (), "a.m[2,3] -> b.x")
    assert (to_v.start_indices, to_v.end_indices, to_v.describe()) == ((1, 1), (4,), "a.m[1,1] -> b.v[4]")
    written = ssd_to_xml(first)
    assert b'startIndices="2 3"' in written and b'endIndices="4"' in written
    again = parse_ssd(parse_bytes(written, "t.ssd"), None)
    assert again.system == first.system


# -- the run_ssp command line on bad SSP 2.0 input: one line, exit 2 ---------------------------------------------
_DISTANCE = '<ssd:Connector name="distance" kind="output">\n            <ssc:Float64 unit="m"/>'
_Z = '<ssd:Connector name="z" kind="output">\n            <ssc:Float64 unit="m"/>'
_Z_ROAD = '<ssd:Connector name="z_road" kind="input">\n            <ssc:Float64 unit="m"/>'


def _clock(ssd: str) -> str:
    return ssd.replace(_DISTANCE, '<ssd:Connector name="tick" kind="input"><ssc:Clock/></ssd:Connector>\n'
                       + _DISTANCE)


def _array(ssd: str) -> str:
    return ssd.replace(_DISTANCE, _DISTANCE + '<ssc:Dimension size="3"/>')


def _float32_to_int8(ssd: str) -> str:
    return ssd.replace(_Z, _Z.replace("Float64", "Float32")).replace(
        _Z_ROAD, _Z_ROAD.replace('<ssc:Float64 unit="m"/>', "<ssc:Int8/>"))


def _model_exchange_only(folder: Path) -> None:
    """RoadProfileC3.fmu with its <CoSimulation> replaced by <ModelExchange> (an FMI 3.0 ME-only FMU)."""
    path = folder / "resources" / "RoadProfileC3.fmu"
    buffer = io.BytesIO()
    with zipfile.ZipFile(path) as old, zipfile.ZipFile(buffer, "w") as new:
        for item in old.infolist():
            data = old.read(item)
            if item.filename == "modelDescription.xml":
                text = data.decode()
                start = text.index("<CoSimulation")
                end = text.index("/>", start) + 2
                data = (text[:start] + '<ModelExchange modelIdentifier="RoadProfileC3"/>' + text[end:]).encode()
            new.writestr(item, data)
    path.write_bytes(buffer.getvalue())


@pytest.fixture()
def ssp2_folder(built_fmus, built_native_fmus, tmp_path) -> Path:
    folder = tmp_path / "ssp2"
    shutil.copytree(SSP2, folder)
    for path in list(built_native_fmus.values()) + [built_fmus["VehicleSuspension"]]:
        shutil.copy(path, folder / "resources" / path.name)
    return folder


@pytest.mark.parametrize("edit_ssd, edit_folder, says", [
    (_clock, None, "connector 'tick': clocks are not supported"),
    (_array, None, "connector 'road.distance': array size mismatch: the connector has dimensions 3, the FMU "
                   "variable scalar"),
    (_float32_to_int8, None, "connection road.z -> vehicle.z_road in system 'truck': type mismatch Float32 -> Int8"),
    (None, _model_exchange_only, "FMU 'resources/RoadProfileC3.fmu' has no CoSimulation interface"),
], ids=["clock", "array-size", "float32-to-int8", "fmi3-model-exchange-only"])
def test_run_ssp_refuses_bad_ssp2_input_in_one_line(ssp2_folder, tmp_path, edit_ssd, edit_folder, says) -> None:
    ssd = ssp2_folder / "SystemStructure.ssd"
    if edit_ssd is not None:
        text = ssd.read_text(encoding="utf-8")
        changed = edit_ssd(text)
        assert changed != text  # the edit found its place
        ssd.write_text(changed, encoding="utf-8")
    if edit_folder is not None:
        edit_folder(ssp2_folder)
    done = subprocess.run([sys.executable, "-c", "from cargo_cosim.cli import console_run_ssp as m; m()",
                           str(ssp2_folder), "--stop-time", "0.01", "--quiet"], capture_output=True, text=True,
                          timeout=300, cwd=tmp_path)
    lines = [line for line in done.stderr.splitlines() if line.strip()]
    assert done.returncode == 2, done.stderr
    assert len(lines) == 1 and "Traceback" not in done.stderr, done.stderr
    assert says in lines[0], lines[0]


def test_a_connector_type_that_differs_from_the_fmi3_variable_is_refused(ssp2_folder, tmp_path) -> None:
    """SSP 2.0: a connector whose type differs from the FMU variable's is an error (road.z is Float64)."""
    from cargo_cosim.errors import SspError
    from cargo_cosim.ssp import load_system

    ssd = ssp2_folder / "SystemStructure.ssd"
    ssd.write_text(ssd.read_text(encoding="utf-8").replace(_Z, _Z.replace("Float64", "Float32")), encoding="utf-8")
    with pytest.raises(SspError, match="connector 'road.z': type Float32 does not match the FMU variable's type "
                                       "Float64"):
        load_system(ssp2_folder)
