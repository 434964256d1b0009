"""Write .ssd/.ssv/.ssb files from the dataclasses of :mod:`cargo_cosim.ssp.model`, and pack .ssp archives.

Written files use the prefixes ``ssd``/``ssc``/``ssv``/``ssm``/``ssb``/``osp`` exactly: libcosim and ecos match element
names with their prefixes (``"ssd:Connector"``), not by namespace. Every written file is validated against the
SSP 1.0 or 2.0 XSD of its ``version`` before it is saved (an SSP 2.0 document: ``SystemStructure.version`` and
``ParameterSet.version`` "2.0", connectors with SSP 2.0 types in ``Connector.declared_type``).

Packing (SSP 1.0 packaging rules): ``SystemStructure.ssd`` at the archive root, variant .ssd files beside it,
FMUs and .ssv/.ssm/.ssb files under ``resources/``. Entries are written in sorted order with a fixed timestamp, so the
same inputs give a byte-identical archive.
"""

from __future__ import annotations

import zipfile
from pathlib import Path
from typing import Iterable, Iterator, Mapping, Optional, Tuple

from lxml import etree

from ..errors import SspError
from .flat import DefaultExperiment, ScalarValue, VariableType
from .model import (
    OSP_ANNOTATION,
    SIGNAL_DICTIONARY_TYPE,
    STEP_SIZE_ANNOTATION,
    VALUE_ELEMENT_TYPES,
    Component,
    Connection,
    Connector,
    DictionaryDefinition,
    EnumerationType,
    LinearTransformation,
    MappingTransformation,
    ParameterBinding,
    ParameterSet,
    SignalDictionary,
    SignalDictionaryReference,
    System,
    SystemStructure,
    Transformation,
    Unit,
)
from .reader import read_ssd
from .xmlsafe import NS, qname, validate

__all__ = ["ssd_to_xml", "ssv_to_xml", "ssb_to_xml", "write_ssd", "write_ssv", "write_ssb", "pack_system"]

_ZIP_TIME = (2020, 1, 1, 0, 0, 0)


def _fmt(v: ScalarValue) -> str:
    return repr(float(v))


def _el(parent: Optional[etree._Element], ns: str, local: str, **attrs: Optional[str]) -> etree._Element:
    clean = {k: str(v) for k, v in attrs.items() if v is not None}
    if parent is None:
        keys = ("ssd", "ssc", "ssv", "osp", "cc") if ns == "ssd" else (ns, "ssc")
        return etree.Element(qname(ns, local), clean, nsmap={k: NS[k] for k in keys})
    return etree.SubElement(parent, qname(ns, local), clean)


def _units(parent: etree._Element, prefix: str, units: Iterable[Unit]) -> None:
    units = list(units)
    if not units:
        return
    holder = _el(parent, prefix, "Units")
    for u in units:
        ue = _el(holder, "ssc", "Unit", name=u.name)
        if u.base_unit is not None:
            b = u.base_unit
            attrs = {k: str(getattr(b, k)) for k in ("kg", "m", "s", "A", "K", "mol", "cd", "rad") if getattr(b, k)}
            if b.factor != 1.0:
                attrs["factor"] = _fmt(b.factor)
            if b.offset != 0.0:
                attrs["offset"] = _fmt(b.offset)
            _el(ue, "ssc", "BaseUnit", **attrs)


def _value_text(vtype: VariableType, value: ScalarValue) -> str:
    """One parameter value as the SSV schema types it (xs:double, xs:boolean, xs:hexBinary, ...)."""
    if isinstance(value, bytes):  # Binary: xs:hexBinary
        return value.hex().upper()
    if vtype is VariableType.BOOLEAN:
        return "true" if value else "false"
    if vtype is VariableType.REAL and isinstance(value, (int, float)):
        return _fmt(float(value))
    return str(value)


