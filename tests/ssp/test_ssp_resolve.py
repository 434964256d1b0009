"""Parse + resolve every supported SSP feature on small hand-written SSD/SSV/SSM files and toy FMUs."""

from __future__ import annotations

from pathlib import Path

import pytest

from cargo_cosim.errors import SspError, SspSchemaError
from cargo_cosim.ssp import VariableRef, VariableType, load_system

from support.ssp_toys import connector, real, ssd, ssm, ssv, typed, units_xml


class _Comp:
    def __init__(self, name: str, source: str) -> None:
        self.head = f'<ssd:Component name="{name}" source="resources/{source}.fmu">'

    def format(self, connectors: str, bindings: str = "") -> str:
        conns = f"<ssd:Connectors>{connectors}</ssd:Connectors>" if connectors else ""
        return f"{self.head}{conns}{bindings}</ssd:Component>"


SRC, SINK = _Comp("src", "Source"), _Comp("sink", "Sink")


def system(conns: str, src_connectors: str, sink_connectors: str, sink_bindings: str = "", sys_bindings: str = "",
           units: str = units_xml("m", "mm"), tail: str = "", version: str = "1.0") -> str:
    body = (f'<ssd:System name="top">{sys_bindings}<ssd:Elements>{SRC.format(src_connectors)}'
            f'{SINK.format(sink_connectors, sink_bindings)}</ssd:Elements>'
            f'{"<ssd:Connections>" + conns + "</ssd:Connections>" if conns else ""}</ssd:System>{units}')
    return ssd(body, version=version, tail=tail)


def conn(start: str, end: str, extra: str = "", inner: str = "") -> str:
    se, sc = start.split(".")
    ee, ec = end.split(".")
    return (f'<ssd:Connection startElement="{se}" startConnector="{sc}" endElement="{ee}" endConnector="{ec}"'
            f'{extra}>{inner}</ssd:Connection>')


def write(d: Path, text: str, name: str = "SystemStructure.ssd") -> Path:
    (d / name).write_text(text)
    return d


def test_unit_conversion_mm_to_m(toy_dir):
    # mm -> m: factor1/factor2 = 1e-3/1 (SSP 1.0 BaseUnit, value_SI = factor*value + offset)
    write(toy_dir, system(conn("src.y", "sink.u"), connector("y", "output", unit="mm"),
                          connector("u", "input", unit="m")))
    flat = load_system(toy_dir)
    (c,) = flat.connections
    assert c.source == VariableRef("src", "y") and c.target == VariableRef("sink", "u")
    assert c.type is VariableType.REAL
    assert c.factor == pytest.approx(1e-3, rel=1e-15) and c.offset == 0.0
    assert [comp.name for comp in flat.components] == ["src", "sink"]
    assert flat.component("sink").fmu_path == (toy_dir / "resources" / "Sink.fmu").resolve()


def test_type_and_unit_optional_taken_from_fmu(toy_dir):
    # connectors without type: type and unit come from the FMUs (Source.y in mm, Sink.u in m)
    write(toy_dir, system(conn("src.y", "sink.u"), connector("y", "output", None), connector("u", "input", None)))
    (c,) = load_system(toy_dir).connections
    assert c.type is VariableType.REAL and c.factor == pytest.approx(1e-3, rel=1e-15)


def test_suppress_unit_conversion(toy_dir):
    write(toy_dir, system(conn("src.y", "sink.u", ' suppressUnitConversion="true"'),
                          connector("y", "output", unit="mm"), connector("u", "input", unit="m")))
    (c,) = load_system(toy_dir).connections
    assert (c.factor, c.offset) == (1.0, 0.0)


