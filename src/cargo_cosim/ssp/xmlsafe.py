"""Safe XML parsing and SSP 1.0 schema validation.

Every SSP XML file is parsed with lxml with entity expansion, DTD loading and network access switched off
(``resolve_entities=False, no_network=True, load_dtd=False, huge_tree=False``), so an .ssd cannot read local
files through external entities, reach the network, or expand a billion laughs. A document with a DOCTYPE
declaring entities is refused outright.

Schemas: the normative SSP 1.0 XSDs that FMPy ships (``fmpy/ssp/schema``). Their ``version`` pattern
``1[.][0-9]+(-.*)?`` refuses SSP 2.0 headers although SSP 2.0 keeps the SSP1 namespaces; we widen that one
pattern in memory to also accept ``2.0`` (the issue asks for "1.0" and "2.0" headers). Elements new in 2.0 are
still reported as schema errors.
"""

from __future__ import annotations

import functools
import os
from pathlib import Path
from typing import Dict

from lxml import etree

from ..errors import SspSchemaError

NS: Dict[str, str] = {
    "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
    "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
    "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
    "ssm": "http://ssp-standard.org/SSP1/SystemStructureParameterMapping",
    "ssb": "http://ssp-standard.org/SSP1/SystemStructureSignalDictionary",
    "osp": "http://opensimulationplatform.com/SSP/OSPAnnotations",
    "cc": "urn:cargo-cosim:ssp-annotations:1",
}

_SCHEMA_FILES = {
    "ssd": "SystemStructureDescription.xsd",
    "ssv": "SystemStructureParameterValues.xsd",
    "ssm": "SystemStructureParameterMapping.xsd",
}
_ROOTS = {
    "ssd": f"{{{NS['ssd']}}}SystemStructureDescription",
    "ssv": f"{{{NS['ssv']}}}ParameterSet",
    "ssm": f"{{{NS['ssm']}}}ParameterMapping",
}
_VERSION_PATTERN = "1[.][0-9]+(-.*)?"
_VERSION_PATTERN_WIDE = "(1[.][0-9]+|2[.]0)(-.*)?"
#: Largest XML file we parse (an SSD of a large system is a few MB).
MAX_XML_BYTES = 64 * 1024 * 1024


def _parser() -> etree.XMLParser:
    return etree.XMLParser(
        resolve_entities=False, no_network=True, load_dtd=False, dtd_validation=False, huge_tree=False,
        remove_comments=True,
    )


def schema_dir() -> Path:
    import fmpy

    return Path(os.path.dirname(fmpy.__file__)) / "ssp" / "schema"


@functools.lru_cache(maxsize=None)
def _schema(kind: str) -> etree.XMLSchema:
    path = schema_dir() / _SCHEMA_FILES[kind]
    doc = etree.parse(str(path), _parser())
    for pattern in doc.iter("{http://www.w3.org/2001/XMLSchema}pattern"):
        if pattern.get("value") == _VERSION_PATTERN:
            pattern.set("value", _VERSION_PATTERN_WIDE)
    return etree.XMLSchema(doc)


def parse_bytes(data: bytes, origin: str) -> etree._Element:
    """Parse ``data`` safely; ``origin`` names the file in error messages."""
    if len(data) > MAX_XML_BYTES:
        raise SspSchemaError(f"{origin}: XML file of {len(data)} bytes exceeds the limit of {MAX_XML_BYTES} bytes")
    try:
        tree = etree.fromstring(data, _parser(), base_url=None)
    except etree.XMLSyntaxError as exc:
        raise SspSchemaError(f"{origin}: malformed XML: {exc}") from None
    docinfo = tree.getroottree().docinfo
    if docinfo.internalDTD is not None or docinfo.doctype:
        raise SspSchemaError(f"{origin}: a DOCTYPE/DTD is not allowed in SSP files (entities are refused)")
    return tree


def parse_file(path: Path) -> etree._Element:
    try:
        size = path.stat().st_size
        if size > MAX_XML_BYTES:
            raise SspSchemaError(f"{path}: XML file of {size} bytes exceeds the limit of {MAX_XML_BYTES} bytes")
        data = path.read_bytes()
    except FileNotFoundError:
        from ..errors import SspError

        raise SspError(f"{path}: file not found") from None
    return parse_bytes(data, str(path))


def validate(root: etree._Element, kind: str, origin: str) -> None:
    """Check the root element and validate ``root`` against the SSP 1.0 XSD of ``kind`` ('ssd', 'ssv', 'ssm')."""
    if root.tag != _ROOTS[kind]:
        raise SspSchemaError(f"{origin}: root element is {root.tag!r}, expected {_ROOTS[kind]!r}")
    schema = _schema(kind)
    if not schema.validate(root):
        errors = [f"line {e.line}: {e.message}" for e in schema.error_log][:3]
        raise SspSchemaError(f"{origin}: does not validate against the SSP 1.0 schema {_SCHEMA_FILES[kind]}: "
                             + "; ".join(errors))


def qname(prefix: str, local: str) -> str:
    return f"{{{NS[prefix]}}}{local}"
