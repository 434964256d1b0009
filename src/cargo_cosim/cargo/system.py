"""The cargo-securing SSP system (``ssp/`` in the repository), defined once here and written with the writer.

``python -m cargo_cosim.cargo.system ssp`` regenerates ``ssp/SystemStructure.ssd``, ``ssp/literal-eq13.ssd``,
``ssp/c-vehicle.ssd`` (the same system with the C VehicleSuspension FMU), ``ssp/native.ssd``,
``ssp/resources/*.ssv`` and the SSP 2.0 system in ``ssp/ssp2/`` (below); a test checks that the committed files
equal the generated ones.

Components and connections (DESIGN.md, displacement-force coupling):
road.z -> vehicle.z_road, road.dz -> vehicle.dz_road, vehicle.z_platform -> cargo.z_platform,
vehicle.v_platform -> cargo.v_platform, cargo.F_platform -> vehicle.F_cargo.

Default binding: the paper's Table 3 case with the Eq. 15 sine road, ``paper-sine`` (Zhang et al. 2023, Sect. 3:
B0 = 0.5 mm at 0.33 Hz; at v = 16.6667 m/s (60 km/h) the wavelength is v / f = 50.505 m). It is written inline
on each component with bare FMU variable names, which is the form libcosim and ecos apply (they read
component-level bindings only and ignore ``prefix``), and it equals ``resources/paper-sine.ssv`` (hierarchical
names, for ``--parameter-set``). It is the default because it is deterministic and has a closed-form steady state
to check every host against (|z3| = 0.749 mm with the consistent coupling, DESIGN.md).

Parameter sets: ``paper-sine``; ``class-E-60kmh`` (Sect. 4: ISO 8608 class E = road_class 5, the paper's filtered
white-noise generator = profile 2, 60 km/h, seed 745, roughness 0 = the class's geometric mean Gd(n0));
``ropes-class-E-60kmh`` (the same with cargo.stiffness_model = 1: stiffness from the rope geometry and EA);
``harmonic-class-E-60kmh`` (the class E road by harmonic superposition = profile 1: 200 harmonics over ISO 8608's
band 0.011..2.83 cycles/m, seed 745, 20 m fade-in). The filtered white noise keeps its n^-2 spectrum up to its
1 ms grid (30 cycles/m at 60 km/h, beyond the standard's band), which a coarse communication step aliases; the
harmonic road is band-limited to 47 Hz at 60 km/h, below the 50 Hz Nyquist frequency of a 10 ms step.
None of them sets vehicle.k_ground/c_ground, so they combine with the ``literal-eq13`` variant, which drops
cargo.F_platform -> vehicle.F_cargo and grounds the platform through k_ground = k3 = 8e4 N/m,
c_ground = c3 = 1.2e3 N.s/m (the paper's literal Eq. 13 row 2).

Experiment: 0..60 s (the least damped mode, the cargo on k3/c3: omega = sqrt(k3/m3) = 5.16 rad/s,
zeta = c3 / (2 sqrt(k3 m3)) = 0.039, decays with tau = 1/(zeta omega) = 5.0 s, so 1 % after 23 s), step 1 ms.
"""

from __future__ import annotations

import sys
from dataclasses import replace
from pathlib import Path
from typing import Dict, List, Tuple

from ..ssp.flat import DefaultExperiment, VariableType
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
from ..ssp.reader import read_ssd
from ..ssp.writer import pack_system, ssd_to_xml, ssv_to_xml

__all__ = ["UNITS", "PARAMETER_SETS", "as_ssp2", "on_fmi3", "system_structure", "system_structure_ssp2",
           "write_system_files"]

R, I, B = VariableType.REAL, VariableType.INTEGER, VariableType.BOOLEAN  # noqa: E741 -- as the tables read
IN, OUT, CALC = ConnectorKind.INPUT, ConnectorKind.OUTPUT, ConnectorKind.CALCULATED_PARAMETER

UNITS: Tuple[Unit, ...] = (
    Unit("m", BaseUnit(m=1)),
    Unit("m/s", BaseUnit(m=1, s=-1)),
    Unit("m/s2", BaseUnit(m=1, s=-2)),
    Unit("N", BaseUnit(kg=1, m=1, s=-2)),
    Unit("N/m", BaseUnit(kg=1, s=-2)),
    Unit("N.s/m", BaseUnit(kg=1, s=-1)),
    Unit("kg", BaseUnit(kg=1)),
    Unit("J", BaseUnit(kg=1, m=2, s=-2)),
    Unit("1", BaseUnit()),
    Unit("1/m", BaseUnit(m=-1)),
)