def test_linear_transformation_after_unit_conversion(toy_dir):
    # SSP 1.0: source converted to the target unit first, then target = factor*source + offset
    # => target = 2 * (1e-3 y) + 0.5
    lt = '<ssc:LinearTransformation factor="2" offset="0.5"/>'
    write(toy_dir, system(conn("src.y", "sink.u", inner=lt), connector("y", "output", unit="mm"),
                          connector("u", "input", unit="m")))
    (c,) = load_system(toy_dir).connections
    assert c.factor == pytest.approx(2e-3, rel=1e-15) and c.offset == pytest.approx(0.5, rel=1e-15)


def test_mapping_transformations(toy_dir):
    imap = ('<ssc:IntegerMappingTransformation><ssc:MapEntry source="1" target="10"/>'
            '<ssc:MapEntry source="2" target="20"/></ssc:IntegerMappingTransformation>')
    bmap = ('<ssc:BooleanMappingTransformation><ssc:MapEntry source="true" target="false"/>'
            '<ssc:MapEntry source="false" target="true"/></ssc:BooleanMappingTransformation>')
    emap = ('<ssc:EnumerationMappingTransformation><ssc:MapEntry source="low" target="high"/>'
            '<ssc:MapEntry source="high" target="low"/></ssc:EnumerationMappingTransformation>')
    conns = (conn("src.n", "sink.k", inner=imap) + conn("src.b", "sink.flag", inner=bmap)
             + conn("src.e", "sink.mode", inner=emap) + conn("src.s", "sink.text"))
    srcc = (connector("n", "output", "Integer") + connector("b", "output", "Boolean")
            + connector("e", "output", None) + connector("s", "output", "String"))
    sinkc = (connector("k", "input", "Integer") + connector("flag", "input", "Boolean")
             + connector("mode", "input", None) + connector("text", "input", "String"))
    write(toy_dir, system(conns, srcc, sinkc))
    by_target = {c.target.variable: c for c in load_system(toy_dir).connections}
    assert by_target["k"].mapping == {1: 10, 2: 20} and by_target["k"].type is VariableType.INTEGER
    assert by_target["flag"].mapping == {True: False, False: True}
    # enumeration items low=1, high=3 in both FMUs' TypeDefinitions
    assert by_target["mode"].mapping == {1: 3, 3: 1} and by_target["mode"].type is VariableType.ENUMERATION
    assert by_target["text"].mapping is None and by_target["text"].type is VariableType.STRING


def nested_ssd(top_lt: str = "", param_lt: str = "", top_bindings: str = "") -> str:
    sub = ('<ssd:System name="sub"><ssd:Connectors>' + connector("in", "input", unit="m")
           + connector("P", "parameter", unit="m") + '</ssd:Connectors><ssd:Elements>'
           + SINK.format(connector("u", "input", unit="m") + connector("p", "parameter", unit="m"), "")
           + '</ssd:Elements><ssd:Connections>'
           + '<ssd:Connection startConnector="in" endElement="sink" endConnector="u"/>'
           + f'<ssd:Connection startConnector="P" endElement="sink" endConnector="p">{param_lt}</ssd:Connection>'
           + '</ssd:Connections></ssd:System>')
    body = (f'<ssd:System name="top">{top_bindings}<ssd:Elements>{SRC.format(connector("y", "output", unit="mm"))}'
            f'{sub}</ssd:Elements><ssd:Connections>{conn("src.y", "sub.in", inner=top_lt)}</ssd:Connections>'
            f'</ssd:System>{units_xml("m", "mm")}')
    return ssd(body)


def test_nested_system_flattened(toy_dir):
    # src.y [mm] -> sub.in [m] (x3 after conversion) -> sub.sink.u [m]: factor 3 * 1e-3
    write(toy_dir, nested_ssd(top_lt='<ssc:LinearTransformation factor="3"/>'))
    flat = load_system(toy_dir)
    assert [c.name for c in flat.components] == ["src", "sub.sink"]
    (c,) = flat.connections
    assert c.source == VariableRef("src", "y") and c.target == VariableRef("sub.sink", "u")
    assert c.factor == pytest.approx(3e-3, rel=1e-15)