def _parameter_set(parent: Optional[etree._Element], pset: ParameterSet) -> etree._Element:
    root = _el(parent, "ssv", "ParameterSet", version=pset.version or "1.0", name=pset.name,
               description=pset.description)
    params = _el(root, "ssv", "Parameters")
    for p in pset.parameters:
        pe = _el(params, "ssv", "Parameter", name=p.name)
        local = p.declared_type or p.type.value
        texts = [_value_text(p.type, v) for v in (p.elements if p.dimensions else (p.value,))]
        # SSP 2.0 (6___ssv.adoc): an array of Strings, Enumeration items or Binary values gives one ssv:Value per
        # element (required beyond one element); numbers and Booleans, and every scalar, the value attribute
        children = bool(p.dimensions) and local in VALUE_ELEMENT_TYPES
        te = _el(pe, "ssv", local, value=None if children else " ".join(texts),
                 unit=p.unit if p.type is VariableType.REAL else None)
        for text in texts if children else ():
            _el(te, "ssv", "Value", value=text)
        for size in p.dimensions:  # an array parameter: its values row-major, as above
            _el(pe, "ssc", "Dimension", size=str(size))
    _units(root, "ssv", pset.units)
    return root


def _connectors(parent: etree._Element, connectors: Iterable[Connector]) -> None:
    connectors = list(connectors)
    if not connectors:
        return
    holder = _el(parent, "ssd", "Connectors")
    for c in connectors:
        ce = _el(holder, "ssd", "Connector", name=c.name, kind=c.kind.value)
        if c.type is not None:  # the SSP 2.0 type element (Float64, Int32, ...) where the connector has one
            _el(ce, "ssc", c.declared_type or c.type.value, unit=c.unit if c.type is VariableType.REAL else None,
                name=c.enumeration if c.type is VariableType.ENUMERATION else None)
        sized_by = dict(c.size_connectors)
        for i, size in enumerate(c.dimensions):  # (the schema puts them after the type)
            if i in sized_by:
                _el(ce, "ssc", "Dimension", sizeConnector=sized_by[i])
            else:
                _el(ce, "ssc", "Dimension", size=str(size))


def _bindings(parent: etree._Element, bindings: Iterable[ParameterBinding]) -> None:
    bindings = list(bindings)
    if not bindings:
        return
    holder = _el(parent, "ssd", "ParameterBindings")
    for b in bindings:
        be = _el(holder, "ssd", "ParameterBinding", source=b.source, prefix=b.prefix or None)
        if b.values is not None:
            _parameter_set(_el(be, "ssd", "ParameterValues"), b.values)
        if b.mapping_source:
            _el(be, "ssd", "ParameterMapping", source=b.mapping_source)
        elif b.mapping is not None:
            raise SspError("writing inline ParameterMappings is not supported; reference an .ssm file")


def _transformation(parent: etree._Element, tr: Optional[Transformation]) -> None:
    if isinstance(tr, LinearTransformation):
        _el(parent, "ssc", "LinearTransformation", factor=_fmt(tr.factor), offset=_fmt(tr.offset))
    elif isinstance(tr, MappingTransformation):
        me = _el(parent, "ssc", f"{tr.type.value}MappingTransformation")
        for s, t in tr.entries:
            conv = (lambda v: "true" if v else "false") if tr.type is VariableType.BOOLEAN else str
            _el(me, "ssc", "MapEntry", source=conv(s), target=conv(t))


def _indices(indices: Tuple[int, ...]) -> Optional[str]:
    """SSP 2.0 ``startIndices``/``endIndices`` (absent for a connection of whole connectors)."""
    return " ".join(map(str, indices)) if indices else None


def _connections(parent: etree._Element, connections: Iterable[Connection]) -> None:
    connections = list(connections)
    if not connections:
        return
    holder = _el(parent, "ssd", "Connections")
    for c in connections:
        ce = _el(holder, "ssd", "Connection", startElement=c.start_element, startConnector=c.start_connector,
                 startIndices=_indices(c.start_indices), endElement=c.end_element, endConnector=c.end_connector,
                 endIndices=_indices(c.end_indices),
                 suppressUnitConversion="true" if c.suppress_unit_conversion else None)
        if c.transformation is not None:
            _transformation(ce, c.transformation)


