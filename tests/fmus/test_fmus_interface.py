"""The FMUs' interface: exactly the variables of their contract (names, units, causality, defaults), valid,
reproducible."""

from __future__ import annotations

import zipfile

import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu

from cargo_cosim.fmi.build import build_fmu, model_scripts

# name: (causality, type, unit, start) -- the contract of issue 3 / DESIGN.md (None: no start, e.g. outputs)
ROAD = {
    "profile": ("parameter", "Integer", None, 0), "amplitude": ("parameter", "Real", "m", 0.5e-3),
    "wavelength": ("parameter", "Real", "m", (60 / 3.6) / 0.33), "speed": ("parameter", "Real", "m/s", 60 / 3.6),
    "road_class": ("parameter", "Integer", None, 5), "roughness": ("parameter", "Real", "m3", 0.0),
    "seed": ("parameter", "Integer", None, 0), "n_min": ("parameter", "Real", "1/m", 0.011),
    "n_max": ("parameter", "Real", "1/m", 2.83), "harmonics": ("parameter", "Integer", None, 200),
    "fade_in": ("parameter", "Real", "m", 20.0),
    "z": ("output", "Real", "m", None), "dz": ("output", "Real", "m/s", None),
    "distance": ("output", "Real", "m", None),
}
VEHICLE = {
    "m_tire": ("parameter", "Real", "kg", 30.0), "k_tire": ("parameter", "Real", "N/m", 400e3),
    "c_tire": ("parameter", "Real", "N.s/m", 0.0), "m_platform": ("parameter", "Real", "kg", 4000.0),
    "k_suspension": ("parameter", "Real", "N/m", 265e3), "c_suspension": ("parameter", "Real", "N.s/m", 4.2e3),
    "k_ground": ("parameter", "Real", "N/m", 0.0), "c_ground": ("parameter", "Real", "N.s/m", 0.0),
    "z_road": ("input", "Real", "m", 0.0), "dz_road": ("input", "Real", "m/s", 0.0),
    "F_cargo": ("input", "Real", "N", 0.0),
    "z_tire": ("output", "Real", "m", None), "z_platform": ("output", "Real", "m", None),
    "v_platform": ("output", "Real", "m/s", None), "a_platform": ("output", "Real", "m/s2", None),
}
CARGO = {
    "m_cargo": ("parameter", "Real", "kg", 3000.0), "stiffness_model": ("parameter", "Integer", None, 0),
    "platform_motion": ("parameter", "Integer", None, 0),
    "k_securing": ("parameter", "Real", "N/m", 8e4), "c_securing": ("parameter", "Real", "N.s/m", 1.2e3),
    "cargo_length": ("parameter", "Real", "m", 3.4), "cargo_width": ("parameter", "Real", "m", 0.95),
    "cargo_height": ("parameter", "Real", "m", 0.595), "gap_x": ("parameter", "Real", "m", 0.3955404),
    "gap_y": ("parameter", "Real", "m", 0.5736237), "E_rope": ("parameter", "Real", "Pa", 14876.4e6),
    "A_rope": ("parameter", "Real", "m2", 1e-4), "pretension_strain": ("parameter", "Real", "1", 0.015),
    "nominal_load": ("parameter", "Real", "kg", 5000.0), "k_p": ("parameter", "Real", "1", 2.0),
    "k_r": ("parameter", "Real", "1", 1.0), "mu": ("parameter", "Real", "1", 0.3),
    "f_mu": ("parameter", "Real", "1", 1.0), "c_x": ("parameter", "Real", "1", 0.8),
    "c_z": ("parameter", "Real", "1", 1.0), "g": ("parameter", "Real", "m/s2", 9.8),
    "z_platform": ("input", "Real", "m", 0.0), "v_platform": ("input", "Real", "m/s", 0.0),
    "z_cargo": ("output", "Real", "m", None), "v_cargo": ("output", "Real", "m/s", None),
    "F_platform": ("output", "Real", "N", None),
    **{f"tension_{i}": ("output", "Real", "N", None) for i in range(1, 7)},
    **{f"length_{i}": ("output", "Real", "m", None) for i in range(1, 7)},
    "tension_max": ("output", "Real", "N", None), "utilization": ("output", "Real", "1", None),
    "kinetic_energy": ("output", "Real", "J", None), "slack": ("output", "Boolean", None, None),
    "overload": ("output", "Boolean", None, None),
    "pretension": ("calculatedParameter", "Real", "N", None), "strength": ("calculatedParameter", "Real", "N", None),
    "required_tension": ("calculatedParameter", "Real", "N", None),
    "k_ropes_vertical": ("calculatedParameter", "Real", "N/m", None),
}
CONTRACT = {"RoadProfile": ROAD, "VehicleSuspension": VEHICLE, "CargoSecuring": CARGO}
TUNABLE: set = set()  # no parameter changes meaning mid-run (speed would need the sine's phase integrated, ...)


