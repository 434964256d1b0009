"""Direct-feedthrough outputs as they are *after* the inputs of the same communication point are set.

A Jacobi master reads every output right after ``doStep`` to t_k, before it sets the inputs of t_k. An output
with direct feedthrough (declared in ModelStructure/Outputs, e.g. ``cargo.F_platform`` depends on
``z_platform``, ``v_platform``; ``vehicle.a_platform`` on ``F_cargo``) read then is computed with the inputs of
t_(k-1). Our master, libcosim's time-series observer and FMPy's simulate_ssp record that value; ecos' recorder
runs after the connection transfer and records the value with the inputs of t_k (what "the value at t_k" means
for a feedthrough output). The coupling itself (what each FMU receives) is the same in all of them, which the
non-feedthrough outputs (states) show to 1e-13.

To compare ecos with our run value for value, :func:`fresh_feedthrough` rebuilds the after-input values from our
own recorded states with the physics the FMUs bundle:

* cargo outputs: :meth:`CargoVertical.outputs` at ``(z_cargo, v_cargo)(t_k)`` with ``(z_platform,
  v_platform)(t_k)``;
* ``vehicle.a_platform``: ``a(t_k) = a_recorded(t_k) + D_a (u(t_k) - u(t_(k-1)))`` with the platform
  acceleration row ``D_a`` of the quarter vehicle's output equation ``y = C x + D u`` and ``u = [z_road,
  dz_road, F_cargo]`` as transferred (the recorded road outputs and the recorded ``cargo.F_platform``).
"""

from __future__ import annotations

from typing import Dict, Set

import numpy as np

from ..master import SimulationResult
from ..physics.cargo_vertical import CargoVertical
from ..physics.suspension import QuarterVehicle
from ..ssp import FlatSystem
from .common import cargo_setup, vehicle_params

A_PLATFORM_ROW = 5  # QuarterVehicle output order: the state (4), tire acceleration, platform acceleration


def feedthrough_outputs(system: FlatSystem) -> Set[str]:
    """``component.variable`` of every output whose ModelStructure declares a dependency on an input (or, with
    no dependency list, on everything)."""
    from fmpy import read_model_description

    names = set()
    for comp in system.components:
        md = read_model_description(str(comp.fmu_path), validate=False)
        for unknown in md.outputs:
            deps = unknown.dependencies
            if deps is None or any(d.causality == "input" for d in deps):
                names.add(f"{comp.name}.{unknown.variable.name}")
    return names


def fresh_feedthrough(system: FlatSystem, ours: SimulationResult) -> Dict[str, np.ndarray]:
    """After-input values of the cargo and vehicle feedthrough outputs, from ``ours`` (which must record the
    road, vehicle and cargo outputs)."""
    cargo = CargoVertical(cargo_setup(system).params)
    zc, vc = ours.column("cargo.z_cargo"), ours.column("cargo.v_cargo")
    zp, vp = ours.column("vehicle.z_platform"), ours.column("vehicle.v_platform")
    n = zc.size
    out: Dict[str, np.ndarray] = {"cargo.F_platform": np.empty(n), "cargo.tension_max": np.empty(n),
                                  "cargo.utilization": np.empty(n)}
    for i in range(1, 7):
        out[f"cargo.tension_{i}"] = np.empty(n)
        out[f"cargo.length_{i}"] = np.empty(n)
    for k in range(n):
        o = cargo.outputs(np.array([zc[k], vc[k]]), zp[k], vp[k])
        out["cargo.F_platform"][k] = o.force_on_platform_N
        out["cargo.tension_max"][k] = o.max_tension_N
        out["cargo.utilization"][k] = o.max_tension_ratio
        for i in range(6):
            out[f"cargo.tension_{i + 1}"][k] = o.tensions_N[i]
            out[f"cargo.length_{i + 1}"][k] = o.lengths_m[i]
    _, _, _, d = QuarterVehicle(vehicle_params(system)).state_space()
    u = np.column_stack([ours.column("road.z"), ours.column("road.dz"), ours.column("cargo.F_platform")])
    a = ours.column("vehicle.a_platform").copy()
    a[1:] += (u[1:] - u[:-1]) @ d[A_PLATFORM_ROW]
    out["vehicle.a_platform"] = a
    return out
