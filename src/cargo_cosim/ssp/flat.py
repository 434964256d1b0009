"""The flattened system: what the master needs from an SSP system, and nothing else.

The SSP reader (this package) resolves an .ssp/.ssd (variant, parameter sets, SSP 1.0 binding precedence, nested
systems, system-level connectors, unit conversion, transformations, ``--set`` overrides) into one
:class:`FlatSystem`. The master (``cargo_cosim.master``) takes a ``FlatSystem`` and runs it; it never reads XML.
All objects are frozen: no runtime state lives on them.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping, Optional, Tuple

from ..variables import ScalarValue, VariableType  # the shared variable model (re-exported here)

__all__ = ["DefaultExperiment", "FlatComponent", "FlatConnection", "FlatSystem", "ScalarValue", "VariableRef",
           "VariableType"]


@dataclass(frozen=True)
class VariableRef:
    """One variable of one component: ``component`` is the dotted instance path (``sub.road`` when nested)."""

    component: str
    variable: str

    def __str__(self) -> str:
        return f"{self.component}.{self.variable}"


@dataclass(frozen=True)
class FlatComponent:
    """One FMU instance.

    ``start_values`` holds every value to set before initialization (FMU variable name -> value), already resolved
    by SSP 1.0 precedence and overrides, typed as the FMU declares the variable.
    """

    name: str
    fmu_path: Path
    start_values: Mapping[str, ScalarValue] = field(default_factory=dict)


@dataclass(frozen=True)
class FlatConnection:
    """``target = factor * source + offset`` for Real; ``mapping`` maps source to target for Integer/Boolean/Enum.

    A source value that is not a key of ``mapping`` passes unchanged (``mapping.get(v, v)``).

    ``factor``/``offset`` combine the unit conversion across the connection (unless suppressUnitConversion) and an
    SSP LinearTransformation. ``mapping`` is None when the value passes unchanged.
    """

    source: VariableRef
    target: VariableRef
    type: VariableType = VariableType.REAL
    factor: float = 1.0
    offset: float = 0.0
    mapping: Optional[Mapping[ScalarValue, ScalarValue]] = None


@dataclass(frozen=True)
class DefaultExperiment:
    """Experiment defaults from the SSD (``DefaultExperiment`` and the step-size annotation); None where absent."""

    start_time: Optional[float] = None
    stop_time: Optional[float] = None
    step_size: Optional[float] = None


@dataclass(frozen=True)
class FlatSystem:
    """A resolved system: components, connections between them, experiment defaults and where it came from."""

    name: str
    components: Tuple[FlatComponent, ...]
    connections: Tuple[FlatConnection, ...]
    default_experiment: DefaultExperiment = DefaultExperiment()
    source_file: Optional[Path] = None
    #: Notes from resolving, e.g. parameter names that matched nothing and were ignored (SSP 1.0 allows that).
    warnings: Tuple[str, ...] = ()

    def component(self, name: str) -> FlatComponent:
        for comp in self.components:
            if comp.name == name:
                return comp
        raise KeyError(name)
