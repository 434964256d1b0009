"""Helpers for the SSP reader tests: tiny FMUs and SSD/SSV/SSM files written by hand into tmp_path.

The reader only reads an FMU's modelDescription.xml (with FMPy, validated), it never instantiates it, so the toy
FMUs here are zips holding a hand-written, schema-valid FMI 2.0 co-simulation modelDescription.xml and nothing
else.
"""

from __future__ import annotations

import textwrap
import zipfile
from pathlib import Path
from typing import Iterable, Optional, Sequence, Tuple

SSD_HEADER = ('<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription" '
              'xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon" '
              'xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" '
              'xmlns:ssm="http://ssp-standard.org/SSP1/SystemStructureParameterMapping" '
              'version="{version}" name="{name}">')
SSV_HEADER = ('<ssv:ParameterSet xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" '
              'xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon" version="1.0" name="{name}">')
SSM_HEADER = ('<ssm:ParameterMapping xmlns:ssm="http://ssp-standard.org/SSP1/SystemStructureParameterMapping" '
              'xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon" version="1.0">')

# name, type, causality, variability, unit, start
Var = Tuple[str, str, str, str, Optional[str], Optional[str]]

_UNITS = {"m": 'm="1"', "mm": 'm="1" factor="0.001"', "m/s": 'm="1" s="-1"', "N": 'kg="1" m="1" s="-2"',
          "degC": 'K="1" offset="273.15"', "K": 'K="1"', "s": 's="1"'}


def model_description(name: str, variables: Sequence[Var], enum_items: Iterable[Tuple[str, int]] = ()) -> str:
    units = sorted({v[4] for v in variables if v[4]})
    unit_xml = "".join(f'<Unit name="{u}"><BaseUnit {_UNITS[u]}/></Unit>' for u in units)
    enum_items = list(enum_items)
    types = ""
    if enum_items:
        items = "".join(f'<Item name="{n}" value="{v}"/>' for n, v in enum_items)
        types = f'<TypeDefinitions><SimpleType name="Mode"><Enumeration>{items}</Enumeration></SimpleType>' \
                f'</TypeDefinitions>'
    svs, outputs = [], []
    for i, (vname, vtype, caus, var, unit, start) in enumerate(variables, start=1):
        attrs = []
        if vtype == "Enumeration":
            attrs.append('declaredType="Mode"')
        if unit:
            attrs.append(f'unit="{unit}"')
        initial = ""
        if caus in ("output", "calculatedParameter"):
            initial = ' initial="calculated"'
            outputs.append(i)
        elif start is not None:
            attrs.append(f'start="{start}"')
        svs.append(f'<ScalarVariable name="{vname}" valueReference="{i}" causality="{caus}" '
                   f'variability="{var}"{initial}><{vtype} {" ".join(attrs)}/></ScalarVariable>')
    out_idx = [i for i in outputs if variables[i - 1][2] == "output"]
    outs = "<Outputs>" + "".join(f'<Unknown index="{i}"/>' for i in out_idx) + "</Outputs>" if out_idx else ""
    inits = ("<InitialUnknowns>" + "".join(f'<Unknown index="{i}"/>' for i in outputs) + "</InitialUnknowns>"
             if outputs else "")
    return textwrap.dedent(f"""\
        <?xml version="1.0" encoding="UTF-8"?>
        <fmiModelDescription fmiVersion="2.0" modelName="{name}" guid="{{00000000-0000-0000-0000-000000000000}}"
            variableNamingConvention="flat">
          <CoSimulation modelIdentifier="{name}"/>
          {"<UnitDefinitions>" + unit_xml + "</UnitDefinitions>" if unit_xml else ""}
          {types}
          <ModelVariables>{"".join(svs)}</ModelVariables>
          <ModelStructure>{outs}{inits}</ModelStructure>
        </fmiModelDescription>
        """)


def write_fmu(path: Path, name: str, variables: Sequence[Var], enum_items=()) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    with zipfile.ZipFile(path, "w") as zf:
        zf.writestr("modelDescription.xml", model_description(name, variables, enum_items))
    return path