@pytest.mark.parametrize("model", list(CONTRACT))
def test_validates_without_problems(built_fmus, model):
    assert validate_fmu(str(built_fmus[model])) == []


@pytest.mark.parametrize("model", list(CONTRACT))
def test_variables_are_exactly_the_contract(built_fmus, model):
    md = read_model_description(str(built_fmus[model]))
    assert md.coSimulation.modelIdentifier == model
    actual = {}
    for v in md.modelVariables:
        start = None if v.start is None else (float(v.start) if v.type == "Real" else int(v.start))
        actual[v.name] = (v.causality, v.type, v.unit, start)
        assert v.description and v.description.endswith("."), v.name
        if v.causality == "parameter":
            assert v.variability == ("tunable" if v.name in TUNABLE else "fixed"), v.name
            if v.type in ("Real", "Integer"):
                assert v.min is not None and v.max is not None, f"{v.name} has no declared range"
    expected = CONTRACT[model]
    assert actual.keys() == expected.keys()
    for name, (causality, kind, unit, start) in expected.items():
        got = actual[name]
        assert got[:3] == (causality, kind, unit), name
        if start is not None:
            assert got[3] == pytest.approx(start, rel=1e-15), name


@pytest.mark.parametrize("model", list(CONTRACT))
def test_every_output_and_calculated_parameter_is_an_initial_unknown(built_fmus, model):
    md = read_model_description(str(built_fmus[model]))
    unknowns = {u.variable.name for u in md.initialUnknowns}
    outputs = {u.variable.name for u in md.outputs}
    wanted = {v.name for v in md.modelVariables if v.causality in ("output", "calculatedParameter")}
    assert unknowns == wanted
    assert outputs == {v.name for v in md.modelVariables if v.causality == "output"}


def test_direct_feedthrough_is_declared(built_fmus):
    # Eq. 13 row 2: a_platform = (forces)/m2 depends on F_cargo at the same instant (the road enters row 1, the
    # tire, only); F_platform on z_platform, v_platform. (test_fmus_model_structure measures all of them.)
    deps = {}
    for model in ("VehicleSuspension", "CargoSecuring"):
        for u in read_model_description(str(built_fmus[model])).outputs:
            deps[u.variable.name] = None if u.dependencies is None else sorted(d.name for d in u.dependencies)
    assert deps["a_platform"] == ["F_cargo"]
    assert deps["z_platform"] == [] and deps["v_platform"] == [] and deps["z_cargo"] == []
    assert deps["F_platform"] == ["v_platform", "z_platform"]


@pytest.mark.slow
def test_same_sources_give_byte_identical_model_descriptions(built_fmus, tmp_path):
    for model, script in model_scripts().items():
        again = build_fmu(script, tmp_path)
        first = zipfile.ZipFile(built_fmus[model]).read("modelDescription.xml")
        assert zipfile.ZipFile(again).read("modelDescription.xml") == first, model
        assert again.read_bytes() == built_fmus[model].read_bytes(), model
