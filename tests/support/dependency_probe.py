"""Measure an FMU's direct dependencies by perturbation (what its physics really does), for comparison with the
ModelStructure it declares (FMI 2.0.4 section 2.2.8).

- Outputs (Continuous/Step Mode, after initialization): for each input, change it and read every output without
  a step: the outputs that change depend on it directly.
- InitialUnknowns (Initialization Mode): the knowns are the inputs and the variables with initial="exact"
  (parameters); for each known, a fresh instance with that known changed is initialized and its initial
  unknowns are read at the start time: those that change depend on it.

The changes (:func:`_changes`) are a small and large ones, inside the declared range. A dependency that vanishes at
the operating point (a coefficient times a zero state) is no dependency there, so the inputs are set to small
non-zero values and a caller may give several operating points (e.g. one per mode of an Integer switch); the
measured set is the union over them.
Changes below round-off do not count (:data:`ROUND_OFF`).
"""

from __future__ import annotations

from typing import Dict, Iterable, List, Mapping, Optional, Set, Tuple

from fmpy import read_model_description

from support.fmu_test_harness import Unpacked, free

Dependencies = Dict[str, Set[str]]


def _changes(value: float, var) -> List[float]:
    """The values a known is changed to: a small change (relative 1e-3; +-1 for Integer) and a large one (x2, else
    /2, of a parameter; +1, else -1, in SI units of an input: enough to slacken or overload a rope), inside the
    declared range. The large ones find dependencies that are flat near the operating point (a flag's threshold)."""
    low = None if var.min is None else float(var.min)
    high = None if var.max is None else float(var.max)

    def inside(x: float) -> bool:
        return x != value and (low is None or x >= low) and (high is None or x <= high)

    if var.type in ("Integer", "Enumeration"):
        return [x for x in (value + 1, value - 1) if inside(x)]
    small = 1e-3 * abs(value) if value != 0.0 else 1e-3
    large = [value + 1.0, value - 1.0] if var.causality == "input" else [2.0 * value, 0.5 * value]
    return [x for x in (value + small, value - small) if inside(x)][:1] + [x for x in large if inside(x)][:1]


def _start(var) -> float:
    if var.start is None:
        return 0.0
    if var.type == "Boolean":
        return float(var.start in ("true", "1", True))
    return float(var.start)


def declared(fmu) -> Tuple[Dependencies, Dependencies]:
    """(Outputs, InitialUnknowns) of the modelDescription: name -> the names it depends on (None = all knowns)."""
    md = read_model_description(str(fmu))
    knowns = _knowns(md)
    inputs = {v.name for v in md.modelVariables if v.causality == "input"}

    def table(unknowns, everything):
        return {u.variable.name: (set(everything) if u.dependencies is None else {d.name for d in u.dependencies})
                for u in unknowns}
    return table(md.outputs, inputs), table(md.initialUnknowns, knowns)


def _knowns(md) -> Set[str]:
    return {v.name for v in md.modelVariables
            if v.causality == "input" or (v.initial == "exact" and v.causality in ("parameter", "input"))}


START_TIME = "start time"  # key of an operating point: the experiment's start time [s] (default 0)


def measure(fmu, operating_points: Iterable[Mapping[str, float]] = ({},)) -> Tuple[Dependencies, Dependencies]:
    """(Outputs, InitialUnknowns) as measured, the union over ``operating_points`` (known name -> value, and
    :data:`START_TIME`)."""
    unpacked = Unpacked(fmu)
    try:
        md = unpacked.description
        by_name = {v.name: v for v in md.modelVariables}
        knowns = sorted(_knowns(md))
        inputs = [v.name for v in md.modelVariables if v.causality == "input"]
        outputs = [u.variable.name for u in md.outputs]
        initial = [u.variable.name for u in md.initialUnknowns]
        out_deps: Dependencies = {name: set() for name in outputs}
        init_deps: Dependencies = {name: set() for name in initial}
        for point in operating_points:
            values = {name: _start(by_name[name]) for name in knowns}
            for i, name in enumerate(inputs):
                if name not in point:  # small, distinct, non-zero inputs (zero would hide products)
                    values[name] = 1e-3 * (1.0 + 0.37 * i)
            values.update(point)
            start = float(values.pop(START_TIME, 0.0))
            base = _initial_values(unpacked, values, initial, start)
            if base is None:
                raise AssertionError(f"{unpacked.fmu.name}: initialization failed at {values}")
            init_floor = _round_off(base, by_name)
            for name in knowns:
                for value in _changes(values[name], by_name[name]):
                    now = _initial_values(unpacked, dict(values, **{name: value}), initial, start)
                    for unknown in (initial if now is not None else ()):  # None: refused (e.g. physics range)
                        if abs(now[unknown] - base[unknown]) > init_floor[unknown]:
                            init_deps[unknown].add(name)
            instance = _initialized(unpacked, values, start)
            try:
                before = dict(zip(outputs, instance.get(*outputs)))
                out_floor = _round_off(before, by_name)
                for name in inputs:
                    for value in _changes(values[name], by_name[name]):
                        instance.set(**{name: value})
                        after = dict(zip(outputs, instance.get(*outputs)))
                        for output in outputs:
                            if abs(after[output] - before[output]) > out_floor[output]:
                                out_deps[output].add(name)
                    instance.set(**{name: values[name]})
            finally:
                free(instance)
        return out_deps, init_deps
    finally:
        unpacked.close()


ROUND_OFF = 1e-10
"""A Real unknown "changes" when it moves by more than ``ROUND_OFF`` times the largest magnitude among the unknowns
of its unit (at least 1 in that unit): values that are zero by symmetry (the 6-DOF cargo's yaw, horizontal
position and horizontal forces at its static equilibrium) come out of the equilibrium solve as round-off
(1e-17 rad, 1e-12 N) that moves with every parameter; real dependencies move values by 1e-9 of their scale and
more under the changes of :func:`_changes`. Integer and Boolean unknowns compare exactly."""


def _round_off(values: Mapping[str, float], by_name) -> Dict[str, float]:
    scale: Dict[Optional[str], float] = {}
    for name, value in values.items():
        unit = by_name[name].unit
        scale[unit] = max(scale.get(unit, 1.0), abs(float(value)))
    return {name: (ROUND_OFF * scale[by_name[name].unit] if by_name[name].type == "Real" else 0.0)
            for name in values}


def _initialized(unpacked: Unpacked, values: Mapping[str, float], start_time_s: float = 0.0):
    """An instance initialized with ``values``; None when the FMU refuses them (an error logged)."""
    instance = unpacked.instantiate("probe", parameters=None, start_time=start_time_s, initialize=False)
    instance.set(**values)
    try:
        instance.slave.exitInitializationMode()
        refused = any(status >= 3 for status, _ in instance.messages)
    except Exception:  # noqa: BLE001 - FMPy raises on fmi2Error: the FMU refused these values
        refused = True
    if refused:
        free(instance)
        return None
    return instance


def _initial_values(unpacked: Unpacked, values: Mapping[str, float], names,
                    start_time_s: float = 0.0) -> Optional[Dict[str, float]]:
    instance = _initialized(unpacked, values, start_time_s)
    if instance is None:
        return None
    try:
        return dict(zip(names, instance.get(*names)))
    finally:
        free(instance)
