"""The variable contract of a model, as its pythonfmu FMU declares it.

The pythonfmu FMU class (``models/<Model>/<Model>.py``) registers every variable once, with unit, range, description,
start value and output dependencies, and writes its modelDescription from that list
(:mod:`cargo_cosim.fmi.runtime`). :func:`load_contract` instantiates the class, takes that modelDescription and
returns it as plain data; the native FMUs' descriptions and C variable table are generated from it
(:mod:`.description`), so the two implementations of a model cannot disagree on their interface.
"""

from __future__ import annotations

import importlib.util
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Dict, Optional, Tuple
from xml.etree.ElementTree import Element

from ...errors import FmuBuildError


@dataclass(frozen=True)
class Variable:
    """One scalar variable: attribute values as the pythonfmu modelDescription writes them (text)."""

    name: str
    value_reference: int
    type: str  # "Real", "Integer" or "Boolean" (FMI 2.0 names)
    causality: str
    variability: str
    initial: Optional[str]
    description: str
    attributes: Tuple[Tuple[str, str], ...]  # unit, min, max, nominal, start, in the order written

    def attribute(self, key: str) -> Optional[str]:
        return dict(self.attributes).get(key)


@dataclass(frozen=True)
class Contract:
    """A model's interface: model attributes, variables in value-reference order, structure, units."""

    model_name: str
    root: Element  # the pythonfmu FMI 2.0 modelDescription (read-only: copy before changing)
    variables: Tuple[Variable, ...]
    outputs: Tuple[Tuple[int, Optional[Tuple[int, ...]]], ...]  # (vr, dependency vrs or None = not declared)
    initial_unknowns: Tuple[Tuple[int, Optional[Tuple[int, ...]]], ...]

    def by_name(self) -> Dict[str, Variable]:
        return {v.name: v for v in self.variables}


def model_root(model_script: Path) -> Element:
    """The modelDescription that the pythonfmu FMU class in ``model_script`` writes (``to_xml``)."""
    model_script = Path(model_script)
    name = model_script.stem
    if not model_script.is_file():
        raise FmuBuildError(f"model script {model_script} not found (build from a source checkout)")
    module_name = f"_cargo_cosim_contract_{name}"
    spec = importlib.util.spec_from_file_location(module_name, model_script)
    module = importlib.util.module_from_spec(spec)
    try:
        spec.loader.exec_module(module)
        cls = getattr(module, name, None)
        if cls is None:
            raise FmuBuildError(f"{model_script} defines no class {name}")
        instance = cls(instance_name="contract", resources=str(model_script.parent))
        return instance.to_xml()
    finally:
        sys.modules.pop(module_name, None)


def _dependencies(text: Optional[str], index_to_vr: Dict[int, int]) -> Optional[Tuple[int, ...]]:
    if text is None:
        return None
    return tuple(index_to_vr[int(i)] for i in text.split())


def contract_from_root(root: Element) -> Contract:
    """Parse a pythonfmu FMI 2.0 modelDescription into a :class:`Contract` (checks what the C table relies on)."""
    variables = []
    for element in root.find("ModelVariables"):
        typed = list(element)
        if len(typed) != 1 or typed[0].tag not in ("Real", "Integer", "Boolean"):
            raise FmuBuildError(f"variable {element.get('name')!r}: the native FMUs support Real, Integer and "
                                f"Boolean scalars, got {[t.tag for t in typed]}")
        variables.append(Variable(
            name=element.get("name"), value_reference=int(element.get("valueReference")), type=typed[0].tag,
            causality=element.get("causality", "local"), variability=element.get("variability", "continuous"),
            initial=element.get("initial"), description=element.get("description", ""),
            attributes=tuple(typed[0].attrib.items())))
    vrs = [v.value_reference for v in variables]
    if vrs != list(range(len(vrs))):
        raise FmuBuildError(f"{root.get('modelName')}: value references must be 0..{len(vrs) - 1} in order, got {vrs}")
    index_to_vr = {i + 1: v.value_reference for i, v in enumerate(variables)}
    structure = root.find("ModelStructure")

    def unknowns(tag: str):
        node = structure.find(tag) if structure is not None else None
        if node is None:
            return ()
        return tuple((index_to_vr[int(u.get("index"))], _dependencies(u.get("dependencies"), index_to_vr))
                     for u in node.findall("Unknown"))

    return Contract(model_name=root.get("modelName"), root=root, variables=tuple(variables),
                    outputs=unknowns("Outputs"), initial_unknowns=unknowns("InitialUnknowns"))


def load_contract(model_script: Path) -> Contract:
    """The contract of the pythonfmu FMU defined in ``model_script`` (``models/<Model>/<Model>.py``)."""
    return contract_from_root(model_root(model_script))


__all__ = ["Contract", "Variable", "contract_from_root", "load_contract", "model_root"]
