"""Generate, from a model's :class:`~.contract.Contract`, everything of a native FMU that names its variables.

- :func:`fmi2_model_description`: the pythonfmu FMU's modelDescription with only what concerns the
  implementation changed: ``guid``, ``generationTool``, ``<CoSimulation>`` (capabilities, ``<SourceFiles>``)
  and ``<LogCategories>``. Variables, units, ranges, start values, descriptions, ModelStructure are the
  pythonfmu FMU's, element for element.
- :func:`fmi3_model_description`: the same variables as FMI 3.0 ``Float64``/``Int32``/``Boolean`` with the same
  value references, units, ranges, start values and descriptions; ``<Output>``/``<InitialUnknown>`` with the
  same dependencies, written as value references (FMI 3.0 section 2.4.8).
- :func:`fmi3_build_description`: ``sources/buildDescription.xml`` (FMI 3.0 section 2.5.1).
- :func:`variables_header`: ``model_variables.h``, the C table ``CV_VARIABLES`` and the slots ``R_<name>``,
  ``I_<name>``, ``B_<name>`` that the C model code uses (../common/cosim.h).
- :func:`content_token`: the GUID / instantiationToken, from the sources and the description with the token
  left blank: the same content gives the same token, any change another.
"""

from __future__ import annotations

import copy
import hashlib
import re
import uuid
from typing import Iterable, Sequence
from xml.dom.minidom import parseString
from xml.etree.ElementTree import Element, SubElement, tostring

from ... import __version__ as CARGO_COSIM_VERSION
from .contract import Contract, Variable

TOKEN_PLACEHOLDER = "{00000000-0000-0000-0000-000000000000}"
TOKEN_NAMESPACE = uuid.uuid5(uuid.NAMESPACE_DNS, "cargo-cosim.native-fmu")
"""Namespace of the content tokens (uuid5 of a fixed name: arbitrary, documented, never changed)."""

LOG_CATEGORIES = (
    ("logStatusError", "Errors: bad parameters or inputs, calls in the wrong state (always reported)."),
    ("logStatusWarning", "Warnings."),
    ("logCalls", "A trace of every FMI function called."),
)
_FMI3_TYPES = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean"}
_C_TYPES = {"Real": ("CV_REAL", "R"), "Integer": ("CV_INTEGER", "I"), "Boolean": ("CV_BOOLEAN", "B")}
_C_CAUSALITY = {"parameter": "CV_PARAMETER", "calculatedParameter": "CV_CALCULATED_PARAMETER",
                "input": "CV_INPUT", "output": "CV_OUTPUT"}
_IDENTIFIER = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")


def _pretty(root: Element) -> bytes:
    return parseString(tostring(root, "UTF-8")).toprettyxml(encoding="UTF-8")


def _generation_tool(fmi_version: str) -> str:
    return f"cargo-cosim {CARGO_COSIM_VERSION} native C FMU (FMI {fmi_version} headers of FMPy)"


def _log_categories() -> Element:
    element = Element("LogCategories")
    for name, description in LOG_CATEGORIES:
        SubElement(element, "Category", {"name": name, "description": description})
    return element


def _model_text(contract: Contract) -> str:
    return (contract.root.get("description", "").rstrip() + " Native C implementation of the pythonfmu FMU's "
            "contract (no Python inside).").strip()


def fmi2_model_description(contract: Contract, model_identifier: str, source_files: Sequence[str],
                           token: str = TOKEN_PLACEHOLDER) -> bytes:
    """FMI 2.0 ``modelDescription.xml`` of the native FMU (see the module docstring)."""
    root = copy.deepcopy(contract.root)
    root.set("guid", token)
    root.set("generationTool", _generation_tool("2.0"))
    root.set("description", _model_text(contract))
    cosim = Element("CoSimulation", {
        "modelIdentifier": model_identifier, "needsExecutionTool": "false",
        "canHandleVariableCommunicationStepSize": "true", "canInterpolateInputs": "false",
        "maxOutputDerivativeOrder": "0", "canRunAsynchronuously": "false",
        "canBeInstantiatedOnlyOncePerProcess": "false", "canNotUseMemoryManagementFunctions": "false",
        "canGetAndSetFMUstate": "true", "canSerializeFMUstate": "true", "providesDirectionalDerivative": "false"})
    files = SubElement(cosim, "SourceFiles")
    for name in source_files:
        SubElement(files, "File", {"name": name})
    children = []
    for child in root:
        if child.tag == "CoSimulation":
            children.append(cosim)
        elif child.tag == "LogCategories":
            children.append(_log_categories())
        else:
            children.append(child)
    if not any(c.tag == "LogCategories" for c in children):  # after UnitDefinitions/TypeDefinitions (schema order)
        at = max(i for i, c in enumerate(children) if c.tag in ("CoSimulation", "UnitDefinitions", "TypeDefinitions"))
        children.insert(at + 1, _log_categories())
    for child in list(root):
        root.remove(child)
    root.extend(children)
    return _pretty(root)