def test_system_parameter_connector_feeds_component(toy_dir):
    # binding "sub.P" = 5 m on the top system; sub.P -> sink.p with factor 2 => sink.p start value 10
    binding = ('<ssd:ParameterBindings><ssd:ParameterBinding><ssd:ParameterValues>'
               + ssv("top", real("sub.P", 5.0, "m")).split("\n", 1)[1] + '</ssd:ParameterValues>'
               '</ssd:ParameterBinding></ssd:ParameterBindings>')
    write(toy_dir, nested_ssd(param_lt='<ssc:LinearTransformation factor="2"/>', top_bindings=binding))
    flat = load_system(toy_dir)
    assert flat.component("sub.sink").start_values == {"p": 10.0}


def inline(params: str, prefix: str = "", mapping: str = "") -> str:
    pre = f' prefix="{prefix}"' if prefix else ""
    return (f'<ssd:ParameterBinding{pre}><ssd:ParameterValues>' + ssv("inline", params).split("\n", 1)[1]
            + f'</ssd:ParameterValues>{mapping}</ssd:ParameterBinding>')


def bindings(*items: str) -> str:
    return "<ssd:ParameterBindings>" + "".join(items) + "</ssd:ParameterBindings>"


def test_binding_precedence_ssp10(toy_dir):
    """SSP 1.0 TParameterBindings: later binding of one element wins; a system's binding beats its components'."""
    sink_b = bindings(inline(real("p", 1.0) + real("temp", 30.0)), inline(real("p", 2.0)))
    write(toy_dir, system("", "", "", sink_bindings=sink_b))
    assert load_system(toy_dir).component("sink").start_values == {"p": 2.0, "temp": 30.0}
    # a binding on the top-level system is written BEFORE the elements in the file and still wins
    sys_b = bindings(inline(real("sink.p", 3.0)))
    write(toy_dir, system("", "", "", sink_bindings=sink_b, sys_bindings=sys_b))
    assert load_system(toy_dir).component("sink").start_values["p"] == 3.0
    # --parameter-set beats every binding of the SSD, --set beats everything
    (toy_dir / "resources" / "mine.ssv").write_text(ssv("mine", real("sink.p", 4.0)))
    assert load_system(toy_dir, parameter_set="mine").component("sink").start_values["p"] == 4.0
    flat = load_system(toy_dir, parameter_set="mine", overrides=["sink.p=5"])
    assert flat.component("sink").start_values == {"p": 5.0, "temp": 30.0}


def test_ssv_source_prefix_and_ssm_mapping(toy_dir):
    # prefix "sink." makes the bare names of the .ssv hierarchical; the .ssm renames P_in -> sink.p with
    # target = 2 * source (after converting 1500 mm to 1.5 m) and passes names it does not mention unchanged
    (toy_dir / "resources" / "bare.ssv").write_text(ssv(
        "bare", real("P_in", 1500, "mm") + typed("q", "Integer", 7),
        units='<ssv:Units><ssc:Unit name="mm"><ssc:BaseUnit m="1" factor="0.001"/></ssc:Unit></ssv:Units>'))
    (toy_dir / "resources" / "map.ssm").write_text(ssm(
        '<ssm:MappingEntry source="sink.P_in" target="sink.p"><ssc:LinearTransformation factor="2"/>'
        '</ssm:MappingEntry>'))
    sys_b = bindings('<ssd:ParameterBinding source="resources/bare.ssv" prefix="sink.">'
                     '<ssd:ParameterMapping source="resources/map.ssm"/></ssd:ParameterBinding>')
    write(toy_dir, system("", "", "", sys_bindings=sys_b))
    flat = load_system(toy_dir)
    assert flat.component("sink").start_values == {"p": pytest.approx(3.0, rel=1e-15), "q": 7}
    assert flat.warnings == ()


