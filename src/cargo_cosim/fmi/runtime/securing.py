"""The securing outputs and calculated parameters that both cargo FMUs (CargoSecuring, CargoSecuring6DOF) declare.

One table, so the 3-DOF and the 6-DOF cargo cannot drift apart in the interface they share (a variant SSD swaps
one for the other): the outputs z_cargo, v_cargo, F_platform, tension_1..6, length_1..6, tension_max,
utilization (= tension_max / S_p, Eq. 11), kinetic_energy (Eq. 27, the cargo's vertical term), slack and overload,
and the calculated parameters

    pretension        T0 = E A eps0                                           (Eq. 10)
    strength          S_p = S g / (k_p k_r)                                   (Eq. 11)
    required_tension  EN 12195-1 at the corner rope's angle gamma_1            (Eq. 12)
    k_ropes_vertical  K_zz of the six ropes at the nominal pose (elastic plus geometric)

What differs between the 3-DOF and the 6-DOF cargo -- the outputs' dependencies, a wider description where a
quantity means more (the 6-DOF's z_cargo is its centre of mass), whether the rope outputs are computed lazily as
one group -- each model passes in. Product code (the cargo securing system) that lives here because
``fmi/runtime`` and ``physics`` are what every FMU bundles; the cargo product package (``cargo/``) is not.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from ...physics.ropes import RopeParams, vertical_stiffness_N_per_m
from ...physics.securing_geometry import SecuringGeometry, rope_angles_to_platform_rad
from ...physics.securing_rating import SecuringRating
from .slave import CargoSlave

N_ROPES = 6
TENSIONS = tuple(f"tension_{i}" for i in range(1, N_ROPES + 1))
LENGTHS = tuple(f"length_{i}" for i in range(1, N_ROPES + 1))
ROPE_OUTPUTS = TENSIONS + LENGTHS + ("tension_max", "utilization", "slack", "overload")
"""The outputs that follow from the rope tensions and lengths alone (one lazy group in the 3-DOF FMU)."""

PRETENSION_INPUTS = ("A_rope", "E_rope", "pretension_strain")  # T0 = E A eps0 (Eq. 10)
STRENGTH_INPUTS = ("g", "k_p", "k_r", "nominal_load")  # S_p = S g / (k_p k_r) (Eq. 11)
REQUIRED_TENSION_INPUTS = ("m_cargo", "g", "mu", "f_mu", "c_x", "c_z")  # Eq. 12 besides the corner rope's angle

ERROR_NAMES = {"gamma_rad": "gamma_1 (from the geometry)"}
"""Physics names of derived quantities, as the FMU reports them (the angle of Eq. 12 comes from the geometry)."""

# name, unit (None: Boolean), description, nominal, min -- in registration (value-reference) order
_OUTPUTS: tuple[tuple[str, str | None, str, float | None, float | None], ...] = (
    ("z_cargo", "m", "Cargo displacement, positive up.", 1e-3, None),
    ("v_cargo", "m/s", "Cargo vertical velocity, positive up.", 1e-2, None),
    ("F_platform", "N", "Force of the securing system on the platform, positive up.", 1e3, None),
    *((name, "N", f"Tension of rope {i}.", 2e4, 0.0) for i, name in enumerate(TENSIONS, start=1)),
    *((name, "m", f"Length of rope {i}.", 1.0, 0.0) for i, name in enumerate(LENGTHS, start=1)),
    ("tension_max", "N", "Largest of the six rope tensions.", 2e4, 0.0),
    ("utilization", "1", "Largest rope tension divided by the rope strength.", None, 0.0),
    ("kinetic_energy", "J", "Kinetic energy of the cargo's vertical motion (Eq. 27).", None, 0.0),
    ("slack", None, "True while at least one rope carries no tension.", None, None),
    ("overload", None, "True while at least one rope tension exceeds the strength.", None, None),
)
OUTPUTS = tuple(row[0] for row in _OUTPUTS)
OUTPUT_UNITS: Mapping[str, str | None] = {row[0]: row[1] for row in _OUTPUTS}
"""Output name -> unit (None: Boolean), in registration order."""
CALCULATED_UNITS: Mapping[str, str] = {"pretension": "N", "strength": "N", "required_tension": "N",
                                       "k_ropes_vertical": "N/m"}
"""Calculated parameter name -> unit, in registration order."""


def register_outputs(slave: CargoSlave, *, depends_on: Mapping[str, Sequence[str]],
                     initial_depends_on: Mapping[str, Sequence[str]], describe: Mapping[str, str] = {},
                     rope_group: str = "") -> None:
    """Set (to 0 / False) and register the shared securing outputs of ``slave``.

    ``depends_on`` / ``initial_depends_on``: per output, the inputs (and, at the start time, parameters) it
    depends on (missing: none; ``initial_depends_on`` may hold the model's other outputs too); ``describe``:
    descriptions replaced by output name; ``rope_group``: the output group of :data:`ROPE_OUTPUTS` (computed
    together by ``update_outputs(group)``; "" = with the others).
    """
    unknown = (set(depends_on) | set(describe)) - set(OUTPUTS)
    if unknown:
        raise ValueError(f"not a securing output: {sorted(unknown)}")
    for name, unit, description, nominal, low in _OUTPUTS:
        text = describe.get(name, description)
        group = rope_group if name in ROPE_OUTPUTS else ""
        direct, initial = tuple(depends_on.get(name, ())), tuple(initial_depends_on.get(name, ()))
        if unit is None:
            setattr(slave, name, False)
            slave.boolean_output(name, text, depends_on=direct, initial_depends_on=initial, group=group)
        else:
            setattr(slave, name, 0.0)
            slave.real_output(name, unit, text, depends_on=direct, initial_depends_on=initial, nominal=nominal,
                              min=low, group=group)


def register_calculated_parameters(slave: CargoSlave, *, corner_span: Sequence[str]) -> None:
    """Set (to 0) and register pretension, strength, required_tension and k_ropes_vertical; ``corner_span``: the
    FMU parameters that span the corner rope (its angle gamma_1 and the nominal pose's rope lengths)."""
    span = tuple(corner_span)
    described = (
        ("pretension", "Rope pretension T0 = E A eps0 (Eq. 10).", PRETENSION_INPUTS),
        ("strength", "Rope strength S_p = S g / (k_p k_r) (Eq. 11).", STRENGTH_INPUTS),
        ("required_tension", "EN 12195-1 required lashing tension at the corner-rope angle (Eq. 12).",
         REQUIRED_TENSION_INPUTS + span),
        ("k_ropes_vertical", "Vertical stiffness of the six ropes at the nominal pose (elastic plus geometric).",
         PRETENSION_INPUTS + span),
    )
    for name, description, inputs in described:
        setattr(slave, name, 0.0)
        slave.real_calculated_parameter(name, CALCULATED_UNITS[name], description, initial_depends_on=inputs)


def set_calculated_parameters(slave: CargoSlave, geometry: SecuringGeometry, rope: RopeParams,
                              rating: SecuringRating, m_cargo_kg: float) -> None:
    """Compute the calculated parameters of :func:`register_calculated_parameters` (in ``setup()``)."""
    gamma_1 = float(rope_angles_to_platform_rad(geometry, geometry.nominal_transform)[0])
    setattr(slave, "pretension", rope.pretension_N)  # noqa: B010 - the registered attributes, by name
    setattr(slave, "strength", rating.strength_N)  # noqa: B010
    setattr(slave, "required_tension", rating.required_tension_N(m_cargo_kg, gamma_1))  # noqa: B010
    setattr(slave, "k_ropes_vertical", vertical_stiffness_N_per_m(geometry, rope))  # noqa: B010


__all__ = [
    "CALCULATED_UNITS",
    "ERROR_NAMES",
    "LENGTHS",
    "N_ROPES",
    "OUTPUTS",
    "OUTPUT_UNITS",
    "PRETENSION_INPUTS",
    "REQUIRED_TENSION_INPUTS",
    "ROPE_OUTPUTS",
    "STRENGTH_INPUTS",
    "TENSIONS",
    "register_calculated_parameters",
    "register_outputs",
    "set_calculated_parameters",
]