def _unit_element(name: str) -> Element:
    from ..runtime.units import BASE_UNIT_ATTRIBUTES, base_unit_exponents  # noqa: PLC0415 - fmi.runtime imports pythonfmu

    unit = Element("Unit", {"name": name})
    exponents = base_unit_exponents(name)
    SubElement(unit, "BaseUnit", {k: str(exponents[k]) for k in BASE_UNIT_ATTRIBUTES if k in exponents})
    return unit


def _fmi3_variable(variable: Variable) -> Element:
    attrib = {"name": variable.name, "valueReference": str(variable.value_reference),
              "description": variable.description, "causality": variable.causality,
              "variability": variable.variability}
    if variable.initial is not None:
        attrib["initial"] = variable.initial
    for key, value in variable.attributes:
        attrib[key] = value
    return Element(_FMI3_TYPES[variable.type], attrib)


def _fmi3_unknowns(parent: Element, tag: str, unknowns) -> None:
    for vr, dependencies in unknowns:
        attrib = {"valueReference": str(vr)}
        if dependencies is not None:
            attrib["dependencies"] = " ".join(str(d) for d in dependencies)
        SubElement(parent, tag, attrib)


def fmi3_model_description(contract: Contract, model_identifier: str, token: str = TOKEN_PLACEHOLDER) -> bytes:
    """FMI 3.0 ``modelDescription.xml`` of the native co-simulation FMU (see the module docstring)."""
    source = contract.root
    attrib = {"fmiVersion": "3.0", "modelName": contract.model_name, "instantiationToken": token,
              "description": _model_text(contract), "generationTool": _generation_tool("3.0")}
    for key in ("author", "version", "copyright", "license", "variableNamingConvention"):
        if source.get(key) is not None:
            attrib[key] = source.get(key)
    root = Element("fmiModelDescription", attrib)
    SubElement(root, "CoSimulation", {
        "modelIdentifier": model_identifier, "needsExecutionTool": "false",
        "canBeInstantiatedOnlyOncePerProcess": "false", "canGetAndSetFMUState": "true",
        "canSerializeFMUState": "true", "providesDirectionalDerivatives": "false",
        "providesAdjointDerivatives": "false", "providesPerElementDependencies": "false",
        "maxOutputDerivativeOrder": "0", "providesIntermediateUpdate": "false",
        "mightReturnEarlyFromDoStep": "false", "canReturnEarlyAfterIntermediateUpdate": "false",
        "canHandleVariableCommunicationStepSize": "true", "hasEventMode": "false"})
    units = copy.deepcopy(source.find("UnitDefinitions")) if source.find("UnitDefinitions") is not None else None
    if units is None:
        units = Element("UnitDefinitions")
    if not any(u.get("name") == "s" for u in units):  # the independent variable's unit
        units.append(_unit_element("s"))
        units[:] = sorted(units, key=lambda u: u.get("name"))
    root.append(units)
    root.append(_log_categories())
    experiment = source.find("DefaultExperiment")
    if experiment is not None:
        root.append(copy.deepcopy(experiment))
    variables = SubElement(root, "ModelVariables")
    for variable in contract.variables:
        variables.append(_fmi3_variable(variable))
    # FMI 3.0 section 2.4.7: exactly one independent variable; value reference after the contract's (fmi3.c)
    SubElement(variables, "Float64", {"name": "time", "valueReference": str(len(contract.variables)),
                                      "description": "Simulation time.", "causality": "independent",
                                      "variability": "continuous", "unit": "s"})
    structure = SubElement(root, "ModelStructure")
    _fmi3_unknowns(structure, "Output", contract.outputs)
    _fmi3_unknowns(structure, "InitialUnknown", contract.initial_unknowns)
    return _pretty(root)