@pytest.mark.parametrize("where", ["component", "system", "ssv", "ssm", "parameter-set"])
def test_binding_of_an_unknown_name_is_bad_input(toy_dir, where):
    """A parameter that names nothing (a typo, a set meant for another FMU) fails at load time: SspError (exit 2)
    naming the file, the binding, the name and the value, before any FMU is instantiated."""
    res = toy_dir / "resources"
    if where == "component":
        write(toy_dir, system("", "", "", sink_bindings=bindings(inline(real("p", 1.0) + real("nothing", 2.5)))))
        expected = ["element 'sink' binding 1", "parameter 'nothing' = 2.5: component 'sink' (FMU Sink.fmu) has no "
                    "variable 'nothing'"]
    elif where == "system":
        write(toy_dir, system("", "", "", sys_bindings=bindings(inline(real("sink.nothing", 2.5)))))
        expected = ["element 'top' binding 1", "parameter 'sink.nothing' = 2.5: component 'sink'",
                    "has no variable 'nothing'"]
    elif where == "ssv":
        (res / "set.ssv").write_text(ssv("set", real("nothing", 2.5)))
        write(toy_dir, system("", "", "", sink_bindings=bindings('<ssd:ParameterBinding source="resources/set.ssv"/>')))
        expected = ["set.ssv (bound by", "element 'sink' binding 1", "parameter 'nothing' = 2.5"]
    elif where == "ssm":
        (res / "set.ssv").write_text(ssv("set", real("P_in", 2.5)))
        (res / "map.ssm").write_text(ssm('<ssm:MappingEntry source="P_in" target="p_typo"/>'))
        write(toy_dir, system("", "", "", sink_bindings=bindings(
            '<ssd:ParameterBinding source="resources/set.ssv"><ssd:ParameterMapping source="resources/map.ssm"/>'
            '</ssd:ParameterBinding>')))
        expected = ["parameter 'p_typo' (mapped from 'P_in') = 2.5: component 'sink'", "no variable 'p_typo'"]
    else:
        (res / "mine.ssv").write_text(ssv("mine", real("sink.nothing", 2.5)))
        write(toy_dir, system("", "", ""))
        expected = ["mine.ssv: parameter 'sink.nothing' = 2.5: component 'sink'"]
    with pytest.raises(SspError) as info:
        load_system(toy_dir, parameter_set="mine" if where == "parameter-set" else None)
    text = str(info.value)
    assert "\n" not in text and text.startswith("1 unknown parameter name(s): ")
    for piece in expected:
        assert piece in text, (piece, text)


def test_a_name_of_no_element_is_ignored_with_a_warning(toy_dir):
    """SSP 1.0 (SSV "Parameters"): a set need not match everything, so that one data set can serve several
    systems; a name whose first part is no element of the system is ignored, and said."""
    (toy_dir / "resources" / "mine.ssv").write_text(ssv("mine", real("trailer.mass", 2.5) + real("sink.p", 4.0)))
    write(toy_dir, system("", "", ""))
    flat = load_system(toy_dir, parameter_set="mine")
    assert flat.component("sink").start_values["p"] == 4.0
    assert len(flat.warnings) == 1 and "'trailer.mass' names no element" in flat.warnings[0]


def test_inline_ssm_mapping_with_integer_table(toy_dir):
    mapping = ('<ssd:ParameterMapping><ssm:ParameterMapping version="1.0">'
               '<ssm:MappingEntry source="level" target="q"><ssc:IntegerMappingTransformation>'
               '<ssc:MapEntry source="1" target="100"/></ssc:IntegerMappingTransformation></ssm:MappingEntry>'
               '</ssm:ParameterMapping></ssd:ParameterMapping>')
    write(toy_dir, system("", "", "", sink_bindings=bindings(inline(typed("level", "Integer", 1),
                                                                     mapping=mapping))))
    assert load_system(toy_dir).component("sink").start_values == {"q": 100}


