"""Every bad input of issue 4 that concerns reading: the right error, one line, naming file/element/variable/value."""

from __future__ import annotations

import io
import zipfile
from pathlib import Path

import pytest

from cargo_cosim.errors import OptionError, SspArchiveError, SspConnectionError, SspError, SspSchemaError
from cargo_cosim.ssp import load_system

from support.ssp_toys import connector, real, ssd, ssv, typed, units_xml

COMPONENTS = ('<ssd:Component name="src" source="resources/Source.fmu"><ssd:Connectors>{src}</ssd:Connectors>'
              '</ssd:Component><ssd:Component name="sink" source="resources/{sink_fmu}.fmu"><ssd:Connectors>{sink}'
              '</ssd:Connectors></ssd:Component>')


def system(conns: str = "", src: str = connector("y", "output", unit="mm"),
           sink: str = connector("u", "input", unit="m"), sink_fmu: str = "Sink") -> str:
    c = f"<ssd:Connections>{conns}</ssd:Connections>" if conns else ""
    return ssd(f'<ssd:System name="top"><ssd:Elements>{COMPONENTS.format(src=src, sink=sink, sink_fmu=sink_fmu)}'
               f'</ssd:Elements>{c}</ssd:System>{units_xml("m", "mm")}')


def conn(se: str, sc: str, ee: str, ec: str, inner: str = "") -> str:
    return (f'<ssd:Connection startElement="{se}" startConnector="{sc}" endElement="{ee}" endConnector="{ec}">'
            f'{inner}</ssd:Connection>')


def put(d: Path, text: str, name: str = "SystemStructure.ssd") -> Path:
    (d / name).write_text(text)
    return d


def one_line(exc: pytest.ExceptionInfo) -> str:
    text = str(exc.value)
    assert "\n" not in text
    return text


def test_missing_file(tmp_path):
    with pytest.raises(SspError, match="file not found") as exc:
        load_system(tmp_path / "nope.ssp")
    assert "nope.ssp" in one_line(exc)


def test_not_a_zip(tmp_path):
    (tmp_path / "system.ssp").write_text("this is not a zip")
    with pytest.raises(SspArchiveError, match="not a zip") as exc:
        load_system(tmp_path / "system.ssp")
    assert "system.ssp" in one_line(exc)


def test_system_structure_missing_in_archive_and_folder(tmp_path):
    with zipfile.ZipFile(tmp_path / "s.ssp", "w") as zf:
        zf.writestr("Other.ssd", "<x/>")
    with pytest.raises(SspArchiveError, match="SystemStructure.ssd missing"):
        load_system(tmp_path / "s.ssp")
    (tmp_path / "dir").mkdir()
    with pytest.raises(SspError, match="SystemStructure.ssd missing"):
        load_system(tmp_path / "dir")


def test_malformed_xml(toy_dir):
    put(toy_dir, "<ssd:SystemStructureDescription xmlns:ssd='x'><unclosed>")
    with pytest.raises(SspSchemaError, match="malformed XML") as exc:
        load_system(toy_dir)
    assert "SystemStructure.ssd" in one_line(exc)


def test_schema_invalid_ssd(toy_dir):
    put(toy_dir, system(src='<ssd:Connector name="y" kind="sideways"><ssc:Real/></ssd:Connector>'))
    with pytest.raises(SspSchemaError, match=r"SystemStructure.ssd: does not validate .* line \d+: .*sideways"):
        load_system(toy_dir)


def test_wrong_root_element(toy_dir):
    put(toy_dir, ssv("x", real("a", 1.0)))
    with pytest.raises(SspSchemaError, match="root element"):
        load_system(toy_dir)


def test_external_entity_refused(toy_dir, tmp_path):
    secret = tmp_path / "secret.txt"
    secret.write_text("TOPSECRET")
    text = system().replace('<?xml version="1.0" encoding="UTF-8"?>\n',
                            f'<?xml version="1.0"?><!DOCTYPE x [<!ENTITY e SYSTEM "file://{secret}">]>')
    text = text.replace('name="top"', 'name="&e;"')
    put(toy_dir, text)
    with pytest.raises(SspSchemaError, match="DOCTYPE|external entity") as exc:
        load_system(toy_dir)
    assert "TOPSECRET" not in str(exc.value)


def test_component_source_missing(toy_dir):
    put(toy_dir, system(sink_fmu="Missing"))
    with pytest.raises(SspError, match=r"component 'sink': source 'resources/Missing.fmu' not found"):
        load_system(toy_dir)


