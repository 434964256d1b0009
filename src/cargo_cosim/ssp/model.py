"""SSP 1.0 files as plain, frozen data: what an .ssd, .ssv or .ssm says, before it is resolved.

These dataclasses mirror the XML (SystemStructureDescription / ParameterSet / ParameterMapping, SSP 1.0 with the
SSP1 namespaces) closely enough to be written back (:mod:`cargo_cosim.ssp.writer`). They hold no runtime state
(no open FMU, no cached value): :mod:`cargo_cosim.ssp.resolve` turns them into a
:class:`cargo_cosim.ssp.flat.FlatSystem`.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field
from pathlib import Path
from typing import Optional, Tuple, Union

from .flat import DefaultExperiment, ScalarValue, VariableType

__all__ = [
    "BaseUnit",
    "Unit",
    "EnumerationType",
    "ConnectorKind",
    "Connector",
    "LinearTransformation",
    "MappingTransformation",
    "Transformation",
    "Connection",
    "Parameter",
    "ParameterSet",
    "MappingEntry",
    "ParameterMapping",
    "ParameterBinding",
    "Component",
    "System",
    "Element",
    "SystemStructure",
    "DefaultExperiment",
    "STEP_SIZE_ANNOTATION",
    "OSP_ANNOTATION",
]

#: Our annotation type on DefaultExperiment: ``<cc:FixedStep stepSize="..."/>``.
STEP_SIZE_ANNOTATION = "org.cargo-cosim.fixed-step"
#: Our annotation type on a ParameterSet (.ssv) or ParameterMapping (.ssm): ``<cc:Fmu guid="{...}"
#: [component="road"]/>``, the FMU the set or mapping was written for. SSP 1.0 has no attribute that ties a
#: parameter set to an FMU (SSV and SSM carry only name/version/id/description), so a tool that wants the check
#: says so in an annotation, as SSP intends for tool-specific data (SSP 1.0, "Annotations").
FMU_GUID_ANNOTATION = "org.cargo-cosim.fmu-guid"
#: libcosim's (and ecos's) annotation type: ``<osp:Algorithm><osp:FixedStepAlgorithm baseStepSize="..."/>``.
OSP_ANNOTATION = "com.opensimulationplatform"


@dataclass(frozen=True)
class BaseUnit:
    """SI base-unit exponents with ``value_SI = factor * value + offset`` (SSP 1.0 / FMI 2.0 ``BaseUnit``)."""

    kg: int = 0
    m: int = 0
    s: int = 0
    A: int = 0
    K: int = 0
    mol: int = 0
    cd: int = 0
    rad: int = 0
    factor: float = 1.0
    offset: float = 0.0

    @property
    def exponents(self) -> Tuple[int, ...]:
        return (self.kg, self.m, self.s, self.A, self.K, self.mol, self.cd, self.rad)


@dataclass(frozen=True)
class Unit:
    name: str
    base_unit: Optional[BaseUnit] = None


@dataclass(frozen=True)
class EnumerationType:
    """An SSD/SSV ``ssc:Enumeration``: item name -> integer value."""

    name: str
    items: Tuple[Tuple[str, int], ...]


class ConnectorKind(enum.Enum):
    """SSP ``kind`` of a connector; the last three are SSP 2.0's (5___ssd.adoc, Connector "kind"): a structural
    parameter (an FMI 3.0 ``causality="structuralParameter"`` variable, set in Configuration Mode), a constant
    (FMI ``variability="constant"``) and a local (FMI ``causality="local"``; connected, it acts as an output).
    ``unspecified`` (acausal connectors) is refused by the reader."""

    INPUT = "input"
    OUTPUT = "output"
    PARAMETER = "parameter"
    CALCULATED_PARAMETER = "calculatedParameter"
    INOUT = "inout"
    STRUCTURAL_PARAMETER = "structuralParameter"
    CONSTANT = "constant"
    LOCAL = "local"


@dataclass(frozen=True)
class Connector:
    """``type`` None = not given in the SSD (taken from the FMU); ``unit`` is the SSD's, None when absent;
    ``declared_type`` the SSP 2.0 type element when it is not an SSP 1.0 one ("Float64", "Int32", ...), which
    ``type`` then carries as the master exchanges it (Real, Integer)."""

    name: str
    kind: ConnectorKind
    type: Optional[VariableType] = None
    unit: Optional[str] = None
    enumeration: Optional[str] = None
    declared_type: Optional[str] = None
    #: SSP 2.0 ``ssc:Dimension size=...`` of an array connector, outermost first; () for a scalar
    dimensions: Tuple[int, ...] = ()
    #: the dimensions given by ``ssc:Dimension sizeConnector="m"`` instead of a size: (index into
    #: ``dimensions``, the connector's name). Their entry in ``dimensions`` is 0 as read; the loader puts in the
    #: size that the applied structural parameter or constant gives (:func:`cargo_cosim.ssp.structural.configure`)
    size_connectors: Tuple[Tuple[int, str], ...] = ()


@dataclass(frozen=True)
class LinearTransformation:
    """``target = factor * source + offset``, source already converted to the target unit (SSP 1.0)."""

    factor: float = 1.0
    offset: float = 0.0


@dataclass(frozen=True)
class MappingTransformation:
    """Boolean/Integer/Enumeration ``MapEntry`` table; enumeration entries are item names."""

    type: VariableType
    entries: Tuple[Tuple[ScalarValue, ScalarValue], ...]


Transformation = Union[LinearTransformation, MappingTransformation]


@dataclass(frozen=True)
class Connection:
    """``start_element``/``end_element`` None = a connector of the enclosing system itself."""

    start_element: Optional[str]
    start_connector: str
    end_element: Optional[str]
    end_connector: str
    suppress_unit_conversion: bool = False
    transformation: Optional[Transformation] = None

    def describe(self) -> str:
        start = f"{self.start_element}.{self.start_connector}" if self.start_element else self.start_connector
        end = f"{self.end_element}.{self.end_connector}" if self.end_element else self.end_connector
        return f"{start} -> {end}"


@dataclass(frozen=True)
class Parameter:
    """One ``ssv:Parameter``; ``value`` typed by ``type`` (Enumeration: the item name as str; Binary: bytes).

    ``declared_type`` the SSP 2.0 type element when it is not an SSP 1.0 one ("Float64", "UInt32", ...), as on
    :class:`Connector`, so that a written set names the type it was read with."""

    name: str
    type: VariableType
    value: ScalarValue
    unit: Optional[str] = None
    declared_type: Optional[str] = None
    #: SSP 2.0 array parameter: its ``ssc:Dimension`` sizes and every element's value in row-major order
    #: (``value`` is then the first); () for a scalar
    dimensions: Tuple[int, ...] = ()
    elements: Tuple[ScalarValue, ...] = ()


@dataclass(frozen=True)
class ParameterSet:
    name: str
    parameters: Tuple[Parameter, ...]
    units: Tuple[Unit, ...] = ()
    enumerations: Tuple[EnumerationType, ...] = ()
    source_file: Optional[Path] = None
    version: str = "1.0"
    description: Optional[str] = None
    #: (component name or None, GUID) from :data:`FMU_GUID_ANNOTATION`: the FMU(s) the set was written for
    fmu_guids: Tuple[Tuple[Optional[str], str], ...] = ()


@dataclass(frozen=True)
class MappingEntry:
    source: str
    target: str
    suppress_unit_conversion: bool = False
    transformation: Optional[Transformation] = None


@dataclass(frozen=True)
class ParameterMapping:
    entries: Tuple[MappingEntry, ...]
    source_file: Optional[Path] = None
    fmu_guids: Tuple[Tuple[Optional[str], str], ...] = ()  # as ParameterSet.fmu_guids


@dataclass(frozen=True)
class ParameterBinding:
    """A ``ParameterBinding``: ``source`` (URI as written) or inline ``values``; optional prefix and mapping."""

    source: Optional[str] = None
    values: Optional[ParameterSet] = None
    prefix: str = ""
    mapping: Optional[ParameterMapping] = None
    mapping_source: Optional[str] = None


@dataclass(frozen=True)
class Component:
    name: str
    source: str
    connectors: Tuple[Connector, ...] = ()
    bindings: Tuple[ParameterBinding, ...] = ()
    type: str = "application/x-fmu-sharedlibrary"
    implementation: str = "any"

    def connector(self, name: str) -> Optional[Connector]:
        return next((c for c in self.connectors if c.name == name), None)


@dataclass(frozen=True)
class System:
    name: str
    elements: Tuple["Element", ...] = ()
    connectors: Tuple[Connector, ...] = ()
    connections: Tuple[Connection, ...] = ()
    bindings: Tuple[ParameterBinding, ...] = ()
    description: Optional[str] = None

    def element(self, name: str) -> Optional["Element"]:
        return next((e for e in self.elements if e.name == name), None)

    def connector(self, name: str) -> Optional[Connector]:
        return next((c for c in self.connectors if c.name == name), None)


Element = Union[Component, System]


@dataclass(frozen=True)
class SystemStructure:
    """A parsed .ssd file. ``annotations`` keeps (type, step size) pairs that we understood."""

    name: str
    version: str
    system: System
    units: Tuple[Unit, ...] = ()
    enumerations: Tuple[EnumerationType, ...] = ()
    default_experiment: Optional[DefaultExperiment] = None
    source_file: Optional[Path] = None
    description: Optional[str] = None
    generation_tool: Optional[str] = field(default=None)

    def unit(self, name: str) -> Optional[Unit]:
        return next((u for u in self.units if u.name == name), None)
