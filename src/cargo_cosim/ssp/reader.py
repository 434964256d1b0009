"""Read .ssd, .ssv, .ssm and .ssb files into the frozen dataclasses of :mod:`cargo_cosim.ssp.model`.

Each file is parsed safely and validated against its SSP 1.0 or 2.0 XSD first (:mod:`cargo_cosim.ssp.xmlsafe`); the
code below can then rely on the structure the schema guarantees. Inline ``ssv:ParameterSet``,
``ssm:ParameterMapping`` and ``ssb:SignalDictionary`` content inside an SSD is validated against the SSV/SSM/SSB
schemas too (the SSD schema accepts it as ``xs:any`` only). One module for the four kinds: they share the type,
unit and enumeration elements of SystemStructureCommon.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import List, Optional, Tuple, Union

from lxml import etree

from ..errors import SspSchemaError
from ..variables import ScalarValue, coerce
from .flat import SSP1_TYPE_NAMES, DefaultExperiment, VariableType
from .model import (
    FMU_GUID_ANNOTATION,
    OSP_ANNOTATION,
    SIGNAL_DICTIONARY_TYPE,
    STEP_SIZE_ANNOTATION,
    VALUE_ELEMENT_TYPES,
    BaseUnit,
    Component,
    Connection,
    Connector,
    ConnectorKind,
    DictionaryDefinition,
    DictionaryEntry,
    EnumerationType,
    LinearTransformation,
    MappingEntry,
    MappingTransformation,
    Parameter,
    ParameterBinding,
    ParameterMapping,
    ParameterSet,
    SignalDictionary,
    SignalDictionaryReference,
    System,
    SystemStructure,
    Transformation,
    Unit,
)
from .xmlsafe import NS, parse_file, qname, validate

__all__ = ["read_ssd", "read_ssv", "read_ssm", "read_ssb", "parse_ssd", "parse_ssv", "parse_ssm", "parse_ssb"]

_TYPES = {t.value: t for t in VariableType}
# SSP 2.0 (SystemStructureCommon.xsd, GTypeChoice) adds the FMI 3.0 types; they map to the master's value types
# as cargo_cosim.master.fmu3 exchanges them: every Float32 is a double exactly, every Int8..Int32/UInt8/UInt16 an
# int32 exactly, every UInt32 an int64 exactly (VariableType's doc). The element name itself is kept on the
# connector and the parameter (``declared_type``).
_TYPES.update({"Float64": VariableType.REAL, "Float32": VariableType.REAL, "Int32": VariableType.INTEGER,
               "Int16": VariableType.INTEGER, "UInt16": VariableType.INTEGER, "Int8": VariableType.INTEGER,
               "UInt8": VariableType.INTEGER, "UInt32": VariableType.INT64})
_REFUSED_TYPES = {
    "Clock": "clocks are not supported (run_ssp runs no clocked or scheduled-execution systems)",
}
_KINDS = {k.value for k in ConnectorKind}
_UNSPECIFIED = ("kind 'unspecified' is not supported (SSP 2.0 uses it for acausal connectors, e.g. Modelica "
                "physical ports; run_ssp runs causal FMI co-simulation only: give the connector its FMU variable's "
                "kind)")


def _bool(text: Optional[str], default: bool = False) -> bool:
    if text is None:
        return default
    return text.strip() in ("true", "1")


def _float(text: Optional[str], default: Optional[float] = None) -> Optional[float]:
    return default if text is None else float(text)


def _units(parent: Optional[etree._Element]) -> Tuple[Unit, ...]:
    if parent is None:
        return ()
    units = []
    for u in parent.findall("ssc:Unit", NS):
        b = u.find("ssc:BaseUnit", NS)
        base = None
        if b is not None:
            base = BaseUnit(
                **{k: int(b.get(k, "0")) for k in ("kg", "m", "s", "A", "K", "mol", "cd", "rad")},
                factor=float(b.get("factor", "1")), offset=float(b.get("offset", "0")),
            )
        units.append(Unit(u.get("name"), base))
    return tuple(units)


def _enumerations(parent: Optional[etree._Element]) -> Tuple[EnumerationType, ...]:
    if parent is None:
        return ()
    return tuple(
        EnumerationType(e.get("name"), tuple((i.get("name"), int(i.get("value"))) for i in e.findall("ssc:Item", NS)))
        for e in parent.findall("ssc:Enumeration", NS)
    )


def _transformation(parent: etree._Element, where: str) -> Optional[Transformation]:
    lt = parent.find("ssc:LinearTransformation", NS)
    if lt is not None:
        values = {}
        for name, default in (("factor", "1.0"), ("offset", "0.0")):
            # xs:double admits NaN and INF; a non-finite factor/offset would only fail the run midway
            values[name] = float(lt.get(name, default))
            if not math.isfinite(values[name]):
                raise SspSchemaError(f"{where}: LinearTransformation {name}={lt.get(name)!r} (line {lt.sourceline}) "
                                     "is not a finite number")
        return LinearTransformation(values["factor"], values["offset"])
    for local, vtype in (
        ("BooleanMappingTransformation", VariableType.BOOLEAN),
        ("IntegerMappingTransformation", VariableType.INTEGER),
        ("EnumerationMappingTransformation", VariableType.ENUMERATION),
    ):
        mt = parent.find(f"ssc:{local}", NS)
        if mt is not None:
            entries = tuple((_typed(e.get("source"), vtype, f"{where}: {local} source", e.sourceline),
                             _typed(e.get("target"), vtype, f"{where}: {local} target", e.sourceline))
                            for e in mt.findall("ssc:MapEntry", NS))
            return MappingTransformation(vtype, entries)
    return None


def _typed(text: Optional[str], vtype: VariableType, where: str, line: Optional[int]) -> ScalarValue:
    """An SSP value attribute as a value of ``vtype`` (:func:`cargo_cosim.variables.coerce`; an Enumeration value
    is its item's name, resolved against the FMU when bound)."""
    try:
        return coerce(text if text is not None else "", VariableType.STRING if vtype is VariableType.ENUMERATION
                      else vtype)
    except ValueError as exc:
        raise SspSchemaError(f"{where} {text!r} (line {line}) is not a {vtype.value} value: {exc}") from None


def _dimension(el: etree._Element, where: str) -> int:
    """An ``ssc:Dimension``'s fixed ``size`` (a parameter value's dimension takes a size only, SSP 2.0
    4___common_content.adoc "Dimension"); a dimension with neither attribute (its size left unspecified) is
    refused."""
    size, by = el.get("size"), el.get("sizeConnector")
    if size is not None and by is not None:
        raise SspSchemaError(f"{where}: ssc:Dimension (line {el.sourceline}) has both size={size!r} and "
                             f"sizeConnector={by!r} (SSP 2.0: one of them)")
    if by is not None:
        raise SspSchemaError(f"{where}: ssc:Dimension (line {el.sourceline}) sizeConnector={by!r}: a parameter "
                             "value's dimension needs a fixed size (SSP 2.0)")
    if size is None:
        raise SspSchemaError(f"{where}: ssc:Dimension (line {el.sourceline}) without a size or sizeConnector: "
                             "an unspecified array size is not supported")
    return int(size)


def _connector_dimension(el: etree._Element, where: str) -> Union[int, str]:
    """A connector's ``ssc:Dimension``: its fixed size, or the connector name its ``sizeConnector`` gives (a
    structural parameter or constant of the same element sizes it; the loader resolves it:
    :func:`cargo_cosim.ssp.structural.configure`)."""
    by = el.get("sizeConnector")
    if by is not None and el.get("size") is None:
        return by
    return _dimension(el, where)


def _connectors(parent: etree._Element, where: str) -> Tuple[Connector, ...]:
    conns = parent.find("ssd:Connectors", NS)
    if conns is None:
        return ()
    out = []
    for c in conns.findall("ssd:Connector", NS):
        vtype = unit = enum = declared = None
        dims: List[int] = []
        sized_by: List[Tuple[int, str]] = []
        name = c.get("name")
        if c.get("kind") == "unspecified":
            raise SspSchemaError(f"{where}: connector {name!r}: {_UNSPECIFIED}")
        if c.get("kind") not in _KINDS:  # pragma: no cover - the schema admits no other kind
            raise SspSchemaError(f"{where}: connector {name!r}: kind {c.get('kind')!r} is not supported "
                                 f"(supported: {', '.join(sorted(_KINDS))})")
        for child in c:
            if not isinstance(child.tag, str):
                continue
            if child.tag == qname("ssd", "Clock"):
                raise SspSchemaError(f"{where}: connector {name!r}: {_REFUSED_TYPES['Clock']}")
            if etree.QName(child).namespace != NS["ssc"]:
                continue
            local = etree.QName(child).localname
            if local in _REFUSED_TYPES:
                raise SspSchemaError(f"{where}: connector {name!r}: {_REFUSED_TYPES[local]}")
            if local == "Dimension":
                size = _connector_dimension(child, f"{where}: connector {name!r}")
                if isinstance(size, str):
                    sized_by.append((len(dims), size))
                dims.append(size if isinstance(size, int) else 0)
            if local in _TYPES:
                vtype = _TYPES[local]
                declared = local if local not in SSP1_TYPE_NAMES else None
                unit = child.get("unit")
                enum = child.get("name") if local == "Enumeration" else None
        out.append(Connector(name, ConnectorKind(c.get("kind")), vtype, unit, enum, declared, tuple(dims),
                             tuple(sized_by)))
    return tuple(out)


def _parameter_texts(typed: etree._Element, local: str, dims: Tuple[int, ...], where: str) -> List[str]:
    """The value texts of one ``ssv:Parameter``'s type element, row-major: its ``ssv:Value`` children, else its
    ``value`` attribute (a list of numbers or Booleans; one String, Enumeration item or hex Binary value)."""
    raw = typed.get("value")
    children = typed.findall("ssv:Value", NS)  # the schema allows them on String, Enumeration and Binary only
    line = typed.sourceline
    if raw is not None and children:
        raise SspSchemaError(f"{where}: {local} (line {line}) has both a value attribute and {len(children)} "
                             "ssv:Value elements (SSP 2.0: it is an error if both are present)")
    count = math.prod(dims)
    if children:
        texts = [v.get("value") for v in children]
    elif raw is None:
        raise SspSchemaError(f"{where}: {local} (line {line}) has neither a value attribute nor ssv:Value elements")
    elif local in VALUE_ELEMENT_TYPES:
        if dims and count != 1:  # one value: "array parameters with more than one element ... MUST" use Value
            raise SspSchemaError(f"{where}: {local} array of {count} elements (dimensions "
                                 f"{'x'.join(map(str, dims))}) gives its values in the value attribute (line "
                                 f"{line}); SSP 2.0 requires one ssv:Value element per element")
        texts = [raw]
    else:
        texts = raw.split()
    if len(texts) != (count if dims else 1):
        if not dims:
            raise SspSchemaError(f"{where}: {local} (line {line}) gives {len(texts)} values for a scalar parameter "
                                 "(an array parameter needs ssc:Dimension elements)")
        raise SspSchemaError(f"{where}: array size mismatch: {len(texts)} values for dimensions "
                             f"{'x'.join(map(str, dims))} ({count} elements)")
    return texts


def _parameter_set(root: etree._Element, origin: Optional[Path], label: Optional[str] = None) -> ParameterSet:
    """``label`` names an inline set (``origin`` None) in messages: the SSD and the element that holds it."""
    params: List[Parameter] = []
    label = str(origin) if origin is not None else label or "<inline ssv>"
    parameters = root.find("ssv:Parameters", NS)  # required by the schema, validated before this runs
    for p in (parameters.findall("ssv:Parameter", NS) if parameters is not None else ()):
        typed = next((ch for ch in p if isinstance(ch.tag, str) and etree.QName(ch).namespace == NS["ssv"]
                      and etree.QName(ch).localname != "Annotations"), None)
        if typed is None:  # pragma: no cover - the schema requires the type element
            raise SspSchemaError(f"{label}: parameter {p.get('name')!r} has no type element")
        local = etree.QName(typed).localname
        if local in _REFUSED_TYPES:
            raise SspSchemaError(f"{label}: parameter {p.get('name')!r}: {_REFUSED_TYPES[local]}")
        vtype = _TYPES[local]
        where = f"{label}: parameter {p.get('name')!r}"
        dims = tuple(_dimension(d, where) for d in p.findall("ssc:Dimension", NS))
        texts = _parameter_texts(typed, local, dims, where)
        elements = tuple(_typed(text, vtype, f"{where}: {local} value", typed.sourceline) for text in texts)
        params.append(Parameter(p.get("name"), vtype, elements[0] if elements else "", typed.get("unit"),
                                local if local not in SSP1_TYPE_NAMES else None, dims,
                                elements if dims else ()))
    return ParameterSet(
        name=root.get("name"), parameters=tuple(params), units=_units(root.find("ssv:Units", NS)),
        enumerations=_enumerations(root.find("ssv:Enumerations", NS)), source_file=origin,
        version=root.get("version"), description=root.get("description"),
        fmu_guids=_fmu_guids(root, "ssv", str(origin or "<inline ssv>")),
    )


def _fmu_guids(root: etree._Element, prefix: str, origin: str) -> Tuple[Tuple[Optional[str], str], ...]:
    """``<cc:Fmu guid=... [component=...]/>`` entries of the :data:`FMU_GUID_ANNOTATION` annotation of ``root``."""
    annotations = root.find(f"{prefix}:Annotations", NS)
    out = []
    for ann in (annotations.findall("ssc:Annotation", NS) if annotations is not None else ()):
        if ann.get("type") != FMU_GUID_ANNOTATION:
            continue
        fmus = ann.findall("cc:Fmu", NS)
        if not fmus or any(not (f.get("guid") or "").strip() for f in fmus):
            raise SspSchemaError(f"{origin}: annotation {FMU_GUID_ANNOTATION!r} needs <cc:Fmu guid=\"...\"/> "
                                 f"(xmlns:cc={NS['cc']!r})")
        out += [(f.get("component"), f.get("guid").strip()) for f in fmus]
    return tuple(out)


def _parameter_mapping(root: etree._Element, origin: Optional[Path]) -> ParameterMapping:
    entries = tuple(
        MappingEntry(e.get("source"), e.get("target"), _bool(e.get("suppressUnitConversion")),
                     _transformation(e, f"{origin or '<inline ssm>'}: MappingEntry {e.get('source')!r} -> "
                                        f"{e.get('target')!r}"))
        for e in root.findall("ssm:MappingEntry", NS)
    )
    return ParameterMapping(entries, origin, _fmu_guids(root, "ssm", str(origin or "<inline ssm>")))


def _inline(parent: etree._Element, prefix: str, local: str, kind: str, where: str) -> Optional[etree._Element]:
    holder = parent
    found = [ch for ch in holder if isinstance(ch.tag, str)]
    match = [ch for ch in found if ch.tag == qname(prefix, local)]
    if not match:
        if found:
            raise SspSchemaError(f"{where}: inline content must be an {prefix}:{local} element")
        return None
    validate(match[0], kind, where)
    return match[0]


def _bindings(parent: etree._Element, ssd_path: Optional[Path], where: str) -> Tuple[ParameterBinding, ...]:
    pbs = parent.find("ssd:ParameterBindings", NS)
    if pbs is None:
        return ()
    out = []
    for pb in pbs.findall("ssd:ParameterBinding", NS):
        if pb.get("type", "application/x-ssp-parameter-set") != "application/x-ssp-parameter-set":
            raise SspSchemaError(f"{where}: ParameterBinding type {pb.get('type')!r} is not supported "
                                 "(only application/x-ssp-parameter-set)")
        if pb.get("sourceBase", "SSD") != "SSD":
            raise SspSchemaError(f"{where}: ParameterBinding sourceBase='component' is not supported")
        values = None
        pv = pb.find("ssd:ParameterValues", NS)
        if pv is not None:
            if pb.get("source"):
                raise SspSchemaError(f"{where}: ParameterBinding has both a source and inline ParameterValues")
            el = _inline(pv, "ssv", "ParameterSet", "ssv", f"{where} inline ParameterValues")
            values = _parameter_set(el, None, f"{where} inline ParameterValues") if el is not None else None
        elif not pb.get("source"):
            raise SspSchemaError(f"{where}: ParameterBinding has neither a source nor ParameterValues")
        mapping = mapping_source = None
        pm = pb.find("ssd:ParameterMapping", NS)
        if pm is not None:
            mapping_source = pm.get("source")
            if not mapping_source:
                el = _inline(pm, "ssm", "ParameterMapping", "ssm", f"{where} inline ParameterMapping")
                mapping = _parameter_mapping(el, None) if el is not None else None
        out.append(ParameterBinding(pb.get("source"), values, pb.get("prefix", ""), mapping, mapping_source))
    return tuple(out)


def _connections(system: etree._Element, where: str) -> Tuple[Connection, ...]:
    conns = system.find("ssd:Connections", NS)
    if conns is None:
        return ()
    out = []
    for c in conns.findall("ssd:Connection", NS):
        ends = (c.get("startElement"), c.get("startConnector"), c.get("endElement"), c.get("endConnector"))
        described = ".".join(filter(None, ends[:2])) + " -> " + ".".join(filter(None, ends[2:]))
        out.append(Connection(*ends, _bool(c.get("suppressUnitConversion")),
                              _transformation(c, f"{where}: connection {described}"),
                              _indices(c.get("startIndices")), _indices(c.get("endIndices"))))
    return tuple(out)


def _dictionary_entry(e: etree._Element, where: str) -> DictionaryEntry:
    """An ``ssb:DictionaryEntry``: its type element (exactly one, by the schema) and SSP 2.0 ``ssc:Dimension``s."""
    where = f"{where}: dictionary entry {e.get('name')!r}"
    typed: Optional[etree._Element] = None
    dims: List[int] = []
    for child in e:
        if not isinstance(child.tag, str) or etree.QName(child).namespace != NS["ssc"]:
            continue
        local = etree.QName(child).localname
        if local in _REFUSED_TYPES:
            raise SspSchemaError(f"{where}: {_REFUSED_TYPES[local]}")
        if local == "Dimension":
            dims.append(_dimension(child, where))
        elif local in _TYPES:
            typed = child
    if typed is None:  # pragma: no cover - the schema requires the type element
        raise SspSchemaError(f"{where}: no type element")
    local = etree.QName(typed).localname
    return DictionaryEntry(e.get("name"), _TYPES[local], typed.get("unit"),
                           typed.get("name") if local == "Enumeration" else None,
                           local if local not in SSP1_TYPE_NAMES else None, tuple(dims))


def _signal_dictionary(root: etree._Element, origin: Optional[Path], where: str) -> SignalDictionary:
    """An ``ssb:SignalDictionary`` root (an .ssb file's, or inline in an SSD), already validated."""
    entries = tuple(_dictionary_entry(e, where) for e in root.findall("ssb:DictionaryEntry", NS))
    names = [e.name for e in entries]
    dupes = sorted({n for n in names if names.count(n) > 1})
    if dupes:  # SSB: "a name, which shall be unique within the signal dictionary"
        raise SspSchemaError(f"{where}: duplicate dictionary entry names {dupes}")
    return SignalDictionary(entries, _units(root.find("ssb:Units", NS)),
                            _enumerations(root.find("ssb:Enumerations", NS)), root.get("version"), origin)


def _signal_dictionaries(system: etree._Element, where: str) -> Tuple[DictionaryDefinition, ...]:
    """A system's ``ssd:SignalDictionaries``: each an .ssb ``source`` (read when the system is resolved:
    :mod:`cargo_cosim.ssp.signal_dictionary`) or an inline ``ssb:SignalDictionary``, never both."""
    holder = system.find("ssd:SignalDictionaries", NS)
    out: List[DictionaryDefinition] = []
    for sd in (holder.findall("ssd:SignalDictionary", NS) if holder is not None else ()):
        dwhere = f"{where}: signal dictionary {sd.get('name')!r}"
        dtype = sd.get("type", SIGNAL_DICTIONARY_TYPE)
        if dtype != SIGNAL_DICTIONARY_TYPE:
            raise SspSchemaError(f"{dwhere}: type {dtype!r} is not supported (only {SIGNAL_DICTIONARY_TYPE})")
        content = _inline(sd, "ssb", "SignalDictionary", "ssb", f"{dwhere} inline content")
        source = sd.get("source") or None
        if (source is None) == (content is None):
            raise SspSchemaError(f"{dwhere}: needs either a source or inline ssb:SignalDictionary content "
                                 f"({'both' if source else 'neither'} given)")
        inline = _signal_dictionary(content, None, dwhere) if content is not None else None
        out.append(DictionaryDefinition(sd.get("name"), source, inline, dtype))
    names = [d.name for d in out]
    dupes = sorted({n for n in names if names.count(n) > 1})
    if dupes:  # SSD: "unique within the directly enclosing system"
        raise SspSchemaError(f"{where}: duplicate signal dictionary names {dupes}")
    return tuple(out)


def _reference(el: etree._Element, where: str) -> SignalDictionaryReference:
    if el.find("ssd:ParameterBindings", NS) is not None:
        raise SspSchemaError(f"{where}: ParameterBindings on a signal dictionary reference are not supported (its "
                             "connectors are signals of the dictionary, not parameters)")
    return SignalDictionaryReference(el.get("name"), el.get("dictionary"), _connectors(el, where))
def _indices(text: Optional[str]) -> Tuple[int, ...]:
    """An SSP 2.0 ``startIndices``/``endIndices`` list (xs:unsignedLong, schema-checked) as written; whether it
    fits the connector is checked against its dimensions when the system is resolved
    (:mod:`cargo_cosim.ssp.connect`)."""
    return tuple(int(t) for t in text.split()) if text is not None else ()


def _system(el: etree._Element, ssd_path: Optional[Path], path: str) -> System:
    name = el.get("name")
    where = f"{ssd_path}: system {path or name!r}"
    elements: List[Union[System, Component, SignalDictionaryReference]] = []
    container = el.find("ssd:Elements", NS)
    for child in (container if container is not None else ()):
        if not isinstance(child.tag, str):
            continue
        local = etree.QName(child).localname
        cname = child.get("name")
        if local == "System":
            elements.append(_system(child, ssd_path, f"{path}.{cname}" if path else cname))
        elif local == "Component":
            cwhere = f"{ssd_path}: component {cname!r}"
            elements.append(Component(
                name=cname, source=child.get("source"), connectors=_connectors(child, cwhere),
                bindings=_bindings(child, ssd_path, cwhere),
                type=child.get("type", "application/x-fmu-sharedlibrary"),
                implementation=child.get("implementation", "any"),
            ))
        elif local == "SignalDictionaryReference":
            elements.append(_reference(child, f"{ssd_path}: signal dictionary reference {cname!r}"))
        else:
            raise SspSchemaError(f"{where}: element {local} ({cname!r}) is not supported")
    names = [e.name for e in elements]
    dupes = sorted({n for n in names if names.count(n) > 1})
    if dupes:
        raise SspSchemaError(f"{where}: duplicate element names {dupes}")
    return System(name=name, elements=tuple(elements), connectors=_connectors(el, where),
                  connections=_connections(el, where),
                  bindings=_bindings(el, ssd_path, where), description=el.get("description"),
                  signal_dictionaries=_signal_dictionaries(el, where))


def _default_experiment(el: Optional[etree._Element], origin: str) -> Optional[DefaultExperiment]:
    if el is None:
        return None
    ours = osp = None
    annotations = el.find("ssd:Annotations", NS)
    for ann in (annotations.findall("ssc:Annotation", NS) if annotations is not None else ()):
        try:
            if ann.get("type") == STEP_SIZE_ANNOTATION:
                fs = ann.find("cc:FixedStep", NS)
                if fs is None or fs.get("stepSize") is None:
                    raise SspSchemaError(f"{origin}: annotation {STEP_SIZE_ANNOTATION!r} needs "
                                         f"<cc:FixedStep stepSize=...> (xmlns:cc={NS['cc']!r})")
                ours = float(fs.get("stepSize"))
            elif ann.get("type") == OSP_ANNOTATION:
                fs = ann.find("osp:Algorithm/osp:FixedStepAlgorithm", NS)
                if fs is not None and fs.get("baseStepSize") is not None:
                    osp = float(fs.get("baseStepSize"))
        except ValueError:
            raise SspSchemaError(f"{origin}: step-size annotation {ann.get('type')!r}: value is not a number") from None
    if ours is not None and osp is not None and ours != osp:
        raise SspSchemaError(f"{origin}: step size {ours} s in {STEP_SIZE_ANNOTATION!r} differs from "
                             f"baseStepSize {osp} s in {OSP_ANNOTATION!r}")
    step = ours if ours is not None else osp
    if step is not None and not step > 0.0:
        raise SspSchemaError(f"{origin}: annotated step size {step} s must be > 0")
    return DefaultExperiment(_float(el.get("startTime")), _float(el.get("stopTime")), step)


def parse_ssd(root: etree._Element, path: Optional[Path]) -> SystemStructure:
    origin = str(path) if path else "<ssd>"
    validate(root, "ssd", origin)
    return SystemStructure(
        name=root.get("name"), version=root.get("version"),
        system=_system(root.find("ssd:System", NS), path, ""),
        units=_units(root.find("ssd:Units", NS)), enumerations=_enumerations(root.find("ssd:Enumerations", NS)),
        default_experiment=_default_experiment(root.find("ssd:DefaultExperiment", NS), origin),
        source_file=path, description=root.get("description"), generation_tool=root.get("generationTool"),
    )


def parse_ssv(root: etree._Element, path: Optional[Path]) -> ParameterSet:
    validate(root, "ssv", str(path) if path else "<ssv>")
    return _parameter_set(root, path)


def parse_ssm(root: etree._Element, path: Optional[Path]) -> ParameterMapping:
    validate(root, "ssm", str(path) if path else "<ssm>")
    return _parameter_mapping(root, path)


def parse_ssb(root: etree._Element, path: Optional[Path]) -> SignalDictionary:
    origin = str(path) if path else "<ssb>"
    validate(root, "ssb", origin)
    return _signal_dictionary(root, path, origin)


def read_ssd(path: Path) -> SystemStructure:
    """Parse and validate one .ssd file (no FMU is opened)."""
    return parse_ssd(parse_file(Path(path)), Path(path))


def read_ssv(path: Path) -> ParameterSet:
    return parse_ssv(parse_file(Path(path)), Path(path))


def read_ssm(path: Path) -> ParameterMapping:
    return parse_ssm(parse_file(Path(path)), Path(path))


def read_ssb(path: Path) -> SignalDictionary:
    """Parse and validate one .ssb file (a stand-alone signal dictionary)."""
    return parse_ssb(parse_file(Path(path)), Path(path))