#: A source with a Real output in mm, Integer/Boolean/Enumeration outputs and a Real parameter.
SOURCE_VARS: Sequence[Var] = (
    ("y", "Real", "output", "continuous", "mm", None),
    ("w", "Real", "output", "continuous", "m", None),
    ("n", "Integer", "output", "discrete", None, None),
    ("b", "Boolean", "output", "discrete", None, None),
    ("e", "Enumeration", "output", "discrete", None, None),
    ("s", "String", "output", "discrete", None, None),
    ("gain", "Real", "parameter", "fixed", None, "1.0"),
)
#: A sink with inputs of every type, parameters of every type and a calculated output.
SINK_VARS: Sequence[Var] = (
    ("u", "Real", "input", "continuous", "m", "0.0"),
    ("u2", "Real", "input", "continuous", None, "0.0"),
    ("k", "Integer", "input", "discrete", None, "0"),
    ("flag", "Boolean", "input", "discrete", None, "false"),
    ("mode", "Enumeration", "input", "discrete", None, "1"),
    ("text", "String", "input", "discrete", None, ""),
    ("p", "Real", "parameter", "fixed", "m", "1.0"),
    ("q", "Integer", "parameter", "fixed", None, "0"),
    ("on", "Boolean", "parameter", "fixed", None, "false"),
    ("kind", "Enumeration", "parameter", "fixed", None, "1"),
    ("label", "String", "parameter", "fixed", None, "x"),
    ("temp", "Real", "parameter", "fixed", "degC", "20.0"),
    ("out", "Real", "output", "continuous", "m", None),
)
ENUM_ITEMS = (("low", 1), ("mid", 2), ("high", 3))


def make_toy_dir(tmp_path: Path) -> Path:
    """A folder with resources/Source.fmu and resources/Sink.fmu (no SSD yet)."""
    write_fmu(tmp_path / "resources" / "Source.fmu", "Source", SOURCE_VARS, ENUM_ITEMS)
    write_fmu(tmp_path / "resources" / "Sink.fmu", "Sink", SINK_VARS, ENUM_ITEMS)
    return tmp_path


def ssd(body: str, name: str = "toy", version: str = "1.0", tail: str = "") -> str:
    return ('<?xml version="1.0" encoding="UTF-8"?>\n' + SSD_HEADER.format(version=version, name=name)
            + body + tail + "</ssd:SystemStructureDescription>\n")


def ssv(name: str, params: str, units: str = "") -> str:
    return ('<?xml version="1.0" encoding="UTF-8"?>\n' + SSV_HEADER.format(name=name)
            + f"<ssv:Parameters>{params}</ssv:Parameters>{units}</ssv:ParameterSet>\n")


def ssm(entries: str) -> str:
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + SSM_HEADER + entries + "</ssm:ParameterMapping>\n"


def real(name: str, value, unit: Optional[str] = None) -> str:
    u = f' unit="{unit}"' if unit else ""
    return f'<ssv:Parameter name="{name}"><ssv:Real value="{value}"{u}/></ssv:Parameter>'


def typed(name: str, vtype: str, value) -> str:
    return f'<ssv:Parameter name="{name}"><ssv:{vtype} value="{value}"/></ssv:Parameter>'


def connector(name: str, kind: str, vtype: Optional[str] = "Real", unit: Optional[str] = None) -> str:
    if vtype is None:
        return f'<ssd:Connector name="{name}" kind="{kind}"/>'
    u = f' unit="{unit}"' if unit else ""
    return f'<ssd:Connector name="{name}" kind="{kind}"><ssc:{vtype}{u}/></ssd:Connector>'


def units_xml(*names: str) -> str:
    return "<ssd:Units>" + "".join(f'<ssc:Unit name="{u}"><ssc:BaseUnit {_UNITS[u]}/></ssc:Unit>'
                                   for u in names) + "</ssd:Units>"
