"""The 6-DOF variants of the cargo-securing SSP system (issue 7), defined once here and written with the writer.

``python -m cargo_cosim.cargo.variants_6dof ssp`` regenerates ``ssp/class-E-60kmh-6dof.ssd``,
``ssp/braking-0p8g-6dof.ssd`` and ``ssp/cornering-0p5g-6dof.ssd`` and their native twins ``ssp/native-*-6dof.ssd``
(every component on its native C FMU, nothing else changed); a test checks that the committed files equal the
generated ones. Run one with ``run_ssp ssp/build/system.ssp --variant braking-0p8g-6dof``.

Components: ``road`` (RoadProfile), ``vehicle`` (VehicleSuspension, Table 3), ``manoeuvre`` (DrivingManoeuvre) and
``cargo`` = CargoSecuring6DOF in place of the 3-DOF CargoSecuring (same component name, same connectors where they
mean the same). Connections: those of SystemStructure.ssd (road -> vehicle; vehicle.z_platform/v_platform ->
cargo; cargo.F_platform -> vehicle.F_cargo, the two-way displacement-force coupling) plus
vehicle.a_platform -> cargo.a_platform and manoeuvre.a_longitudinal/a_lateral -> cargo. The coupling is explicit
(the vehicle steps first with the cargo's force of the previous step): stable at the 1 ms step because the deck
contact's cargo-platform frequency sqrt(k (1/m_cargo + 1/m_platform)) = 935 rad/s times h stays below ~1.2
(``cargo6dof_params``, contact stiffness 1.5e9 N/m).

Variants (values inline on each component, bare FMU variable names, as in SystemStructure.ssd):

- ``class-E-60kmh-6dof``: the paper's Sect. 4 case (Figs. 14-16): ISO 8608 class E road by the filtered white
  noise (profile 2, road_class 5, seed 745) at 60 km/h, constant speed; 0..10 s.
- ``braking-0p8g-6dof``: EN 12195-1 longitudinal case c_x = 0.8: braking at 0.8 g = 7.848 m/s^2 from 60 km/h to
  standstill, starting at t = 1 s with a 0.2 s build-up (standstill at t = 3.22 s); 0..4.5 s.
- ``cornering-0p5g-6dof``: EN 12195-1 lateral case c_y = 0.5: a left turn at 0.5 g = 4.905 m/s^2 (radius 56.6 m at
  60 km/h), ramped in over 1 s from t = 1 s, then steady; 0..4 s.

The two manoeuvre variants run on a flat road (the sine profile with amplitude 0): they isolate EN 12195-1's
horizontal load cases, which the standard combines with c_z = 1 (no vertical dynamics), and RoadProfile's speed is
a constant parameter, which would be wrong while braking. ``--set road.profile=2`` puts the class E road under the
cornering variant.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Dict, List, Sequence, Tuple

from ..ssp.flat import DefaultExperiment, ScalarValue, VariableType
from ..ssp.model import (
    BaseUnit,
    Component,
    Connection,
    Connector,
    ConnectorKind,
    Parameter,
    ParameterBinding,
    ParameterSet,
    System,
    SystemStructure,
    Unit,
)
from ..ssp.writer import ssd_to_xml
from .system import (
    PYTHON_VEHICLE_SOURCE,
    SPEED_M_PER_S,
    SSP2_DIR,
    UNITS as SYSTEM_UNITS,
    as_ssp2,
    on_fmi3,
    parameter_set,
)

__all__ = ["VARIANTS", "VARIANT_ALIASES", "UNITS", "NATIVE_PREFIX", "NATIVE_SOURCES_6DOF", "variant_structure",
           "generated_files", "write_variant_files"]

VARIANT_ALIASES = {"braking-0.8g-6dof": "braking-0p8g-6dof", "cornering-0.5g-6dof": "cornering-0p5g-6dof"}
"""Former variant names -> current ones (``--variant`` still takes them). The names have no dot besides the
``.ssd`` suffix: tools that open a variant by name (pyssp-standard and others) split at the first dot and took
``.8g-6dof`` for the suffix."""

R, I, B = VariableType.REAL, VariableType.INTEGER, VariableType.BOOLEAN  # noqa: E741 -- as the tables read
IN, OUT, CALC = ConnectorKind.INPUT, ConnectorKind.OUTPUT, ConnectorKind.CALCULATED_PARAMETER

UNITS: Tuple[Unit, ...] = SYSTEM_UNITS + (Unit("rad", BaseUnit(rad=1)), Unit("s", BaseUnit(s=1)))

G_EN12195_M_PER_S2 = 9.81
CARGO_SOURCE = "resources/CargoSecuring6DOF.fmu"
MANOEUVRE_SOURCE = "resources/DrivingManoeuvre.fmu"
STEP_SIZE_S = 1e-3
NATIVE_PREFIX = "native-"
"""``native-<variant>.ssd``: the native twin of each 6-DOF variant (issue 12): every component on its native C FMU
(FMI 2.0, ``models/<Model>``, no Python inside), nothing else changed."""
NATIVE_SOURCES_6DOF = {"road": "resources/RoadProfileC.fmu", "vehicle": "resources/VehicleSuspensionC.fmu",
                       "manoeuvre": "resources/DrivingManoeuvreC.fmu", "cargo": "resources/CargoSecuring6DOFC.fmu"}

Entry = Tuple[str, VariableType, ScalarValue, "str | None"]

_FLAT_ROAD: List[Entry] = [("profile", I, 0, None), ("amplitude", R, 0.0, "m"), ("speed", R, SPEED_M_PER_S, "m/s")]
_CARGO: List[Entry] = [("m_cargo", R, 3000.0, "kg"), ("mu", R, 0.3, "1")]  # Table 3 m3; the paper's mu f_mu

# name -> (description, road entries or the 3-DOF parameter set to take them from, manoeuvre entries, stop time)
VARIANTS: Dict[str, Tuple[str, object, List[Entry], float]] = {
    "class-E-60kmh-6dof": (
        "ISO 8608 class E road (filtered white noise, seed 745) at 60 km/h, constant speed, 6-DOF cargo "
        "(the paper's Sect. 4, Figs. 14-16)",
        "class-E-60kmh",
        [("manoeuvre", I, 0, None), ("initial_speed", R, SPEED_M_PER_S, "m/s")],
        10.0,
    ),
    "braking-0p8g-6dof": (
        "Braking at 0.8 g (EN 12195-1 c_x) from 60 km/h to standstill on a flat road, 6-DOF cargo",
        _FLAT_ROAD,
        [("manoeuvre", I, 1, None), ("initial_speed", R, SPEED_M_PER_S, "m/s"), ("manoeuvre_start", R, 1.0, "s"),
         ("deceleration", R, 0.8 * G_EN12195_M_PER_S2, "m/s2"), ("ramp_time", R, 0.2, "s")],
        4.5,
    ),
    "cornering-0p5g-6dof": (
        "Steady left turn at 0.5 g (EN 12195-1 c_y) at 60 km/h on a flat road, 6-DOF cargo",
        _FLAT_ROAD,
        [("manoeuvre", I, 2, None), ("initial_speed", R, SPEED_M_PER_S, "m/s"), ("manoeuvre_start", R, 1.0, "s"),
         ("lateral_acceleration", R, 0.5 * G_EN12195_M_PER_S2, "m/s2"), ("ramp_time", R, 1.0, "s")],
        4.0,
    ),
}


def _from_parameter_set(set_name: str, component: str) -> List[Entry]:
    prefix = component + "."
    return [(p.name[len(prefix):], p.type, p.value, p.unit) for p in parameter_set(set_name).parameters
            if p.name.startswith(prefix)]


def _binding(set_name: str, description: str, entries: Sequence[Entry]) -> Tuple[ParameterBinding, ...]:
    used = {e[3] for e in entries}
    units = tuple(u for u in UNITS if u.name in used)
    params = tuple(Parameter(name, vtype, value, unit) for name, vtype, value, unit in entries)
    return (ParameterBinding(values=ParameterSet(set_name, params, units=units, description=description)),)


def _c(name: str, kind: ConnectorKind, vtype: VariableType, unit: "str | None" = None) -> Connector:
    return Connector(name, kind, vtype, unit if vtype is R else None)


def cargo_connectors() -> Tuple[Connector, ...]:
    """The CargoSecuring6DOF connectors: the 3-DOF component's, then the 6-DOF inputs, outputs and onsets."""
    out = [_c("z_platform", IN, R, "m"), _c("v_platform", IN, R, "m/s"), _c("a_platform", IN, R, "m/s2"),
           _c("a_longitudinal", IN, R, "m/s2"), _c("a_lateral", IN, R, "m/s2"),
           _c("z_cargo", OUT, R, "m"), _c("v_cargo", OUT, R, "m/s"), _c("F_platform", OUT, R, "N")]
    out += [_c(f"tension_{i}", OUT, R, "N") for i in range(1, 7)]
    out += [_c(f"length_{i}", OUT, R, "m") for i in range(1, 7)]
    out += [_c("tension_max", OUT, R, "N"), _c("utilization", OUT, R, "1"), _c("kinetic_energy", OUT, R, "J"),
            _c("slack", OUT, B), _c("overload", OUT, B)]
    out += [_c(name, OUT, R, "m") for name in ("x", "y", "z")]
    out += [_c(name, OUT, R, "rad") for name in ("roll", "pitch", "yaw")]
    out += [_c(f"normal_force_{i}", OUT, R, "N") for i in range(1, 5)] + [_c("normal_force_total", OUT, R, "N")]
    out += [_c(f"lift_{i}", OUT, R, "m") for i in range(1, 5)] + [_c("lift_max", OUT, R, "m")]
    out += [_c("sliding_distance", OUT, R, "m"), _c("slip_path", OUT, R, "m"), _c("F_platform_x", OUT, R, "N"),
            _c("F_platform_y", OUT, R, "N"), _c("sliding", OUT, B), _c("tipping", OUT, B), _c("lift_off", OUT, B)]
    out += [_c(name, CALC, R, unit) for name, unit in (
        ("pretension", "N"), ("strength", "N"), ("required_tension", "N"), ("k_ropes_vertical", "N/m"),
        ("a_sliding_longitudinal", "m/s2"), ("a_sliding_lateral", "m/s2"), ("a_tipping_lateral", "m/s2"))]
    return tuple(out)