def test_values_typed_per_fmu_type_and_units(toy_dir):
    params = (typed("q", "Integer", 3) + typed("on", "Boolean", "true") + typed("kind", "Enumeration", "mid")
              + typed("label", "String", "hello") + typed("p", "Integer", 2) + real("temp", 300.0, "K"))
    units = '<ssv:Units><ssc:Unit name="K"><ssc:BaseUnit K="1"/></ssc:Unit></ssv:Units>'
    body = ('<ssd:ParameterBindings><ssd:ParameterBinding><ssd:ParameterValues>'
            + ssv("t", params, units).split("\n", 1)[1] + '</ssd:ParameterValues></ssd:ParameterBinding>'
            '</ssd:ParameterBindings>')
    write(toy_dir, system("", "", "", sink_bindings=body))
    sv = load_system(toy_dir).component("sink").start_values
    assert sv["q"] == 3 and type(sv["q"]) is int
    assert sv["on"] is True
    assert sv["kind"] == 2  # item "mid" of the FMU's enumeration type
    assert sv["label"] == "hello"
    assert sv["p"] == 2.0 and type(sv["p"]) is float
    # 300 K -> degC: (1*300 + 0 - 273.15)/1 = 26.85 (FMI BaseUnit offset)
    assert sv["temp"] == pytest.approx(26.85, rel=1e-12)


def test_overrides_typed(toy_dir):
    write(toy_dir, system("", "", ""))
    flat = load_system(toy_dir, overrides=["sink.q=3", "sink.on=true", "sink.kind=high", "sink.label=a b",
                                           "sink.p=2.5", "src.gain=-1e-3"])
    assert flat.component("sink").start_values == {"q": 3, "on": True, "kind": 3, "label": "a b", "p": 2.5}
    assert flat.component("src").start_values == {"gain": -1e-3}


def test_variant_selects_other_ssd(toy_dir):
    write(toy_dir, system(conn("src.y", "sink.u"), connector("y", "output", unit="mm"),
                          connector("u", "input", unit="m")))
    write(toy_dir, system(conn("src.y", "sink.u2"), connector("y", "output", unit="mm"),
                          connector("u2", "input", None)), name="alt.ssd")
    assert load_system(toy_dir).connections[0].target.variable == "u"
    flat = load_system(toy_dir, variant="alt")
    (c,) = flat.connections
    # Sink.u2 has no unit anywhere: the value passes unconverted
    assert c.target.variable == "u2" and c.factor == 1.0
    assert flat.source_file.name == "alt.ssd"


def default_experiment(annotations: str) -> str:
    inner = f"<ssd:Annotations>{annotations}</ssd:Annotations>" if annotations else ""
    return f'<ssd:DefaultExperiment startTime="1.5" stopTime="9">{inner}</ssd:DefaultExperiment>'


OURS = ('<ssc:Annotation type="org.cargo-cosim.fixed-step"><cc:FixedStep xmlns:cc="urn:cargo-cosim:ssp-annotations:1"'
        ' stepSize="{}"/></ssc:Annotation>')
OSP = ('<ssc:Annotation type="com.opensimulationplatform"><osp:Algorithm '
       'xmlns:osp="http://opensimulationplatform.com/SSP/OSPAnnotations"><osp:FixedStepAlgorithm '
       'baseStepSize="{}"/></osp:Algorithm></ssc:Annotation>')


@pytest.mark.parametrize("annotations, step", [
    (OURS.format("0.002"), 0.002), (OSP.format("0.004"), 0.004), (OURS.format("1e-3") + OSP.format("0.001"), 1e-3),
    ("", None)], ids=["ours", "osp", "both", "none"])
def test_default_experiment_and_step_annotations(toy_dir, annotations, step):
    write(toy_dir, system("", "", "", tail=default_experiment(annotations)))
    de = load_system(toy_dir).default_experiment
    assert (de.start_time, de.stop_time, de.step_size) == (1.5, 9.0, step)


