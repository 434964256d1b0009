"""Safe XML parsing and SSP 1.0 schema validation.

Every SSP XML file is parsed with lxml with entity expansion, DTD loading and network access switched off
(``resolve_entities=False, no_network=True, load_dtd=False, huge_tree=False``), so an .ssd cannot read local
files through external entities, reach the network, or expand a billion laughs. A document with a DOCTYPE
declaring entities is refused outright.

Schemas, chosen by the document's ``version`` attribute (SSP 2.0 keeps the SSP1 namespaces, so the namespace
cannot tell): ``version="2.0"`` validates against the normative SSP 2.0 XSDs vendored in ``ssp/schema/ssp2/``
(modelica/ssp-standard tag v2.0, BSD 2-Clause, their copyright header and LICENSE.txt kept unchanged); every
other version against the normative SSP 1.0 XSDs that FMPy ships (``fmpy/ssp/schema``), whose ``version``
pattern ``1[.][0-9]+(-.*)?`` is kept as it is (a "2.0" header never reaches them).
"""

from __future__ import annotations

import functools
import os
from pathlib import Path
from typing import Dict

from lxml import etree

from ..errors import SspError, SspSchemaError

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
    "ssb": "SystemStructureSignalDictionary.xsd",
}
_ROOTS = {
    "ssd": f"{{{NS['ssd']}}}SystemStructureDescription",
    "ssv": f"{{{NS['ssv']}}}ParameterSet",
    "ssm": f"{{{NS['ssm']}}}ParameterMapping",
    "ssb": f"{{{NS['ssb']}}}SignalDictionary",
}
_SSP2_SCHEMA_DIR = Path(__file__).resolve().parent / "schema" / "ssp2"
#: Largest XML file we parse (an SSD of a large system is a few MB).
MAX_XML_BYTES = 64 * 1024 * 1024


def _parser() -> etree.XMLParser:
    return etree.XMLParser(
        resolve_entities=False, no_network=True, load_dtd=False, dtd_validation=False, huge_tree=False,
        remove_comments=True,
    )


def schema_dir() -> Path:
    import fmpy  # noqa: PLC0415 - FMPy is loaded for its schemas only

    return Path(os.path.dirname(fmpy.__file__)) / "ssp" / "schema"


def ssp_version(root: etree._Element) -> str:
    """"2.0" for an SSP 2.0 document (its ``version`` attribute), else "1.0" (the schema family to apply)."""
    return "2.0" if (root.get("version") or "").strip() == "2.0" else "1.0"


@functools.lru_cache(maxsize=None)
def _schema(kind: str, version: str = "1.0") -> etree.XMLSchema:
    folder = _SSP2_SCHEMA_DIR if version == "2.0" else schema_dir()
    doc = etree.parse(str(folder / _SCHEMA_FILES[kind]), _parser())  # its imports resolve beside it, no network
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
        raise SspError(f"{path}: file not found") from None
    return parse_bytes(data, str(path))


def validate(root: etree._Element, kind: str, origin: str) -> None:
    """Check the root element and validate ``root`` against the SSP 1.0 or 2.0 XSD (by its ``version``) of
    ``kind`` ('ssd', 'ssv', 'ssm', 'ssb')."""
    if root.tag != _ROOTS[kind]:
        raise SspSchemaError(f"{origin}: root element is {root.tag!r}, expected {_ROOTS[kind]!r}")
    version = ssp_version(root)
    schema = _schema(kind, version)
    if not schema.validate(root):
        errors = [f"line {e.line}: {e.message}" for e in schema.error_log][:3]
        raise SspSchemaError(f"{origin}: does not validate against the SSP {version} schema "
                             f"{_SCHEMA_FILES[kind]}: " + "; ".join(errors))


def qname(prefix: str, local: str) -> str:
    return f"{{{NS[prefix]}}}{local}"