def variant_structure(name: str, native: bool = False) -> SystemStructure:
    """The SystemStructure of the 6-DOF variant ``name`` (a key of :data:`VARIANTS`); ``native``: its native twin
    (the component sources of :data:`NATIVE_SOURCES_6DOF`, everything else the same)."""
    if name not in VARIANTS:
        raise KeyError(f"unknown 6-DOF variant {name!r} (known: {sorted(VARIANTS)})")
    description, road_values, manoeuvre_values, stop_time_s = VARIANTS[name]
    road_entries = _from_parameter_set(road_values, "road") if isinstance(road_values, str) else road_values
    sources = dict(NATIVE_SOURCES_6DOF) if native else {
        "road": "resources/RoadProfile.fmu", "vehicle": PYTHON_VEHICLE_SOURCE, "manoeuvre": MANOEUVRE_SOURCE,
        "cargo": CARGO_SOURCE}
    road = Component("road", sources["road"],
                     (_c("z", OUT, R, "m"), _c("dz", OUT, R, "m/s"), _c("distance", OUT, R, "m")),
                     _binding(name, description, road_entries))
    vehicle = Component("vehicle", sources["vehicle"], (
        _c("z_road", IN, R, "m"), _c("dz_road", IN, R, "m/s"), _c("F_cargo", IN, R, "N"),
        _c("z_tire", OUT, R, "m"), _c("z_platform", OUT, R, "m"), _c("v_platform", OUT, R, "m/s"),
        _c("a_platform", OUT, R, "m/s2")), _binding(name, description, _from_parameter_set("paper-sine", "vehicle")))
    manoeuvre = Component("manoeuvre", sources["manoeuvre"], (
        _c("a_longitudinal", OUT, R, "m/s2"), _c("a_lateral", OUT, R, "m/s2"), _c("speed", OUT, R, "m/s"),
        _c("distance", OUT, R, "m"), _c("lateral_offset", OUT, R, "m")),
        _binding(name, description, manoeuvre_values))
    cargo = Component("cargo", sources["cargo"], cargo_connectors(), _binding(name, description, _CARGO))
    connections = (
        Connection("road", "z", "vehicle", "z_road"), Connection("road", "dz", "vehicle", "dz_road"),
        Connection("vehicle", "z_platform", "cargo", "z_platform"),
        Connection("vehicle", "v_platform", "cargo", "v_platform"),
        Connection("vehicle", "a_platform", "cargo", "a_platform"),
        Connection("manoeuvre", "a_longitudinal", "cargo", "a_longitudinal"),
        Connection("manoeuvre", "a_lateral", "cargo", "a_lateral"),
        Connection("cargo", "F_platform", "vehicle", "F_cargo"),
    )
    text = f"{description}: road, quarter vehicle, driving manoeuvre and 6-DOF cargo on six ropes and the deck"
    system = System("truck", (road, vehicle, manoeuvre, cargo), connections=connections, description=text)
    return SystemStructure(f"cargo-securing-{name}", "1.0", system, units=UNITS,
                           default_experiment=DefaultExperiment(0.0, stop_time_s, STEP_SIZE_S), description=text,
                           generation_tool="cargo-cosim")