def _system(parent: etree._Element, system: System) -> None:
    se = _el(parent, "ssd", "System", name=system.name, description=system.description)
    _connectors(se, system.connectors)
    _bindings(se, system.bindings)
    if system.elements:
        holder = _el(se, "ssd", "Elements")
        for e in system.elements:
            if isinstance(e, System):
                _system(holder, e)
            elif isinstance(e, SignalDictionaryReference):
                _connectors(_el(holder, "ssd", "SignalDictionaryReference", name=e.name, dictionary=e.dictionary),
                            e.connectors)
            else:
                _component(holder, e)
    _connections(se, system.connections)
    _signal_dictionaries(se, system.signal_dictionaries)


def _enumerations(parent: etree._Element, prefix: str, enumerations: Iterable[EnumerationType]) -> None:
    enumerations = list(enumerations)
    if not enumerations:
        return
    holder = _el(parent, prefix, "Enumerations")
    for e in enumerations:
        ee = _el(holder, "ssc", "Enumeration", name=e.name)
        for item, value in e.items:
            _el(ee, "ssc", "Item", name=item, value=str(value))


def _signal_dictionary(parent: Optional[etree._Element], d: SignalDictionary) -> etree._Element:
    """An ``ssb:SignalDictionary``: a file's root (``parent`` None) or inline, declaring the ``ssb`` prefix."""
    attrs = {"version": d.version or "1.0"}
    if parent is None:
        root = _el(None, "ssb", "SignalDictionary", **attrs)
    else:
        root = etree.SubElement(parent, qname("ssb", "SignalDictionary"), attrs, nsmap={"ssb": NS["ssb"]})
    for entry in d.entries:
        ee = _el(root, "ssb", "DictionaryEntry", name=entry.name)
        _el(ee, "ssc", entry.declared_type or entry.type.value,
            unit=entry.unit if entry.type is VariableType.REAL else None,
            name=entry.enumeration if entry.type is VariableType.ENUMERATION else None)
        for size in entry.dimensions:
            _el(ee, "ssc", "Dimension", size=str(size))
    _enumerations(root, "ssb", d.enumerations)
    _units(root, "ssb", d.units)
    return root


def _signal_dictionaries(parent: etree._Element, dictionaries: Iterable[DictionaryDefinition]) -> None:
    dictionaries = list(dictionaries)
    if not dictionaries:
        return
    holder = _el(parent, "ssd", "SignalDictionaries")
    for d in dictionaries:
        de = _el(holder, "ssd", "SignalDictionary", name=d.name, source=d.source,
                 type=None if d.type == SIGNAL_DICTIONARY_TYPE else d.type)
        if d.inline is not None:
            _signal_dictionary(de, d.inline)


def _component(parent: etree._Element, comp: Component) -> None:
    ce = _el(parent, "ssd", "Component", name=comp.name, source=comp.source,
             type=None if comp.type == "application/x-fmu-sharedlibrary" else comp.type,
             implementation=None if comp.implementation == "any" else comp.implementation)
    _connectors(ce, comp.connectors)
    _bindings(ce, comp.bindings)


def _default_experiment(parent: etree._Element, de: DefaultExperiment) -> None:
    de_el = _el(parent, "ssd", "DefaultExperiment",
                startTime=None if de.start_time is None else _fmt(de.start_time),
                stopTime=None if de.stop_time is None else _fmt(de.stop_time))
    if de.step_size is not None:
        anns = _el(de_el, "ssd", "Annotations")
        osp = _el(anns, "ssc", "Annotation", type=OSP_ANNOTATION)
        _el(_el(osp, "osp", "Algorithm"), "osp", "FixedStepAlgorithm", baseStepSize=_fmt(de.step_size))
        ours = _el(anns, "ssc", "Annotation", type=STEP_SIZE_ANNOTATION)
        _el(ours, "cc", "FixedStep", stepSize=_fmt(de.step_size))


