"""The SSP 2.0 connector kinds structuralParameter, constant and local and ``ssc:Dimension sizeConnector`` as
read, written and refused (no FMU opened); the runs are in ``tests/master/test_master_fmi3_structural.py``.

Source: SSP 2.0 5___ssd.adoc (Connector "kind"; "Allowed Connections") and 4___common_content.adoc
("Dimension"), modelica/ssp-standard v2.0.
"""

from __future__ import annotations

import pytest

from cargo_cosim.errors import SspSchemaError
from cargo_cosim.ssp.connect import _ALLOWED
from cargo_cosim.ssp.model import ConnectorKind
from cargo_cosim.ssp.reader import parse_ssd
from cargo_cosim.ssp.writer import ssd_to_xml
from cargo_cosim.ssp.xmlsafe import parse_bytes

from support.ssp_toys import SSD_HEADER


def _ssd(connectors: str) -> bytes:
    return (SSD_HEADER.format(version="2.0", name="t") + '<ssd:System name="s"><ssd:Connectors>' + connectors
            + "</ssd:Connectors></ssd:System></ssd:SystemStructureDescription>").encode()


SIZED = ('<ssd:Connector name="n" kind="structuralParameter"><ssc:UInt64/></ssd:Connector>'
         '<ssd:Connector name="c" kind="constant"><ssc:Int32/></ssd:Connector>'
         '<ssd:Connector name="v" kind="local"><ssc:Float64/></ssd:Connector>'
         '<ssd:Connector name="m" kind="output"><ssc:Float64/><ssc:Dimension size="2"/>'
         '<ssc:Dimension sizeConnector="n"/></ssd:Connector>')


def test_the_ssp2_kinds_and_a_size_connector_are_read_and_written_back() -> None:
    first = parse_ssd(parse_bytes(_ssd(SIZED), "t.ssd"), None)
    kinds = [c.kind for c in first.system.connectors]
    assert kinds == [ConnectorKind.STRUCTURAL_PARAMETER, ConnectorKind.CONSTANT, ConnectorKind.LOCAL,
                     ConnectorKind.OUTPUT]
    m = first.system.connector("m")
    assert m is not None and m.dimensions == (2, 0) and m.size_connectors == ((1, "n"),)  # 0 until resolved
    written = ssd_to_xml(first)
    assert b'<ssc:Dimension sizeConnector="n"/>' in written and b'<ssc:Dimension size="2"/>' in written
    assert parse_ssd(parse_bytes(written, "again.ssd"), None).system == first.system


def test_an_unspecified_connector_is_refused_in_one_line() -> None:
    with pytest.raises(SspSchemaError) as info:
        parse_ssd(parse_bytes(_ssd('<ssd:Connector name="p" kind="unspecified"><ssc:Float64/></ssd:Connector>'),
                              "t.ssd"), None)
    text = str(info.value)
    assert "\n" not in text and "connector 'p': kind 'unspecified' is not supported" in text and "acausal" in text


def test_a_parameter_value_dimension_takes_no_size_connector() -> None:
    # SSP 2.0 4___common_content.adoc "Dimension": for parameter values only size can be used
    from cargo_cosim.ssp.reader import parse_ssv

    ssv = (b'<?xml version="1.0" encoding="UTF-8"?><ssv:ParameterSet '
           b'xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" '
           b'xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon" version="2.0" name="p"><ssv:Parameters>'
           b'<ssv:Parameter name="k"><ssv:Float64 value="1 2"/><ssc:Dimension sizeConnector="n"/></ssv:Parameter>'
           b'</ssv:Parameters></ssv:ParameterSet>')
    with pytest.raises(SspSchemaError, match="a parameter value's dimension needs a fixed size"):
        parse_ssv(parse_bytes(ssv, "p.ssv"), None)


@pytest.mark.parametrize("source, destination, allowed", [
    ((True, ConnectorKind.STRUCTURAL_PARAMETER), (False, ConnectorKind.STRUCTURAL_PARAMETER), True),
    ((False, ConnectorKind.CONSTANT), (False, ConnectorKind.STRUCTURAL_PARAMETER), True),
    ((False, ConnectorKind.CONSTANT), (False, ConnectorKind.INPUT), True),
    ((False, ConnectorKind.LOCAL), (False, ConnectorKind.INPUT), True),
    ((True, ConnectorKind.PARAMETER), (False, ConnectorKind.STRUCTURAL_PARAMETER), False),
    ((False, ConnectorKind.OUTPUT), (False, ConnectorKind.STRUCTURAL_PARAMETER), False),
    ((False, ConnectorKind.CALCULATED_PARAMETER), (False, ConnectorKind.STRUCTURAL_PARAMETER), False),
    ((False, ConnectorKind.LOCAL), (False, ConnectorKind.PARAMETER), False),
], ids=["system-structural-to-structural", "constant-to-structural", "constant-to-input", "local-to-input",
        "system-parameter-to-structural", "output-to-structural", "calculated-to-structural", "local-to-parameter"])
def test_the_allowed_connections_table_of_ssp2(source, destination, allowed) -> None:
    # rows of SSP 2.0 5___ssd.adoc "Allowed Connections" (True: the system's own connector, False: an element's)
    assert ((*source, *destination) in _ALLOWED) is allowed
    assert len(_ALLOWED) == 42  # the table has 42 rows