def test_all_connection_problems_reported_at_once(toy_dir):
    conns = (conn("src", "y", "sink", "nosuch")          # unknown connector
             + conn("src", "y", "ghost", "u")             # unknown element
             + conn("src", "n", "sink", "u")              # type mismatch Integer -> Real
             + conn("src", "y", "sink", "u") + conn("src", "w", "sink", "u"))  # two sources for sink.u
    src = (connector("y", "output", unit="mm") + connector("n", "output", "Integer")
           + connector("w", "output", unit="m") + connector("y2", "output", unit="mm"))  # y2: not in the FMU
    put(toy_dir, system(conns, src=src))
    with pytest.raises(SspConnectionError) as exc:
        load_system(toy_dir)
    problems = exc.value.problems
    text = one_line(exc)
    assert text.startswith(f"{len(problems)} connection problem(s)")
    assert any("has no connector 'nosuch'" in p for p in problems)
    assert any("unknown element 'ghost'" in p for p in problems)
    assert any("type mismatch Integer -> Real" in p for p in problems)
    assert any("'src.y2'" in p and "has no variable 'y2'" in p for p in problems)
    # the mistyped src.n -> sink.u is reported as a type mismatch and not counted again as a source
    assert any("'sink.u' has 2 sources (src.y, src.w)" in p for p in problems)
    assert len(problems) == 5


def test_connector_type_and_kind_must_match_fmu(toy_dir):
    put(toy_dir, system(src=connector("y", "input", "Integer")))
    with pytest.raises(SspConnectionError) as exc:
        load_system(toy_dir)
    assert any("kind 'input' does not match the FMU variable's causality 'output'" in p for p in exc.value.problems)
    assert any("type Integer does not match the FMU variable's type Real" in p for p in exc.value.problems)


def test_connection_direction_and_incompatible_units(toy_dir):
    # sink.u -> src.y runs from an input to an output; y [mm] -> u declared in s cannot convert
    put(toy_dir, system(conn("sink", "u", "src", "y")))
    with pytest.raises(SspConnectionError, match="cannot be the start of a connection"):
        load_system(toy_dir)
    text = system(conn("src", "y", "sink", "u2"), sink=connector("u2", "input", unit="s"))
    put(toy_dir, text.replace(units_xml("m", "mm"), units_xml("m", "mm", "s")))
    with pytest.raises(SspConnectionError, match="incompatible units 'mm' \\(m\\^1\\) and 's' \\(s\\^1\\)"):
        load_system(toy_dir)


def test_linear_transformation_on_integer_refused(toy_dir):
    put(toy_dir, system(conn("src", "n", "sink", "k", '<ssc:LinearTransformation factor="2"/>'),
                        src=connector("n", "output", "Integer"), sink=connector("k", "input", "Integer")))
    with pytest.raises(SspConnectionError, match="LinearTransformation needs Real connectors"):
        load_system(toy_dir)


def test_unknown_parameter_set_and_variant(toy_dir):
    put(toy_dir, system())
    (toy_dir / "resources" / "known.ssv").write_text(ssv("known", real("sink.p", 1.0)))
    put(toy_dir, system(), name="alt.ssd")
    with pytest.raises(SspError, match=r"unknown parameter set 'nope' \(available: known, or a path"):
        load_system(toy_dir, parameter_set="nope")
    with pytest.raises(SspError, match=r"unknown variant 'nope' \(a variant is .* available: alt\)"):
        load_system(toy_dir, variant="nope")
    with pytest.raises(SspError, match="unknown variant"):
        load_system(toy_dir, variant="../SystemStructure")
    # names as the files are called work for both: with or without the suffix
    assert load_system(toy_dir, parameter_set="known.ssv") == load_system(toy_dir, parameter_set="known")
    assert load_system(toy_dir, variant="alt.ssd") == load_system(toy_dir, variant="alt")


def test_unknown_names_in_an_archive_name_the_archive_not_the_cache(toy_dir, tmp_path_factory):
    put(toy_dir, system())
    archive = tmp_path_factory.mktemp("archive") / "toy.ssp"  # outside toy_dir (= tmp_path), which is zipped
    import zipfile

    with zipfile.ZipFile(archive, "w") as zf:
        for path in sorted(toy_dir.rglob("*")):
            if path.is_file():
                zf.write(path, path.relative_to(toy_dir).as_posix())
    for kwargs in ({"variant": "nope"}, {"parameter_set": "nope"}):
        with pytest.raises(SspError) as info:
            load_system(archive, **kwargs)
        assert str(info.value).startswith(f"{archive}: unknown "), str(info.value)
    with pytest.raises(SspError, match=r"--parameter-set /no/such/set.ssv: no such file"):
        load_system(archive, parameter_set="/no/such/set.ssv")


