"""FMU parameters from the physics dataclasses: register them, rebuild the dataclasses, name them in errors.

A physics parameter is declared once, on its dataclass field (:mod:`cargo_cosim.physics.declared`): FMU name,
unit, description, range; its default is the FMU's start value. A model class lists the dataclasses it exposes::

    class CargoSecuring(CargoSlave):
        parameters = declare.parameters(CargoVerticalParams, SecuringRating, exclude=("damping_Ns_per_m",))

        def __init__(self, **kwargs):
            super().__init__(**kwargs)
            self.register_parameters()          # attributes = the defaults, registered in field order
            ...

        def setup(self):
            params = self.rebuild(CargoVerticalParams, rope_strength_N=...)   # from the FMU's attributes

:func:`parameters` walks the fields of each dataclass in order, descending into fields whose type is itself a
dataclass (``geometry``, ``rope``): a field with a declaration becomes one FMU parameter, a field without one stays
at its default (or is passed to :func:`rebuild` by the model, derived from other parameters). The walk's order is
the order of registration, hence of the value references. :attr:`ParameterSet.error_names` maps each declared
physics field name to its FMU variable, so a :class:`~cargo_cosim.physics.errors.ParameterError` raised by the
physics names the variable the user set.

Runs inside the FMUs (bundled with ``fmi/runtime``): imports only the standard library and, relatively, the physics.
"""

from __future__ import annotations

import builtins
import dataclasses
import enum
import typing
from collections.abc import Callable, Collection, Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any, TypeVar

from ...physics.declared import declaration

T = TypeVar("T")
Number = float | int


@dataclass(frozen=True)
class DeclaredParameter:
    """One FMU parameter and the physics field it comes from.

    ``source`` is the dataclass given to :func:`parameters` and ``path`` the field names from it (``("geometry",
    "gap_x_m")``); ``type`` is "Real" or "Integer" (an ``int`` or ``IntEnum`` field; ``enum`` is the enum class);
    ``start`` the field's default (in ``source()``); ``min``/``max`` of an enum default to its smallest and
    largest value.
    """

    name: str
    source: type
    path: tuple[str, ...]
    type: str
    unit: str | None
    description: str
    start: Number
    min: Number | None
    max: Number | None
    nominal: float | None
    enum: builtins.type[enum.IntEnum] | None = None  # (the field "type" shadows the builtin here)

    @property
    def physics_name(self) -> str:
        """The field's own name (``k_securing_N_per_m``)."""
        return self.path[-1]

    def convert(self, value: object) -> object:
        """The FMU attribute's value as the physics field takes it (enum member, int; a Real passes unchanged)."""
        if self.enum is not None:
            return self.enum(int(typing.cast(int, value)))
        if self.type == "Integer":
            return int(typing.cast(int, value))
        return value


@dataclass(frozen=True)
class ParameterSet:
    """The FMU parameters of a model in registration order, and the physics -> FMU names for errors."""

    parameters: tuple[DeclaredParameter, ...]
    error_names: Mapping[str, str]

    def names(self) -> tuple[str, ...]:
        """FMU names in registration (value-reference) order."""
        return tuple(p.name for p in self.parameters)

    def of(self, source: type) -> tuple[DeclaredParameter, ...]:
        """The parameters that come from the dataclass ``source``."""
        return tuple(p for p in self.parameters if p.source is source)

    def rebuild(self, cls: type[T], value_of: Callable[[str], object], **given: object) -> T:
        """``cls`` with every declared field set from ``value_of(fmu name)``, converted to the field's type, the
        fields in ``given`` as given (derived by the model) and the others at their defaults."""
        declared = self.of(cls)
        if not declared:
            raise TypeError(f"{cls.__name__} is not a source of this parameter set")
        return typing.cast(T, _build(cls, (), declared, value_of, given))


NO_PARAMETERS = ParameterSet((), MappingProxyType({}))


def _field_types(cls: type) -> dict[str, Any]:
    return typing.get_type_hints(cls)