def test_step_annotations_that_disagree_are_refused(toy_dir):
    write(toy_dir, system("", "", "", tail=default_experiment(OURS.format("0.002") + OSP.format("0.001"))))
    with pytest.raises(SspSchemaError, match="differs"):
        load_system(toy_dir)


@pytest.mark.parametrize("version, ok", [("1.0", True), ("2.0", True), ("3.0", False)])
def test_version_headers(toy_dir, version, ok):
    write(toy_dir, system("", "", "", version=version))
    if ok:
        assert load_system(toy_dir).name == "toy"
    else:
        with pytest.raises(SspSchemaError, match="SystemStructure.ssd.*version|version.*3.0|3.0"):
            load_system(toy_dir)


def test_bare_ssd_file(toy_dir):
    path = write(toy_dir, system("", "", ""), name="other.ssd") / "other.ssd"
    flat = load_system(path)
    assert flat.source_file == path and len(flat.components) == 2


def test_nested_system_output_connector_as_source(toy_dir):
    # sub.src.y [mm] -> sub.yo (system output, no unit: takes mm from upstream) -> sink.u [m]: factor 1e-3
    sub = ('<ssd:System name="sub"><ssd:Connectors>' + connector("yo", "output", None) + '</ssd:Connectors>'
           '<ssd:Elements>' + SRC.format(connector("y", "output", unit="mm")) + '</ssd:Elements><ssd:Connections>'
           '<ssd:Connection startElement="src" startConnector="y" endConnector="yo"/></ssd:Connections></ssd:System>')
    body = (f'<ssd:System name="top"><ssd:Elements>{sub}{SINK.format(connector("u", "input", unit="m"))}'
            f'</ssd:Elements><ssd:Connections>{conn("sub.yo", "sink.u")}</ssd:Connections></ssd:System>'
            f'{units_xml("m", "mm")}')
    write(toy_dir, ssd(body))
    (c,) = load_system(toy_dir).connections
    assert c.source == VariableRef("sub.src", "y") and c.target == VariableRef("sink", "u")
    assert c.factor == pytest.approx(1e-3, rel=1e-15)


def test_unwritable_cache_is_a_clear_error(toy_dir, tmp_path, monkeypatch):
    from cargo_cosim.errors import SspArchiveError
    from cargo_cosim.ssp import pack_system

    write(toy_dir, system("", "", ""))
    out = pack_system(toy_dir, {"Source.fmu": toy_dir / "resources" / "Source.fmu",
                                "Sink.fmu": toy_dir / "resources" / "Sink.fmu"}, tmp_path / "s.ssp")
    blocker = tmp_path / "not-a-folder"
    blocker.write_text("x")
    monkeypatch.setenv("XDG_CACHE_HOME", str(blocker))
    with pytest.raises(SspArchiveError, match="cannot create the unpack cache folder"):
        load_system(out)


TOY_GUID = "{00000000-0000-0000-0000-000000000000}"  # the guid of every toy FMU (ssp_toys.model_description)


def guid_annotation(guid: str, component: str = "", prefix: str = "ssv") -> str:
    comp = f' component="{component}"' if component else ""
    return (f'<{prefix}:Annotations><ssc:Annotation type="org.cargo-cosim.fmu-guid">'
            f'<cc:Fmu xmlns:cc="urn:cargo-cosim:ssp-annotations:1" guid="{guid}"{comp}/></ssc:Annotation>'
            f'</{prefix}:Annotations>')


def ssv_with_guid(params: str, guid: str, component: str = "") -> str:
    text = ssv("set", params)
    return text.replace("</ssv:ParameterSet>", guid_annotation(guid, component) + "</ssv:ParameterSet>")