@pytest.mark.parametrize("override, message", [
    ("sink.nosuch=1", "component 'sink' has no variable 'nosuch'"),
    ("ghost.p=1", "does not start with a component name"),
    ("sink.p=abc", "'abc' is not a valid Real value for sink.p"),
    ("sink.p=nan", "'nan' is not a valid Real value"),
    ("sink.q=1.5", "'1.5' is not a valid Integer value for sink.q"),
    ("sink.on=maybe", "'maybe' is not a valid Boolean value"),
    ("sink.kind=extreme", "'extreme' is not a valid Enumeration value"),
    ("sink.out=1", "causality 'output' and cannot be set"),
    ("sink.p", "expected component.variable=value"),
], ids=["unknown-variable", "unknown-component", "real", "nan", "integer", "boolean", "enum", "output", "no-eq"])
def test_bad_overrides(toy_dir, override, message):
    put(toy_dir, system())
    with pytest.raises(OptionError, match=message.replace("(", r"\(").replace(")", r"\)")) as exc:
        load_system(toy_dir, overrides=[override])
    assert override.split("=")[0] in one_line(exc)


def test_binding_value_of_wrong_type_names_file_parameter_value(toy_dir):
    put(toy_dir, system())
    (toy_dir / "resources" / "bad.ssv").write_text(ssv("bad", typed("sink.q", "Real", 1.5)))
    with pytest.raises(SspError, match=r"bad.ssv: parameter 'sink.q' = 1.5 -> sink.q: Real value 1.5 for a "
                                       r"Integer variable"):
        load_system(toy_dir, parameter_set="bad")


def test_binding_to_calculated_output_refused(toy_dir):
    put(toy_dir, system())
    (toy_dir / "resources" / "bad.ssv").write_text(ssv("bad", real("sink.out", 1.0)))
    with pytest.raises(SspError, match="sink.out: the FMU variable has causality 'output'"):
        load_system(toy_dir, parameter_set="bad")


def test_schema_invalid_ssv(toy_dir):
    put(toy_dir, system())
    (toy_dir / "resources" / "bad.ssv").write_text(ssv("bad", '<ssv:Parameter name="x"><ssv:Real/></ssv:Parameter>'))
    with pytest.raises(SspSchemaError, match=r"bad.ssv: does not validate .*value"):
        load_system(toy_dir, parameter_set="bad")


def zip_bytes(entries) -> bytes:
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as zf:
        for info, data in entries:
            zf.writestr(info, data)
    return buf.getvalue()


@pytest.mark.parametrize("name", ["../evil.txt", "resources/../../evil.txt", "/etc/evil", "C:/evil",
                                  "\\evil"], ids=["dotdot", "nested-dotdot", "absolute", "drive", "backslash"])
def test_archive_entry_escaping_refused(tmp_path, name):
    data = zip_bytes([("SystemStructure.ssd", system()), (zipfile.ZipInfo(name), "x")])
    (tmp_path / "evil.ssp").write_bytes(data)
    with pytest.raises(SspArchiveError, match="escapes the extraction folder"):
        load_system(tmp_path / "evil.ssp")
    assert not (tmp_path / "evil.txt").exists()


def test_archive_symlink_refused(tmp_path):
    link = zipfile.ZipInfo("resources/link")
    link.external_attr = (0o120777 << 16)
    data = zip_bytes([("SystemStructure.ssd", system()), (link, "/etc/passwd")])
    (tmp_path / "link.ssp").write_bytes(data)
    with pytest.raises(SspArchiveError, match="symbolic link"):
        load_system(tmp_path / "link.ssp")


def test_zip_bomb_refused(tmp_path):
    # 64 MiB of zeros deflate to ~64 KiB: ratio ~1000 > 200
    data = zip_bytes([("SystemStructure.ssd", system()), ("resources/bomb.bin", b"\0" * (64 * 1024 * 1024))])
    (tmp_path / "bomb.ssp").write_bytes(data)
    with pytest.raises(SspArchiveError, match=r"compression ratio \d+ > 200 \(zip bomb\?\)"):
        load_system(tmp_path / "bomb.ssp")


def test_unsupported_component_kinds_listed_together(toy_dir):
    text = system().replace('source="resources/Source.fmu"',
                            'source="resources/Other.ssd" type="application/x-ssp-definition"')
    text = text.replace('source="resources/Sink.fmu"', 'source="resources/Sink.fmu" implementation="ModelExchange"')
    put(toy_dir, text)
    with pytest.raises(SspError, match=r"2 component problem\(s\): .*'src': type 'application/x-ssp-definition' "
                                       r"is not supported .*'sink': implementation 'ModelExchange'"):
        load_system(toy_dir)


def test_binary_connector_on_a_real_variable_refused_with_file_and_connector(toy_dir):
    put(toy_dir, system(src='<ssd:Connector name="y" kind="output"><ssc:Binary/></ssd:Connector>'))
    with pytest.raises(SspError, match=r"SystemStructure.ssd: connector 'src.y': type Binary does not match the "
                                       r"FMU variable's type Real"):
        load_system(toy_dir)
