"""The FMUs' interface: exactly the declared variables (names, units, causality, defaults), valid, reproducible.

The parameters come from the physics dataclasses' declarations (``cargo_cosim.physics.declared``, registered by
``fmi.runtime.declare``): the contract below derives them from there, so it lists by hand only what no dataclass
declares -- inputs, outputs and calculated parameters (the cargo's shared ones from ``fmi.runtime.securing``) --
and the deliberate exceptions.
"""

from __future__ import annotations

import importlib.util
import math
import sys
import zipfile
from pathlib import Path
from typing import Dict, Optional, Set, Tuple, Type

import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu

from cargo_cosim.fmi.build import MODELS, build_fmu, model_scripts
from cargo_cosim.fmi.runtime import CargoSlave, securing


def model_class(model: str) -> Type[CargoSlave]:
    """The pythonfmu class of ``models/<model>/<model>.py`` (imported from its script, as the FMU build does)."""
    name = f"_test_interface_{model}"
    spec = importlib.util.spec_from_file_location(name, model_scripts()[model])
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    try:
        spec.loader.exec_module(module)
        cls = getattr(module, model)
        assert isinstance(cls, type) and issubclass(cls, CargoSlave)
        return cls
    finally:
        sys.modules.pop(name, None)


Entry = Tuple[str, str, Optional[str], Optional[float]]


def declared(model: str) -> Dict[str, Entry]:
    """name: (causality, type, unit, start) of the parameters the model's physics dataclasses declare."""
    return {p.name: ("parameter", p.type, p.unit, p.start) for p in model_class(model).parameters.parameters}


# name: (causality, type, unit, start) -- what no dataclass declares (None: no start, e.g. outputs)
ROAD: Dict[str, Entry] = {
    "z": ("output", "Real", "m", None), "dz": ("output", "Real", "m/s", None),
    "distance": ("output", "Real", "m", None),
}
VEHICLE: Dict[str, Entry] = {
    "z_road": ("input", "Real", "m", 0.0), "dz_road": ("input", "Real", "m/s", 0.0),
    "F_cargo": ("input", "Real", "N", 0.0),
    "z_tire": ("output", "Real", "m", None), "z_platform": ("output", "Real", "m", None),
    "v_platform": ("output", "Real", "m/s", None), "a_platform": ("output", "Real", "m/s2", None),
}
CARGO: Dict[str, Entry] = {
    "z_platform": ("input", "Real", "m", 0.0), "v_platform": ("input", "Real", "m/s", 0.0),
    **{name: ("output", "Boolean" if name in ("slack", "overload") else "Real", unit, None)
       for name, unit in securing.OUTPUT_UNITS.items()},
    **{name: ("calculatedParameter", "Real", unit, None) for name, unit in securing.CALCULATED_UNITS.items()},
}
CONTRACT: Dict[str, Dict[str, Entry]] = {"RoadProfile": ROAD, "VehicleSuspension": VEHICLE, "CargoSecuring": CARGO}
# Deliberate values of issue 3 / DESIGN.md that the declarations must keep (the paper's sine road: Eq. 15, Sec. 4)
PINNED: Dict[str, Dict[str, float]] = {
    "RoadProfile": {"amplitude": 0.5e-3, "wavelength": (60 / 3.6) / 0.33, "speed": 60 / 3.6}}
TUNABLE: Set[str] = set()  # no parameter changes meaning mid-run (speed would need the sine's phase integrated, ...)


@pytest.mark.parametrize("model", list(CONTRACT))
def test_validates_without_problems(built_fmus: Dict[str, Path], model: str) -> None:
    assert validate_fmu(str(built_fmus[model])) == []


@pytest.mark.parametrize("model", list(CONTRACT))
def test_variables_are_exactly_the_contract(built_fmus: Dict[str, Path], model: str) -> None:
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
    expected = {**declared(model), **CONTRACT[model]}
    assert actual.keys() == expected.keys()
    for name, (causality, kind, unit, start) in expected.items():
        got = actual[name]
        assert got[:3] == (causality, kind, unit), name
        if start is not None:
            assert got[3] == pytest.approx(start, rel=1e-15), name


@pytest.mark.parametrize("model", list(CONTRACT))
def test_every_output_and_calculated_parameter_is_an_initial_unknown(built_fmus: Dict[str, Path], model: str) -> None:
    md = read_model_description(str(built_fmus[model]))
    unknowns = {u.variable.name for u in md.initialUnknowns}
    outputs = {u.variable.name for u in md.outputs}
    wanted = {v.name for v in md.modelVariables if v.causality in ("output", "calculatedParameter")}
    assert unknowns == wanted
    assert outputs == {v.name for v in md.modelVariables if v.causality == "output"}


def test_direct_feedthrough_is_declared(built_fmus: Dict[str, Path]) -> None:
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
def test_same_sources_give_byte_identical_model_descriptions(built_fmus: Dict[str, Path], tmp_path: Path) -> None:
    for model, script in model_scripts().items():
        again = build_fmu(script, tmp_path)
        first = zipfile.ZipFile(built_fmus[model]).read("modelDescription.xml")
        assert zipfile.ZipFile(again).read("modelDescription.xml") == first, model
        assert again.read_bytes() == built_fmus[model].read_bytes(), model


def test_pinned_values_are_the_declared_defaults() -> None:
    for model, values in PINNED.items():
        starts = {name: start for name, (_, _, _, start) in declared(model).items()}
        for name, value in values.items():
            assert starts[name] == pytest.approx(value, rel=1e-15), (model, name)


@pytest.mark.parametrize("model", MODELS)
def test_declared_parameters_are_the_fmus_parameters(built_fmus: Dict[str, Path], model: str) -> None:
    # every model: the FMU's parameters are exactly the declared ones, in value-reference order, with the
    # declaration's unit, range, nominal, description and start (the field's default)
    md = read_model_description(str(built_fmus[model]))
    variables = [v for v in md.modelVariables if v.causality == "parameter"]
    parameters = model_class(model).parameters.parameters
    assert [v.name for v in variables] == [p.name for p in parameters]
    assert [int(v.valueReference) for v in variables] == list(range(len(parameters)))
    for v, p in zip(variables, parameters):
        assert (v.type, v.unit, v.description) == (p.type, p.unit, p.description), p.name
        for attribute in ("min", "max", "nominal"):
            got, want = getattr(v, attribute), getattr(p, attribute)
            assert (got is None) == (want is None), (p.name, attribute)
            if want is not None:
                assert float(got) == float(want), (p.name, attribute)
        start = float(v.start) if v.type == "Real" else int(v.start)
        assert start == p.start and not (isinstance(start, float) and math.isnan(start)), p.name


@pytest.mark.parametrize("model", MODELS)
def test_physics_errors_name_the_fmu_variable(model: str) -> None:
    # a ParameterError raised by the physics for a declared field names the FMU variable (no hand-kept table)
    parameters = model_class(model).parameters
    for p in parameters.parameters:
        assert parameters.error_names[p.physics_name] == p.name
