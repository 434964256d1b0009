"""The ModelStructure of every pythonfmu FMU says what its physics really does (FMI 2.0.4 section 2.2.8).

``Outputs`` dependencies: the inputs an output depends on directly (feedthrough). ``InitialUnknowns``
dependencies: the knowns of Initialization Mode (inputs, exact parameters) the start value depends on; left out,
FMI 2.0 reads them as "every known", and an importer (OMSimulator) then sees an algebraic loop vehicle <-> cargo
at start-up that does not exist. Both are measured by perturbation (``dependency_probe``: each known changed, a
small and large amount, at operating points that cover every mode switch and, for the time-driven models,
several start times) and must equal the declared lists, with one rule for flags: a flag is a threshold of other
outputs (slack: a rope tension at 0; overload: the largest tension above the strength), so it depends on what
they depend on; a perturbation flips it only at the threshold, so the measured set of a flag is checked to be
inside the declared one and the declared one to be the rule's.
"""

from __future__ import annotations

import pytest

from support.dependency_probe import START_TIME, declared, measure

ROPES = [f"tension_{i}" for i in range(1, 7)]
FLAG_RULES = {"slack": ROPES, "overload": ["tension_max", "strength"]}  # flag -> the quantities it compares

OPERATING_POINTS = {
    "VehicleSuspension": [{START_TIME: t} for t in (0.0, 0.73)],
    "RoadProfile": [{"profile": p, START_TIME: t} for p in (0, 1, 2) for t in (0.0, 0.73)],
    # before the manoeuvre, in the ramp, after it, in a lane change, the hold and the way back
    "DrivingManoeuvre": [{"manoeuvre": m, START_TIME: t} for m in range(5) for t in (0.0, 1.1, 1.73, 3.0, 4.5, 6.0)],
    "CargoSecuring": [{"stiffness_model": s, "platform_motion": m} for s in (0, 1) for m in (0, 1)],
    "CargoSecuring6DOF": [{"platform_vertical": v} for v in (0, 1)],
}


@pytest.mark.slow
@pytest.mark.parametrize("model", sorted(OPERATING_POINTS))
def test_declared_dependencies_are_the_measured_ones(built_fmus, model):
    fmu = built_fmus[model]
    declared_outputs, declared_initial = declared(fmu)
    measured_outputs, measured_initial = measure(fmu, OPERATING_POINTS[model])
    for kind, dec, mea in (("Outputs", declared_outputs, measured_outputs),
                           ("InitialUnknowns", declared_initial, measured_initial)):
        assert set(dec) == set(mea), kind
        wrong = {}
        for name in dec:
            if name in FLAG_RULES:
                rule = set().union(*(mea[q] for q in FLAG_RULES[name] if q in mea))
                if not (mea[name] <= dec[name] and dec[name] == rule):
                    wrong[name] = (sorted(dec[name]), "rule", sorted(rule), "measured", sorted(mea[name]))
            elif dec[name] != mea[name]:
                wrong[name] = (sorted(dec[name]), "measured", sorted(mea[name]))
        assert not wrong, f"{model} {kind}: declared vs physics: {wrong}"


def test_every_initial_unknown_declares_its_dependencies(built_fmus):
    """No InitialUnknown is left undeclared (= depends on everything) in any pythonfmu FMU."""
    from fmpy import read_model_description

    for model, fmu in built_fmus.items():
        md = read_model_description(str(fmu))
        undeclared = [u.variable.name for u in list(md.initialUnknowns) + list(md.outputs) if u.dependencies is None]
        assert not undeclared, f"{model}: {undeclared}"