def fmi3_build_description(model_identifier: str, source_files: Sequence[str]) -> bytes:
    """``sources/buildDescription.xml``: one C99 source file set, include directory ``sources/`` itself."""
    root = Element("fmiBuildDescription", {"fmiVersion": "3.0"})
    config = SubElement(root, "BuildConfiguration", {"modelIdentifier": model_identifier})
    files = SubElement(config, "SourceFileSet", {"language": "C99"})
    for name in source_files:
        SubElement(files, "SourceFile", {"name": name})
    SubElement(config, "Library", {"name": "m"})  # libm on POSIX hosts (math.h functions)
    return _pretty(root)


def _c_double(text: str) -> str:
    value = float(text)
    return repr(value) if value == value and abs(value) != float("inf") else "0.0"


def variables_header(contract: Contract) -> str:
    """``model_variables.h`` (see ../common/cosim.h): counts, slots and the variable table."""
    slots = {"Real": 0, "Integer": 0, "Boolean": 0}
    enums = {"Real": [], "Integer": [], "Boolean": []}
    rows = []
    for v in contract.variables:
        if not _IDENTIFIER.match(v.name):
            raise ValueError(f"{contract.model_name}: variable name {v.name!r} is not a C identifier")
        ctype, prefix = _C_TYPES[v.type]
        slot = slots[v.type]
        slots[v.type] += 1
        enums[v.type].append(f"    {prefix}_{v.name} = {slot}, /* vr {v.value_reference} */")
        start = v.attribute("start")
        if v.type == "Boolean":
            start_c = "1.0" if start in ("true", "1") else "0.0"
        else:
            start_c = _c_double(start) if start is not None else "0.0"
        low, high = v.attribute("min"), v.attribute("max")
        unit = v.attribute("unit") or ""
        rows.append(f'    {{"{v.name}", {ctype}, {_C_CAUSALITY[v.causality]}, {int(v.variability == "tunable")}, '
                    f'"{unit}", {prefix}_{v.name}, {start_c}, {int(low is not None)}, {int(high is not None)}, '
                    f'{_c_double(low) if low is not None else "0.0"}, '
                    f'{_c_double(high) if high is not None else "0.0"}}},')
    lines = [
        f"/* Generated by cargo_cosim.fmi.native from the pythonfmu FMU "
        f"models/{contract.model_name}/{contract.model_name}.py: do not edit.",
        " * The variable contract of the native FMU: the same names, value references, types, causalities, units,",
        " * start values and ranges as the pythonfmu FMU's modelDescription. */",
        "#ifndef CV_MODEL_VARIABLES_H",
        "#define CV_MODEL_VARIABLES_H",
        "",
        f'#define CV_MODEL_NAME "{contract.model_name}"',
        f"#define CV_N_VARIABLES {len(contract.variables)}",
        f"#define CV_N_REAL {slots['Real']}",
        f"#define CV_N_INTEGER {slots['Integer']}",
        f"#define CV_N_BOOLEAN {slots['Boolean']}",
        "",
    ]
    for kind, comment in (("Real", "Real slots (cv_values.r)"), ("Integer", "Integer slots (cv_values.i)"),
                          ("Boolean", "Boolean slots (cv_values.b)")):
        if enums[kind]:
            lines += [f"/* {comment} */", "enum {", *enums[kind], "};", ""]
    lines += [
        "#endif",
        "",
        "#if defined(CV_VARIABLE_TABLE) && !defined(CV_MODEL_VARIABLES_TABLE)",
        "#define CV_MODEL_VARIABLES_TABLE",
        "/* name, type, causality, tunable, unit, slot, start, has_min, has_max, min, max; index = value reference */",
        "const cv_variable CV_VARIABLES[CV_N_VARIABLES] = {",
        *rows,
        "};",
        "#endif",
        "",
    ]
    return "\n".join(lines)


def token_header(token: str) -> str:
    return ("/* Generated by cargo_cosim.fmi.native from the FMU's content: do not edit. */\n"
            f'#define CV_TOKEN "{token}"\n')


def content_token(fmi_version: str, description_without_token: bytes, sources: Iterable[tuple]) -> str:
    """``{uuid}`` from the FMI version, the description (token blank) and the (name, bytes) of every source."""
    digest = hashlib.sha256()
    for label, data in [("fmiVersion", fmi_version.encode()), ("modelDescription", description_without_token),
                        *sorted(sources)]:
        digest.update(label.encode() + b"\0" + len(data).to_bytes(8, "little") + data)
    return "{" + str(uuid.uuid5(TOKEN_NAMESPACE, digest.hexdigest())) + "}"


__all__ = ["LOG_CATEGORIES", "TOKEN_PLACEHOLDER", "content_token", "fmi2_model_description",
           "fmi3_build_description", "fmi3_model_description", "token_header", "variables_header"]