SPEED_M_PER_S = 16.6667  # 60 km/h
SINE_FREQUENCY_HZ = 0.33  # paper Sect. 3
_TABLE3 = {
    "vehicle": [("m_tire", R, 30.0, "kg"), ("k_tire", R, 400e3, "N/m"), ("c_tire", R, 0.0, "N.s/m"),
                ("m_platform", R, 4000.0, "kg"), ("k_suspension", R, 265e3, "N/m"),
                ("c_suspension", R, 4.2e3, "N.s/m")],
    "cargo": [("m_cargo", R, 3000.0, "kg"), ("stiffness_model", I, 0, None), ("k_securing", R, 8e4, "N/m"),
              ("c_securing", R, 1.2e3, "N.s/m")],
}
_SINE_ROAD = [("profile", I, 0, None), ("amplitude", R, 0.5e-3, "m"), ("speed", R, SPEED_M_PER_S, "m/s"),
              ("wavelength", R, SPEED_M_PER_S / SINE_FREQUENCY_HZ, "m")]
_CLASS_E_ROAD = [("profile", I, 2, None), ("road_class", I, 5, None), ("roughness", R, 0.0, None),
                 ("speed", R, SPEED_M_PER_S, "m/s"), ("seed", I, 745, None)]
_CLASS_E_HARMONIC_ROAD = [("profile", I, 1, None)] + _CLASS_E_ROAD[1:] + [
    ("n_min", R, 0.011, "1/m"), ("n_max", R, 2.83, "1/m"), ("harmonics", I, 200, None), ("fade_in", R, 20.0, "m")]


def _params(per_component: Dict[str, list], prefixed: bool) -> Tuple[Parameter, ...]:
    out: List[Parameter] = []
    for comp, entries in per_component.items():
        for name, vtype, value, unit in entries:
            out.append(Parameter(f"{comp}.{name}" if prefixed else name, vtype, value, unit))
    return tuple(out)


def _set_values(name: str) -> Dict[str, list]:
    if name == "paper-sine":
        return {"road": _SINE_ROAD, **_TABLE3}
    cargo = [e for e in _TABLE3["cargo"] if e[0] != "stiffness_model"]
    model = 1 if name == "ropes-class-E-60kmh" else 0
    road = _CLASS_E_HARMONIC_ROAD if name == "harmonic-class-E-60kmh" else _CLASS_E_ROAD
    return {"road": road, "vehicle": _TABLE3["vehicle"],
            "cargo": cargo + [("stiffness_model", I, model, None)]}


_DESCRIPTIONS = {
    "paper-sine": "Zhang et al. 2023 Table 3 with the Eq. 15 sine road, 0.5 mm at 0.33 Hz, 60 km/h",
    "class-E-60kmh": "ISO 8608 class E road (filtered white noise, seed 745) at 60 km/h, Table 3 securing k3/c3",
    "ropes-class-E-60kmh": "ISO 8608 class E road at 60 km/h, securing stiffness from the rope geometry and EA",
    "harmonic-class-E-60kmh": "ISO 8608 class E road by harmonic superposition over 0.011..2.83 cycles/m "
                              "(seed 745) at 60 km/h, Table 3 securing k3/c3",
}
PARAMETER_SETS = tuple(_DESCRIPTIONS)


def parameter_set(name: str) -> ParameterSet:
    used = {unit for entries in _set_values(name).values() for _, _, _, unit in entries if unit}
    units = tuple(u for u in UNITS if u.name in used | {"m", "m/s", "kg", "N/m", "N.s/m"})
    return ParameterSet(name, _params(_set_values(name), True), units=units, description=_DESCRIPTIONS[name])


def _inline(component: str, extra: list = ()) -> Tuple[ParameterBinding, ...]:
    entries = _set_values("paper-sine")[component] + list(extra)
    units = tuple(u for u in UNITS if u.name in {e[3] for e in entries})
    pset = ParameterSet("paper-sine", _params({component: entries}, False), units=units,
                        description=_DESCRIPTIONS["paper-sine"])
    return (ParameterBinding(values=pset),)


def _c(name, kind, vtype, unit=None) -> Connector:
    return Connector(name, kind, vtype, unit if vtype is R else None)


PYTHON_VEHICLE_SOURCE = "resources/VehicleSuspension.fmu"
# The independent C implementation of the same contract (models/VehicleSuspension): the ``c-vehicle`` variant
# differs from SystemStructure.ssd only in this component source (issue 6: swapping a model through SSP).
C_VEHICLE_SOURCE = "resources/VehicleSuspensionC.fmu"


# The native C FMUs (FMI 2.0, models/<Model>, no Python inside) of the same contracts: the ``native`` variant is
# SystemStructure.ssd with every component source pointing at them, nothing else changed (issue 12).
NATIVE_SOURCES = {"road": "resources/RoadProfileC.fmu", "vehicle": "resources/VehicleSuspensionC.fmu",
                  "cargo": "resources/CargoSecuringC.fmu"}