def ssd_to_xml(ssd: SystemStructure) -> bytes:
    root = _el(None, "ssd", "SystemStructureDescription", version=ssd.version or "1.0", name=ssd.name,
               description=ssd.description, generationTool=ssd.generation_tool)
    _system(root, ssd.system)
    _units(root, "ssd", ssd.units)
    if ssd.default_experiment is not None:
        _default_experiment(root, ssd.default_experiment)
    validate(root, "ssd", f"<generated SSD {ssd.name!r}>")
    return bytes(etree.tostring(root, xml_declaration=True, encoding="UTF-8", pretty_print=True))


def ssv_to_xml(pset: ParameterSet) -> bytes:
    root = _parameter_set(None, pset)
    validate(root, "ssv", f"<generated SSV {pset.name!r}>")
    return bytes(etree.tostring(root, xml_declaration=True, encoding="UTF-8", pretty_print=True))


def ssb_to_xml(dictionary: SignalDictionary) -> bytes:
    root = _signal_dictionary(None, dictionary)
    validate(root, "ssb", "<generated SSB>")
    return bytes(etree.tostring(root, xml_declaration=True, encoding="UTF-8", pretty_print=True))


def write_ssd(ssd: SystemStructure, path: Path) -> Path:
    path = Path(path)
    path.write_bytes(ssd_to_xml(ssd))
    return path


def write_ssv(pset: ParameterSet, path: Path) -> Path:
    path = Path(path)
    path.write_bytes(ssv_to_xml(pset))
    return path


def write_ssb(dictionary: SignalDictionary, path: Path) -> Path:
    path = Path(path)
    path.write_bytes(ssb_to_xml(dictionary))
    return path


def _add(zf: zipfile.ZipFile, arcname: str, data: bytes, compress: bool = True) -> None:
    info = zipfile.ZipInfo(arcname, date_time=_ZIP_TIME)
    info.compress_type = zipfile.ZIP_DEFLATED if compress else zipfile.ZIP_STORED
    info.external_attr = 0o644 << 16
    zf.writestr(info, data)


def pack_system(ssp_source_dir: Path, fmu_paths: Mapping[str, Path], out: Path) -> Path:
    """Pack ``ssp_source_dir`` (SystemStructure.ssd, variant .ssd files, resources/*.ssv|*.ssm|*.ssb) and the
    FMUs.

    ``fmu_paths`` maps the archive name under ``resources/`` (e.g. ``"RoadProfile.fmu"``) to the built FMU.
    Every .ssd is validated, and every component source of every .ssd must be one of the packed files.
    Returns ``out``.
    """
    src = Path(ssp_source_dir)
    ssds = sorted(p for p in src.glob("*.ssd"))
    if not (src / "SystemStructure.ssd").is_file():
        raise SspError(f"{src}: SystemStructure.ssd missing")
    entries = {p.name: p.read_bytes() for p in ssds}
    res = src / "resources"
    for p in sorted(res.glob("*")) if res.is_dir() else ():
        if p.suffix.lower() in (".ssv", ".ssm", ".ssb") and p.is_file():
            entries[f"resources/{p.name}"] = p.read_bytes()
    for name, fmu in sorted(fmu_paths.items()):
        fmu = Path(fmu)
        if "/" in name or "\\" in name or name in ("", ".", ".."):
            raise SspError(f"FMU archive name {name!r} must be a plain file name")
        if not fmu.is_file():
            raise SspError(f"{fmu}: FMU file not found (did `cargo-cosim build` run?)")
        entries[f"resources/{name}"] = fmu.read_bytes()
    for ssd_path in ssds:
        ssd = read_ssd(ssd_path)
        missing = sorted({c.source for c in _components(ssd.system)} - set(entries))
        if missing:
            raise SspError(f"{ssd_path}: component sources {missing} are not among the packed files "
                           f"{sorted(k for k in entries if k.endswith('.fmu'))}")
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(out.name + ".tmp")
    with zipfile.ZipFile(tmp, "w") as zf:
        for name in sorted(entries):
            _add(zf, name, entries[name], compress=not name.endswith(".fmu"))
    tmp.replace(out)
    return out


def _components(system: System) -> Iterator[Component]:
    for e in system.elements:
        if isinstance(e, System):
            yield from _components(e)
        elif isinstance(e, Component):
            yield e