def generated_files() -> Dict[str, bytes]:
    """``{file name in ssp/: content}`` of every 6-DOF variant and of its native twin, and both in the SSP 2.0
    system ``ssp/ssp2/`` (issue 13: the variant on the FMI 3.0 C FMUs, its native twin on the FMI 2.0 ones)."""
    files = {f"{name}.ssd": ssd_to_xml(variant_structure(name)) for name in VARIANTS}
    files.update({f"{NATIVE_PREFIX}{name}.ssd": ssd_to_xml(variant_structure(name, native=True)) for name in VARIANTS})
    for name in VARIANTS:
        files[f"{SSP2_DIR}/{name}.ssd"] = ssd_to_xml(as_ssp2(on_fmi3(variant_structure(name, native=True))))
        files[f"{SSP2_DIR}/{NATIVE_PREFIX}{name}.ssd"] = ssd_to_xml(as_ssp2(variant_structure(name, native=True)))
    return files


def write_variant_files(out_dir: Path) -> List[Path]:
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    for rel, data in generated_files().items():
        path = out_dir / rel
        path.write_bytes(data)
        written.append(path)
    return written


if __name__ == "__main__":  # pragma: no cover
    for p in write_variant_files(Path(sys.argv[1] if len(sys.argv) > 1 else "ssp")):
        print(p)
