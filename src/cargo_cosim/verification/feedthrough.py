"""Direct-feedthrough outputs as a master records them *before* the inputs of the same communication point are set.

An output with direct feedthrough (declared in ModelStructure/Outputs, e.g. ``cargo.F_platform`` depends on
``z_platform``, ``v_platform``; ``vehicle.a_platform`` on ``F_cargo``) has two possible values at t_k in a Jacobi
run: read right after ``doStep`` to t_k, it is computed with the inputs of t_(k-1) still set ("stale"); read after
the connection transfer of t_k, with the inputs of t_k ("as at t_k"). The hosts differ in which one a row holds:

* our master records the value as at t_k (DESIGN.md "Master semantics": a row holds the values as at that time;
  :mod:`cargo_cosim.master.exchange`, "late record reads"); so does ecos, whose recorder runs after the transfer;
* libcosim's time-series observer and FMPy's simulate_ssp record the stale value.

The coupling (what each FMU receives, hence the dynamics) is the same in all of them -- every Jacobi master feeds
the *stale* coupling value of ``F_platform`` to the vehicle -- which the outputs without feedthrough (the states)
show to ~1e-13 of their range. The two readings of a feedthrough output differ by ~3e-3 of its range at
h = 1 ms, far above the 1e-9 cross-tool tolerance, so libcosim and FMPy are compared with our rows *rebuilt as
stale* by :func:`stale_feedthrough`, from our own recorded states with the physics the FMUs bundle:

* cargo outputs (:meth:`CargoVertical.outputs`): at ``(z_cargo, v_cargo)(t_k)`` with the inputs
  ``(z_platform, v_platform)(t_(k-1))`` (states of the vehicle, so its recorded values are its coupling values);
* ``vehicle.a_platform``: ``a_stale(t_k) = a(t_k) - D_a (u(t_k) - u(t_(k-1)))``, from the output equation
  ``y = C x + D u`` of the quarter vehicle (``D_a`` its platform-acceleration row, in (m/s^2) per input unit) and
  its inputs ``u = [z_road (m), dz_road (m/s), F_cargo (N)]`` as transferred: the recorded road outputs (no
  inputs, no feedthrough) and ``F_cargo(t_k)`` = the *stale* ``cargo.F_platform(t_k)``, the coupling value read
  before the cargo's inputs of t_k are set.

Row 0 (after initialization, every input settled) is the same reading for all hosts and is kept as recorded.
"""

from __future__ import annotations

from typing import Dict, Set, Tuple

import numpy as np

from ..errors import UserInputError
from ..master import Algorithm, SimulationResult
from ..physics.cargo_vertical import CargoVertical
from ..physics.suspension import QuarterVehicle
from ..ssp import FlatSystem
from .common import cargo_setup, vehicle_params

A_PLATFORM_ROW = 5  # QuarterVehicle output order: the state (4), tire acceleration, platform acceleration
#: What :func:`stale_feedthrough` reads from our run (besides the outputs it rebuilds, which it passes on).
STALE_REBUILD_NEEDS: Tuple[str, ...] = ("road.z", "road.dz", "vehicle.z_platform", "vehicle.v_platform",
                                        "vehicle.a_platform", "cargo.z_cargo", "cargo.v_cargo")
#: Note of a row that compares a stale-recording host with our rows made stale.
STALE_NOTE = ("feedthrough output: {tool} records it right after doStep (inputs of t_(k-1) still set), our row "
              "holds it after the inputs of t_k are set; compared with our row rebuilt as stale from our states "
              "(verification.feedthrough)")
#: Note of a row that compares an after-input host (ecos) with our raw row of a feedthrough output.
AFTER_INPUT_NOTE = ("feedthrough output: {tool} records it after the connection transfer (inputs of t_k), as our "
                    "master does; compared with our raw row")


def feedthrough_outputs(system: FlatSystem) -> Set[str]:
    """``component.variable`` of every output whose ModelStructure declares a dependency on an input (or, with
    no dependency list, on everything)."""
    from fmpy import read_model_description

    names = set()
    for comp in system.components:
        md = read_model_description(str(comp.fmu_path))
        for unknown in md.outputs:
            deps = unknown.dependencies
            if deps is None or any(d.causality == "input" for d in deps):
                names.add(f"{comp.name}.{unknown.variable.name}")
    return names


def stale_feedthrough(system: FlatSystem, ours: SimulationResult) -> Dict[str, np.ndarray]:
    """Our Jacobi rows of the cargo's and the vehicle's feedthrough outputs, rebuilt as read before the inputs of
    t_k are set (module doc): ``cargo.F_platform`` (N), ``cargo.tension_1..6`` (N), ``cargo.length_1..6`` (m),
    ``cargo.tension_max`` (N), ``cargo.utilization`` (1), ``vehicle.a_platform`` (m/s^2), each as long as ``ours``.

    ``ours`` must be a Jacobi run (Gauss-Seidel feeds the cargo the vehicle's values of t_k) that records
    :data:`STALE_REBUILD_NEEDS`; the rebuilt outputs need not be recorded themselves except ``vehicle.a_platform``.
    """
    if ours.algorithm != Algorithm.JACOBI.value:
        raise UserInputError(f"stale_feedthrough: needs a Jacobi run, got algorithm {ours.algorithm!r}")
    missing = [name for name in STALE_REBUILD_NEEDS if name not in ours.names]
    if missing:
        raise UserInputError(f"stale_feedthrough: the run does not record {', '.join(missing)} "
                             f"(needed: {', '.join(STALE_REBUILD_NEEDS)})")
    cargo = CargoVertical(cargo_setup(system).params)
    zc, vc = ours.column("cargo.z_cargo"), ours.column("cargo.v_cargo")
    zp, vp = ours.column("vehicle.z_platform"), ours.column("vehicle.v_platform")
    n = zc.size
    names = ["cargo.F_platform", "cargo.tension_max", "cargo.utilization"]
    names += [f"cargo.{kind}_{i}" for kind in ("tension", "length") for i in range(1, 7)]
    out: Dict[str, np.ndarray] = {name: np.empty(n) for name in names}
    for k in range(n):
        j = max(k - 1, 0)  # row 0: the settled inputs of t_0 (as recorded)
        o = cargo.outputs(np.array([zc[k], vc[k]]), zp[j], vp[j])
        out["cargo.F_platform"][k] = o.force_on_platform_N
        out["cargo.tension_max"][k] = o.max_tension_N
        out["cargo.utilization"][k] = o.max_tension_ratio
        for i in range(6):
            out[f"cargo.tension_{i + 1}"][k] = o.tensions_N[i]
            out[f"cargo.length_{i + 1}"][k] = o.lengths_m[i]
    _, _, _, d = QuarterVehicle(vehicle_params(system)).state_space()
    u = np.column_stack([ours.column("road.z"), ours.column("road.dz"), out["cargo.F_platform"]])
    a = ours.column("vehicle.a_platform").copy()
    a[1:] -= (u[1:] - u[:-1]) @ d[A_PLATFORM_ROW]
    out["vehicle.a_platform"] = a
    return out