def _build(cls: type, prefix: tuple[str, ...], declared: tuple[DeclaredParameter, ...],
           value_of: Callable[[str], object], given: Mapping[str, object]) -> object:
    kwargs: dict[str, object] = {}
    types = _field_types(cls)
    for f in dataclasses.fields(cls):
        path = prefix + (f.name,)
        if not prefix and f.name in given:
            kwargs[f.name] = given[f.name]
            continue
        own = [p for p in declared if p.path == path]
        if own:
            kwargs[f.name] = own[0].convert(value_of(own[0].name))
            continue
        inner = tuple(p for p in declared if p.path[:len(path)] == path)
        if inner and dataclasses.is_dataclass(types[f.name]):
            kwargs[f.name] = _build(types[f.name], path, inner, value_of, {})
    unknown = set(given) - {f.name for f in dataclasses.fields(cls)}
    if not prefix and unknown:
        raise TypeError(f"{cls.__name__} has no field(s) {sorted(unknown)}")
    return cls(**kwargs)


def _kind(annotation: object) -> tuple[str, type[enum.IntEnum] | None]:
    if isinstance(annotation, type) and issubclass(annotation, enum.IntEnum):
        return "Integer", annotation
    if annotation is int:
        return "Integer", None
    if annotation is float:
        return "Real", None
    raise TypeError(f"an FMU parameter must be a float, int or IntEnum field, got {annotation!r}")


def _walk(cls: type, default: object, source: type, prefix: tuple[str, ...], insert: Mapping[str, type],
          exclude: Collection[str], describe: Mapping[str, str], out: list[DeclaredParameter]) -> None:
    types = _field_types(cls)
    for f in dataclasses.fields(cls):
        path = prefix + (f.name,)
        value = getattr(default, f.name)
        found = declaration(f.metadata)
        if found is not None and f.name not in exclude:
            kind, enum_cls = _kind(types[f.name])
            low, high = found.min, found.max
            if enum_cls is not None:
                low = min(int(m) for m in enum_cls) if low is None else low
                high = max(int(m) for m in enum_cls) if high is None else high
            start: Number = int(value) if kind == "Integer" else float(value)
            out.append(DeclaredParameter(
                name=found.name, source=source, path=path, type=kind, unit=found.unit,
                description=describe.get(found.name, found.description), start=start, min=low, max=high,
                nominal=found.nominal, enum=enum_cls))
        elif dataclasses.is_dataclass(types[f.name]) and f.name not in exclude:
            _walk(types[f.name], value, source, path, insert, exclude, describe, out)
        if f.name in insert:
            extra = insert[f.name]
            _walk(extra, extra(), extra, (), {}, exclude, describe, out)


def parameters(*sources: type, insert: Mapping[str, type] | None = None, exclude: Collection[str] = (),
               describe: Mapping[str, str] | None = None,
               error_names: Mapping[str, str] | None = None) -> ParameterSet:
    """The FMU parameters declared on ``sources`` (dataclasses with defaults), in field order.

    ``insert`` places a further dataclass's parameters right after a field (``{"rope": SecuringRating}``: after the
    rope's); ``exclude`` leaves out fields by physics name (a field the model does not use); ``describe`` replaces
    descriptions by FMU name, where a model gives a shared parameter a wider meaning; ``error_names`` adds
    physics names that are not fields (a value derived from several parameters, e.g. ``gamma_rad``).
    """
    found: list[DeclaredParameter] = []
    for source in sources:
        _walk(source, source(), source, (), dict(insert or {}), tuple(exclude), dict(describe or {}), found)
    seen: dict[str, DeclaredParameter] = {}
    for p in found:
        if p.name in seen:
            raise ValueError(f"FMU parameter {p.name!r} declared twice ({seen[p.name].path} and {p.path})")
        seen[p.name] = p
    unused = set(describe or {}) - set(seen)
    if unused:
        raise ValueError(f"describe names no declared parameter: {sorted(unused)}")
    names: dict[str, str] = {}
    for p in found:
        if names.get(p.physics_name, p.name) != p.name:
            raise ValueError(f"physics field {p.physics_name!r} maps to both {names[p.physics_name]!r} and {p.name!r}")
        names[p.physics_name] = p.name
    names.update(error_names or {})
    return ParameterSet(tuple(found), MappingProxyType(names))


__all__ = ["NO_PARAMETERS", "DeclaredParameter", "ParameterSet", "parameters"]