def system_structure(literal_eq13: bool = False, vehicle_source: str = PYTHON_VEHICLE_SOURCE,
                     road_source: str = "resources/RoadProfile.fmu",
                     cargo_source: str = "resources/CargoSecuring.fmu") -> SystemStructure:
    road = Component("road", road_source,
                     (_c("z", OUT, R, "m"), _c("dz", OUT, R, "m/s"), _c("distance", OUT, R, "m")), _inline("road"))
    ground = [("k_ground", R, 8e4, "N/m"), ("c_ground", R, 1.2e3, "N.s/m")] if literal_eq13 else []
    vehicle = Component("vehicle", vehicle_source, (
        _c("z_road", IN, R, "m"), _c("dz_road", IN, R, "m/s"), _c("F_cargo", IN, R, "N"),
        _c("z_tire", OUT, R, "m"), _c("z_platform", OUT, R, "m"), _c("v_platform", OUT, R, "m/s"),
        _c("a_platform", OUT, R, "m/s2")), _inline("vehicle", ground))
    cargo_connectors = [_c("z_platform", IN, R, "m"), _c("v_platform", IN, R, "m/s"),
                        _c("z_cargo", OUT, R, "m"), _c("v_cargo", OUT, R, "m/s"), _c("F_platform", OUT, R, "N")]
    cargo_connectors += [_c(f"tension_{i}", OUT, R, "N") for i in range(1, 7)]
    cargo_connectors += [_c(f"length_{i}", OUT, R, "m") for i in range(1, 7)]
    cargo_connectors += [_c("tension_max", OUT, R, "N"), _c("utilization", OUT, R, "1"),
                         _c("kinetic_energy", OUT, R, "J"), _c("slack", OUT, B), _c("overload", OUT, B),
                         _c("pretension", CALC, R, "N"), _c("strength", CALC, R, "N"),
                         _c("required_tension", CALC, R, "N"), _c("k_ropes_vertical", CALC, R, "N/m")]
    cargo = Component("cargo", cargo_source, tuple(cargo_connectors), _inline("cargo"))
    connections = [Connection("road", "z", "vehicle", "z_road"), Connection("road", "dz", "vehicle", "dz_road"),
                   Connection("vehicle", "z_platform", "cargo", "z_platform"),
                   Connection("vehicle", "v_platform", "cargo", "v_platform")]
    if not literal_eq13:
        connections.append(Connection("cargo", "F_platform", "vehicle", "F_cargo"))
    name = "cargo-securing-literal-eq13" if literal_eq13 else "cargo-securing"
    description = ("Road, quarter vehicle and 6-rope cargo securing (Zhang et al., Machines 2023, 11, 745)"
                   + (": the paper's literal Eq. 13, F_cargo not connected, platform grounded by k3/c3"
                      if literal_eq13 else ", displacement-force coupling"))
    system = System("truck", (road, vehicle, cargo), connections=tuple(connections), description=description)
    return SystemStructure(name, "1.0", system, units=UNITS,
                           default_experiment=DefaultExperiment(0.0, 60.0, 1e-3), description=description,
                           generation_tool="cargo-cosim")


# SSP 2.0 (issue 13): ``ssp/ssp2/`` is the same system as an SSP 2.0 document whose components are the native
# FMI 3.0 FMUs (``<Model>C3.fmu``: the same C cores as the FMI 2.0 native FMUs), packed by ``cargo-cosim build``
# as ``ssp/build/system-ssp2.ssp``. Connectors of FMI 3.0 components carry the FMI 3.0 types (Float64 for the
# FMUs' Float64 variables); those of FMI 2.0 components keep Real. Variants: ``literal-eq13`` (as in ssp/) and
# ``mixed`` (the pythonfmu FMI 2.0 VehicleSuspension between the FMI 3.0 road and cargo), and the variants of
# ssp/ under their names: ``c-vehicle`` (the FMI 2.0 C vehicle between the FMI 3.0 road and cargo), ``native``
# (every component on its FMI 2.0 C FMU, in an SSP 2.0 document), and the 6-DOF variants on the FMI 3.0 C FMUs
# and their ``native-`` twins on the FMI 2.0 C FMUs (written by variants_6dof, with as_ssp2 and on_fmi3). The
# parameter sets are those of ssp/ written as SSP 2.0 files.
SSP2_DIR = "ssp2"
FMI3_SOURCES = {"road": "resources/RoadProfileC3.fmu", "vehicle": "resources/VehicleSuspensionC3.fmu",
                "cargo": "resources/CargoSecuringC3.fmu"}
_SSP2_DECLARED = {R: "Float64", I: "Int32"}  # FMI 3.0 types of the C3 FMUs' Real/Integer variables


