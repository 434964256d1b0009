"""FMU declarations of physics parameters: the metadata of a dataclass field that an FMU exposes as a parameter.

A parameter is declared once, on its physics dataclass field::

    k_securing_N_per_m: float = field(default=8e4, metadata=fmu(
        "k_securing", "N/m", "Equivalent securing stiffness k3 (stiffness_model 0).", min=1e-3, max=1e10,
        nominal=8e4))

The field keeps its SI-suffixed physics name and its default; the declaration adds what an FMU variable needs
and the physics name lacks: the plain FMU name (the unit lives in the ``unit`` attribute, DESIGN.md "Co-simulation
contract"), the unit, a full-sentence description and the allowed range. The physics never reads it. The FMU
authoring layer (``cargo_cosim.fmi.runtime.declare``) registers the FMU parameters from these fields (start value
= the field's default), rebuilds the dataclass from the FMU's attributes in ``setup()``, and names the FMU
variable in a :class:`~cargo_cosim.physics.errors.ParameterError` raised for the field.

Plain data only, so the physics layer stays free of FMI: an Integer parameter (an ``int`` or ``IntEnum`` field)
has no unit (FMI 2.0 Integer has none) and, for an ``IntEnum``, takes its range from the enum's values.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType

METADATA_KEY = "cargo_cosim.fmu"
"""The key of a :class:`FmuParameter` in a dataclass field's ``metadata``."""


@dataclass(frozen=True)
class FmuParameter:
    """How an FMU exposes one physics field: FMU variable name, unit (None for Integer), description, range."""

    name: str
    unit: str | None
    description: str
    min: float | None = None
    max: float | None = None
    nominal: float | None = None


def fmu(name: str, unit: str | None, description: str, *, min: float | None = None,
        max: float | None = None, nominal: float | None = None) -> Mapping[str, FmuParameter]:
    """Field metadata declaring the FMU parameter ``name`` of a physics field (``field(metadata=fmu(...))``)."""
    return MappingProxyType({METADATA_KEY: FmuParameter(name, unit, description, min, max, nominal)})


def declaration(metadata: Mapping[str, object]) -> FmuParameter | None:
    """The :class:`FmuParameter` of a field's metadata, or None for a field no FMU exposes."""
    found = metadata.get(METADATA_KEY)
    return found if isinstance(found, FmuParameter) else None


__all__ = ["METADATA_KEY", "FmuParameter", "declaration", "fmu"]
