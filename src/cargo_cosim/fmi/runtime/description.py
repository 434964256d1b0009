"""Complete the modelDescription that pythonfmu writes, inside the model class (not by rewriting the built file).

pythonfmu's ``Fmi2Slave.to_xml`` leaves out what ``fmpy.validation.validate_fmu`` and third-party importers need.
:func:`complete_model_description` adds, from the same registered variables the running FMU uses:

- ``UnitDefinitions`` with the SI ``BaseUnit`` exponents of every unit used (FMI 2.0 section 2.2.2);
- ``ModelStructure/Outputs`` with ``dependencies`` where a variable declares them (``depends_on``), and
  ``InitialUnknowns``: every output and calculated parameter (FMI 2.0 section 2.2.8: all outputs with initial =
  approx/calculated and all calculated parameters), with ``dependencies`` on the knowns of Initialization Mode
  where the variable declares them (``initial_depends_on``);
- a GUID that is a function of the content only: UUID-5 of the SHA-256 of the bundled sources' digest and of the
  rest of the description, so the same sources give a byte-identical modelDescription; the generation date,
  the only other varying attribute, is left out (it is optional in FMI 2.0).
"""

from __future__ import annotations

import hashlib
import uuid
from typing import Iterable, Mapping
from xml.etree.ElementTree import Element, SubElement, tostring

from pythonfmu.enums import Fmi2Causality, Fmi2Initial

from .units import BASE_UNIT_ATTRIBUTES, base_unit_exponents

# namespace of the content-derived GUIDs (uuid5 of the DNS name of nothing real: fixed, arbitrary, documented)
GUID_NAMESPACE = uuid.uuid5(uuid.NAMESPACE_DNS, "cargo-cosim.fmu")

# FMI 2.0 fmiModelDescription children in schema order (fmi2ModelDescription.xsd)
_CHILD_ORDER = (
    "ModelExchange",
    "CoSimulation",
    "UnitDefinitions",
    "TypeDefinitions",
    "LogCategories",
    "DefaultExperiment",
    "VendorAnnotations",
    "ModelVariables",
    "ModelStructure",
)


def unit_definitions(units: Iterable[str]) -> Element:
    """``<UnitDefinitions>`` with one ``<Unit name=...><BaseUnit .../></Unit>`` per unit, sorted by name."""
    element = Element("UnitDefinitions")
    for name in sorted(set(units)):
        unit = SubElement(element, "Unit", {"name": name})
        exponents = base_unit_exponents(name)
        SubElement(unit, "BaseUnit", {k: str(exponents[k]) for k in BASE_UNIT_ATTRIBUTES if k in exponents})
    return element


def _is_initial_unknown(variable) -> bool:
    if variable.causality == Fmi2Causality.calculatedParameter:
        return True
    if variable.causality == Fmi2Causality.output:
        return variable.initial in (None, Fmi2Initial.approx, Fmi2Initial.calculated)
    return False


def model_structure(variables: Mapping[int, object]) -> Element:
    """``<ModelStructure>`` with Outputs and InitialUnknowns (1-based indices into ModelVariables)."""
    ordered = list(variables.values())
    index_of = {v.name: i + 1 for i, v in enumerate(ordered)}
    structure = Element("ModelStructure")

    def unknown(parent: Element, position: int, variable, attribute: str = "depends_on") -> None:
        attrib = {"index": str(position)}
        depends_on = getattr(variable, attribute, None)
        if depends_on is not None:
            try:
                attrib["dependencies"] = " ".join(str(index_of[name]) for name in depends_on)
            except KeyError as exc:
                raise ValueError(f"{variable.name!r} depends on unknown variable {exc.args[0]!r}") from None
        SubElement(parent, "Unknown", attrib)

    outputs = [(i + 1, v) for i, v in enumerate(ordered) if v.causality == Fmi2Causality.output]
    if outputs:
        node = SubElement(structure, "Outputs")
        for position, variable in outputs:
            unknown(node, position, variable)
    initial = [(i + 1, v) for i, v in enumerate(ordered) if _is_initial_unknown(v)]
    if initial:
        node = SubElement(structure, "InitialUnknowns")
        for position, variable in initial:
            # the knowns of Initialization Mode (inputs, exact parameters) the start value depends on, where the
            # model declares them (``initial_depends_on``); undeclared = all, which an importer must treat as
            # feedthrough from every input (OMSimulator then reports algebraic loops)
            unknown(node, position, variable, "initial_depends_on")
    return structure


def content_guid(root: Element, source_digest: str) -> str:
    """GUID ``{...}`` from the bundled sources' digest and the description with its guid attribute blanked."""
    saved = root.get("guid")
    root.set("guid", "")
    try:
        text = tostring(root, encoding="unicode")
    finally:
        if saved is not None:
            root.set("guid", saved)
    digest = hashlib.sha256((source_digest + "\n" + text).encode("utf-8")).hexdigest()
    return "{" + str(uuid.uuid5(GUID_NAMESPACE, digest)) + "}"


def complete_model_description(root: Element, variables: Mapping[int, object], source_digest: str,
                               generation_tool: str) -> Element:
    """Add UnitDefinitions, a complete ModelStructure and a content GUID to pythonfmu's ``root`` (in place)."""
    root.attrib.pop("generationDateAndTime", None)
    root.set("generationTool", generation_tool)
    for old in root.findall("UnitDefinitions") + root.findall("ModelStructure"):
        root.remove(old)
    units = [v.unit for v in variables.values() if getattr(v, "unit", None)]
    children = list(root)
    if units:
        children.append(unit_definitions(units))
    children.append(model_structure(variables))
    children.sort(key=lambda e: _CHILD_ORDER.index(e.tag))  # stable: keeps pythonfmu's order otherwise
    for child in list(root):
        root.remove(child)
    root.extend(children)
    root.set("guid", content_guid(root, source_digest))
    return root
