"""FMU parameters from the physics declarations (``fmi.runtime.declare``): order, starts, ranges, rebuild, errors."""

from __future__ import annotations

import enum
from dataclasses import dataclass, field
from typing import Any, Dict

import pytest

from cargo_cosim.fmi.runtime import declare, securing
from cargo_cosim.physics.cargo6dof_params import Cargo6DofParams, PlatformVertical
from cargo_cosim.physics.cargo_vertical import CargoVerticalParams, StiffnessModel
from cargo_cosim.physics.declared import fmu
from cargo_cosim.physics.ropes import RopeParams
from cargo_cosim.physics.securing_geometry import default_geometry
from cargo_cosim.physics.securing_rating import SecuringRating


class Mode(enum.IntEnum):
    A = 3
    B = 7


@dataclass(frozen=True)
class Inner:
    length_m: float = field(default=2.0, metadata=fmu("length", "m", "A length of the toy.", min=0.0, max=9.0))
    hidden_m: float = 5.0  # not declared: stays at its default


@dataclass(frozen=True)
class Outer:
    mass_kg: float = field(default=1.5, metadata=fmu("mass", "kg", "The toy's mass.", min=1e-3, max=1e3,
                                                     nominal=2.0))
    inner: Inner = field(default_factory=Inner)
    mode: Mode = field(default=Mode.B, metadata=fmu("mode", None, "The toy's mode, 3 or 7."))
    count: int = field(default=4, metadata=fmu("count", None, "How many of the toy.", min=1, max=9))
    derived_N: float = 0.0


@dataclass(frozen=True)
class Extra:
    gain: float = field(default=0.5, metadata=fmu("gain", "1", "A gain of the toy.", min=0.0, max=1.0))


def test_fields_in_order_with_starts_types_and_ranges() -> None:
    ps = declare.parameters(Outer)
    assert ps.names() == ("mass", "length", "mode", "count")
    mass, length, mode, count = ps.parameters
    assert (mass.type, mass.unit, mass.start, mass.min, mass.max, mass.nominal) == ("Real", "kg", 1.5, 1e-3, 1e3, 2.0)
    assert length.path == ("inner", "length_m") and length.start == 2.0
    # an IntEnum is an Integer whose range is its values' unless declared
    assert (mode.type, mode.start, mode.min, mode.max, mode.enum) == ("Integer", 7, 3, 7, Mode)
    assert (count.type, count.start, count.min, count.max) == ("Integer", 4, 1, 9)
    assert dict(ps.error_names) == {"mass_kg": "mass", "length_m": "length", "mode": "mode", "count": "count"}


def test_insert_exclude_describe_and_extra_error_names() -> None:
    ps = declare.parameters(Outer, insert={"inner": Extra}, exclude=("count",), describe={"gain": "Wider gain."},
                            error_names={"theta_rad": "theta (derived)"})
    assert ps.names() == ("mass", "length", "gain", "mode")
    assert ps.parameters[2].description == "Wider gain." and ps.parameters[2].source is Extra
    assert ps.error_names["theta_rad"] == "theta (derived)"


@pytest.mark.parametrize("kwargs, message", [
    ({"describe": {"nothing": "No such parameter."}}, "describe names no declared parameter"),
    ({"insert": {"inner": Outer}}, "declared twice"),
], ids=["unknown-describe", "duplicate-name"])
def test_inconsistent_declarations_are_refused(kwargs: Dict[str, Any], message: str) -> None:
    with pytest.raises(ValueError, match=message):
        declare.parameters(Outer, **kwargs)


def test_rebuild_converts_and_keeps_undeclared_defaults() -> None:
    ps = declare.parameters(Outer, insert={"inner": Extra})
    values: Dict[str, object] = {"mass": 3.25, "length": 4.5, "mode": 3, "count": 2.0, "gain": 0.25}
    outer = ps.rebuild(Outer, values.__getitem__, derived_N=12.0)
    assert outer == Outer(mass_kg=3.25, inner=Inner(length_m=4.5, hidden_m=5.0), mode=Mode.A, count=2, derived_N=12.0)
    assert outer.mode is Mode.A and type(outer.count) is int
    assert ps.rebuild(Extra, values.__getitem__) == Extra(gain=0.25)
    with pytest.raises(TypeError, match="no field"):
        ps.rebuild(Outer, values.__getitem__, not_a_field=1.0)
    with pytest.raises(TypeError, match="not a source"):
        ps.rebuild(Inner, values.__getitem__)


def test_cargo_declarations_rebuild_the_physics_defaults() -> None:
    # the 3-DOF and 6-DOF FMUs' parameter sets, rebuilt from their own start values, give the physics defaults
    # (3-DOF) and the 6-DOF defaults with the rating's g = 9.8 and mu (the FMUs' documented choice)
    vertical = declare.parameters(CargoVerticalParams, SecuringRating, exclude=("damping_Ns_per_m",),
                                  error_names=securing.ERROR_NAMES)
    starts = {p.name: p.start for p in vertical.parameters}
    assert vertical.names()[:5] == ("m_cargo", "stiffness_model", "platform_motion", "k_securing", "c_securing")
    assert "c_rope" not in starts and vertical.error_names["gamma_rad"] == "gamma_1 (from the geometry)"
    rating = vertical.rebuild(SecuringRating, starts.__getitem__)
    assert rating == SecuringRating() and rating.strength_N == pytest.approx(24.5e3, rel=1e-12)  # Eq. 11
    params = vertical.rebuild(CargoVerticalParams, starts.__getitem__, rope_strength_N=rating.strength_N)
    assert params == CargoVerticalParams()
    assert params.stiffness_model is StiffnessModel.EQUIVALENT and params.rope == RopeParams()

    six = declare.parameters(Cargo6DofParams, insert={"rope": SecuringRating})
    names = six.names()
    assert names.index("c_rope") + 1 == names.index("nominal_load")  # the rating right after the rope
    starts = {p.name: p.start for p in six.parameters}
    rating = six.rebuild(SecuringRating, starts.__getitem__)
    six_dof = six.rebuild(Cargo6DofParams, starts.__getitem__, g_m_per_s2=rating.g_m_per_s2,
                          friction_coefficient=rating.friction_coefficient, rope_strength_N=rating.strength_N)
    assert six_dof == Cargo6DofParams(g_m_per_s2=9.8)
    assert six_dof.geometry == default_geometry() and six_dof.platform_vertical is PlatformVertical.ACCELERATION
    assert six.error_names["g_m_per_s2"] == "g" and six.error_names["friction_coefficient"] == "mu"
