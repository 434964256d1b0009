"""SSP 1.0 files as plain, frozen data: what an .ssd, .ssv, .ssm or .ssb says, before it is resolved.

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
    "DictionaryEntry",
    "SignalDictionary",
    "DictionaryDefinition",
    "SignalDictionaryReference",
    "SIGNAL_DICTIONARY_TYPE",
    "System",
    "Element",
    "SystemStructure",
    "DefaultExperiment",
    "STEP_SIZE_ANNOTATION",
    "OSP_ANNOTATION",
    "VALUE_ELEMENT_TYPES",
]

#: Our annotation type on DefaultExperiment: ``<cc:FixedStep stepSize="..."/>``.
STEP_SIZE_ANNOTATION = "org.cargo-cosim.fixed-step"
#: Our annotation type on a ParameterSet (.ssv) or ParameterMapping (.ssm): ``<cc:Fmu guid="{...}"
#: [component="road"]/>``, the FMU the set or mapping was written for. SSP 1.0 has no attribute that ties a
#: parameter set to an FMU (SSV and SSM carry only name/version/id/description), so a tool that wants the check
#: says so in an annotation, as SSP intends for tool-specific data (SSP 1.0, "Annotations").
FMU_GUID_ANNOTATION = "org.cargo-cosim.fmu-guid"
#: SSV parameter types whose values may be ``ssv:Value`` children instead of the ``value`` attribute, as an array
#: of more than one element must give them (SSP 2.0, 6___ssv.adoc); the others list every value in ``value``.
VALUE_ELEMENT_TYPES = frozenset(("String", "Enumeration", "Binary"))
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
    """``start_element``/``end_element`` None = a connector of the enclosing system itself.

    ``start_indices``/``end_indices``: SSP 2.0 ``startIndices``/``endIndices``, the one element of an array
    connector that the connection is restricted to, one 1-based index per dimension (as FMI 3.0 and the
    attributes' introduction in the standard, modelica/ssp-standard#8, write ``A(1,1)`` as ``"1 1"``); () = the
    whole connector."""

    start_element: Optional[str]
    start_connector: str
    end_element: Optional[str]
    end_connector: str
    suppress_unit_conversion: bool = False
    transformation: Optional[Transformation] = None
    start_indices: Tuple[int, ...] = ()
    end_indices: Tuple[int, ...] = ()

    def describe(self) -> str:
        """``a.x -> b.y``, an element as FMI names it: ``a.v[2] -> b.m[1,3]``."""
        start = f"{self.start_element}.{self.start_connector}" if self.start_element else self.start_connector
        end = f"{self.end_element}.{self.end_connector}" if self.end_element else self.end_connector
        return f"{start}{_subscript(self.start_indices)} -> {end}{_subscript(self.end_indices)}"


def _subscript(indices: Tuple[int, ...]) -> str:
    return f"[{','.join(map(str, indices))}]" if indices else ""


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


#: The MIME type of an SSP signal dictionary (the only one defined: SSP 1.0 / 2.0, "SignalDictionaries").
SIGNAL_DICTIONARY_TYPE = "application/x-ssp-signal-dictionary"


@dataclass(frozen=True)
class DictionaryEntry:
    """One ``ssb:DictionaryEntry``: a signal of a dictionary, typed as a :class:`Connector` is (``declared_type``
    the SSP 2.0 type element when it is not an SSP 1.0 one; ``dimensions`` the SSP 2.0 ``ssc:Dimension`` sizes)."""

    name: str
    type: VariableType
    unit: Optional[str] = None
    enumeration: Optional[str] = None
    declared_type: Optional[str] = None
    dimensions: Tuple[int, ...] = ()


@dataclass(frozen=True)
class SignalDictionary:
    """An ``ssb:SignalDictionary``: an .ssb file (``source_file``) or the inline content of an SSD's
    ``ssd:SignalDictionary``. Its units and enumerations are the ones its entries use (SSP, "SSB")."""

    entries: Tuple[DictionaryEntry, ...]
    units: Tuple[Unit, ...] = ()
    enumerations: Tuple[EnumerationType, ...] = ()
    version: str = "1.0"
    source_file: Optional[Path] = None

    def entry(self, name: str) -> Optional[DictionaryEntry]:
        return next((e for e in self.entries if e.name == name), None)


@dataclass(frozen=True)
class DictionaryDefinition:
    """An ``ssd:SignalDictionary`` of a system's ``SignalDictionaries``: ``source`` (the .ssb URI as written,
    relative to the SSD) or the ``inline`` dictionary."""

    name: str
    source: Optional[str] = None
    inline: Optional[SignalDictionary] = None
    type: str = SIGNAL_DICTIONARY_TYPE


@dataclass(frozen=True)
class SignalDictionaryReference:
    """An ``ssd:SignalDictionaryReference`` element: each connector names an entry of the dictionary
    ``dictionary``, looked up in the enclosing system, then in the systems above it (SSP, "SignalDictionaryReference").
    ``bindings`` is always () (a reference has no parameters; kept so that every element has one)."""

    name: str
    dictionary: str
    connectors: Tuple[Connector, ...] = ()
    bindings: Tuple[ParameterBinding, ...] = ()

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
    #: the system's ``SignalDictionaries`` (SSP 1.0 / 2.0), in document order
    signal_dictionaries: Tuple[DictionaryDefinition, ...] = ()

    def element(self, name: str) -> Optional["Element"]:
        return next((e for e in self.elements if e.name == name), None)

    def connector(self, name: str) -> Optional[Connector]:
        return next((c for c in self.connectors if c.name == name), None)

    def signal_dictionary(self, name: str) -> Optional[DictionaryDefinition]:
        return next((d for d in self.signal_dictionaries if d.name == name), None)


Element = Union[Component, System, SignalDictionaryReference]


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