def as_ssp2(structure: SystemStructure) -> SystemStructure:
    """``structure`` as an SSP 2.0 document: version 2.0, inline parameter sets 2.0, and the connectors of FMI 3.0
    components (source ``...C3.fmu``) typed with their FMI 3.0 type."""
    def component(comp: Component) -> Component:
        fmi3 = comp.source.endswith("C3.fmu")
        connectors = tuple(replace(c, declared_type=_SSP2_DECLARED.get(c.type) if fmi3 else None)
                           for c in comp.connectors)
        bindings = tuple(replace(b, values=replace(b.values, version="2.0")) if b.values is not None else b
                         for b in comp.bindings)
        return replace(comp, connectors=connectors, bindings=bindings)

    system = replace(structure.system, elements=tuple(component(c) for c in structure.system.elements))
    return replace(structure, version="2.0", system=system)


def system_structure_ssp2(literal_eq13: bool = False, mixed: bool = False) -> SystemStructure:
    """The SSP 2.0 system (comment above): FMI 3.0 native FMUs, or ``mixed`` with the pythonfmu vehicle."""
    vehicle = PYTHON_VEHICLE_SOURCE if mixed else FMI3_SOURCES["vehicle"]
    return as_ssp2(system_structure(literal_eq13, vehicle_source=vehicle, road_source=FMI3_SOURCES["road"],
                                     cargo_source=FMI3_SOURCES["cargo"]))


def on_fmi3(structure: SystemStructure) -> SystemStructure:
    """``structure`` with every native FMI 2.0 C FMU (``resources/<Model>C.fmu``) swapped for its FMI 3.0 twin."""
    def swap(comp: Component) -> Component:
        return replace(comp, source=comp.source[:-4] + "3.fmu") if comp.source.endswith("C.fmu") else comp

    return replace(structure, system=replace(structure.system,
                                             elements=tuple(swap(c) for c in structure.system.elements)))


def generated_files_ssp2() -> Dict[str, bytes]:
    """``ssp/ssp2/``: relative path -> content (the 6-DOF variants: ``variants_6dof.generated_files``)."""
    files = {"SystemStructure.ssd": ssd_to_xml(system_structure_ssp2()),
             "literal-eq13.ssd": ssd_to_xml(system_structure_ssp2(literal_eq13=True)),
             "mixed.ssd": ssd_to_xml(system_structure_ssp2(mixed=True)),
             "c-vehicle.ssd": ssd_to_xml(as_ssp2(system_structure(
                 vehicle_source=C_VEHICLE_SOURCE, road_source=FMI3_SOURCES["road"],
                 cargo_source=FMI3_SOURCES["cargo"]))),
             "native.ssd": ssd_to_xml(as_ssp2(system_structure(
                 vehicle_source=NATIVE_SOURCES["vehicle"], road_source=NATIVE_SOURCES["road"],
                 cargo_source=NATIVE_SOURCES["cargo"])))}
    for name in PARAMETER_SETS:
        files[f"resources/{name}.ssv"] = ssv_to_xml(replace(parameter_set(name), version="2.0"))
    return files


def pack_ssp2_system(ssp2_source_dir: Path, fmu_paths: Dict[str, Path], out: Path) -> Path:
    """Pack ``ssp/ssp2`` (as :func:`~cargo_cosim.ssp.writer.pack_system`) with only the FMUs its documents use
    (``fmu_paths`` may hold every FMU built)."""
    used = {Path(c.source).name for ssd in sorted(Path(ssp2_source_dir).glob("*.ssd"))
            for c in read_ssd(ssd).system.elements if isinstance(c, Component)}
    return pack_system(ssp2_source_dir, {name: path for name, path in fmu_paths.items() if name in used}, out)


def generated_files() -> Dict[str, bytes]:
    files = {"SystemStructure.ssd": ssd_to_xml(system_structure()),
             "literal-eq13.ssd": ssd_to_xml(system_structure(literal_eq13=True)),
             "c-vehicle.ssd": ssd_to_xml(system_structure(vehicle_source=C_VEHICLE_SOURCE)),
             "native.ssd": ssd_to_xml(system_structure(vehicle_source=NATIVE_SOURCES["vehicle"],
                                                       road_source=NATIVE_SOURCES["road"],
                                                       cargo_source=NATIVE_SOURCES["cargo"]))}
    for name in PARAMETER_SETS:
        files[f"resources/{name}.ssv"] = ssv_to_xml(parameter_set(name))
    files.update({f"{SSP2_DIR}/{rel}": data for rel, data in generated_files_ssp2().items()})
    return files


def write_system_files(out_dir: Path) -> List[Path]:
    out_dir = Path(out_dir)
    written = []
    for rel, data in generated_files().items():
        path = out_dir / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(data)
        written.append(path)
    return written


if __name__ == "__main__":  # pragma: no cover
    for p in write_system_files(Path(sys.argv[1] if len(sys.argv) > 1 else "ssp")):
        print(p)