@pytest.mark.parametrize("bound_on", ["component", "system", "system-named", "ssm"])
def test_fmu_guid_expected_by_a_parameter_set_is_checked(toy_dir, bound_on):
    """SSP 1.0 SSV/SSM carry no FMU reference; our annotation org.cargo-cosim.fmu-guid says which FMU a set or
    mapping was written for, and a set bound to another FMU is bad input at load time (one line, both GUIDs)."""
    res = toy_dir / "resources"
    other = "{11111111-2222-3333-4444-555555555555}"
    for guid, ok in ((TOY_GUID, True), (other, False)):
        if bound_on == "component":
            (res / "set.ssv").write_text(ssv_with_guid(real("p", 2.0), guid))
            b = bindings('<ssd:ParameterBinding source="resources/set.ssv"/>')
            write(toy_dir, system("", "", "", sink_bindings=b))
        elif bound_on in ("system", "system-named"):
            (res / "set.ssv").write_text(ssv_with_guid(real("sink.p", 2.0), guid,
                                                       "sink" if bound_on == "system-named" else ""))
            binding = bindings('<ssd:ParameterBinding source="resources/set.ssv"/>')
            write(toy_dir, system("", "", "", sys_bindings=binding))
        else:
            (res / "set.ssv").write_text(ssv("set", real("P_in", 2.0)))
            mapping = ssm('<ssm:MappingEntry source="P_in" target="p"/>').replace(
                "</ssm:ParameterMapping>", guid_annotation(guid, prefix="ssm") + "</ssm:ParameterMapping>")
            (res / "map.ssm").write_text(mapping)
            write(toy_dir, system("", "", "", sink_bindings=bindings(
                '<ssd:ParameterBinding source="resources/set.ssv"><ssd:ParameterMapping source="resources/map.ssm"/>'
                '</ssd:ParameterBinding>')))
        if ok:
            assert load_system(toy_dir).component("sink").start_values["p"] == 2.0
            continue
        with pytest.raises(SspError) as info:
            load_system(toy_dir)
        text = str(info.value)
        assert "\n" not in text and ("map.ssm" if bound_on == "ssm" else "set.ssv") in text
        assert f"expects FMU guid '{other}' for component 'sink', but its FMU Sink.fmu has guid '{TOY_GUID}'" in text


@pytest.mark.parametrize("value", ["NaN", "INF", "-INF"])
@pytest.mark.parametrize("attribute", ["factor", "offset"])
def test_non_finite_linear_transformation_is_bad_input_at_load_time(toy_dir, attribute, value):
    """xs:double admits NaN/INF, which would only fail the run midway (exit 1): refused when read (exit 2)."""
    lt = f'<ssc:LinearTransformation {attribute}="{value}"/>'
    write(toy_dir, system(conn("src.y", "sink.u", inner=lt), connector("y", "output"), connector("u", "input")))
    with pytest.raises(SspSchemaError) as info:
        load_system(toy_dir)
    text = str(info.value)
    assert "\n" not in text and "connection src.y -> sink.u" in text
    assert f"LinearTransformation {attribute}='{value}'" in text and "not a finite number" in text
    # in a parameter mapping (.ssm) too
    write(toy_dir, system("", "", ""))
    (toy_dir / "resources" / "set.ssv").write_text(ssv("set", real("P_in", 2.0)))
    (toy_dir / "resources" / "map.ssm").write_text(ssm(f'<ssm:MappingEntry source="P_in" target="p">{lt}'
                                                      '</ssm:MappingEntry>'))
    write(toy_dir, system("", "", "", sink_bindings=bindings(
        '<ssd:ParameterBinding source="resources/set.ssv"><ssd:ParameterMapping source="resources/map.ssm"/>'
        '</ssd:ParameterBinding>')))
    with pytest.raises(SspSchemaError) as info:
        load_system(toy_dir)
    assert "map.ssm: MappingEntry 'P_in' -> 'p'" in str(info.value) and "not a finite number" in str(info.value)
