"""The monolithic solution as a runner: the same equations in one pure-Python classical RK4 at the macro step.

State ``x = [z_tire, v_tire, z_platform, v_platform, z_cargo, v_cargo]`` (m, m/s), about static equilibrium::

    [z_tire .. v_platform]' = A x_v + B [z_road, dz_road, F_cargo]     (QuarterVehicle.state_space(), Eq. 13 rows 1-2)
    m3 z_cargo''            = F = -(k3 z_rel + c3 v_rel),  F_cargo = -F   (Eq. 13 row 3, RECIPROCAL coupling)

The road is the road component's own filtered white noise (same class, speed, seed), sampled on its 1 ms grid
before the loop and linear in between, as the road FMU evaluates it; with h a whole multiple of that grid the
RK4 stages read z_road at t_k, t_k + h/2, t_k + h by interpolation and dz_road as the segment's slope (the
runner steps at the road's grid, h = 1 ms, where the road is linear over each step). The right
hand side is generated as scalar Python (zero coefficients dropped) from the vehicle's matrices, so the loop is
what a hand-written monolithic simulator in Python would be. Records the six states at every step into
preallocated lists. Only the EQUIVALENT securing law (linear k3/c3, the class-E set's) is inlined; for ROPES the
force law of ``physics.cargo_vertical`` is called per stage.
"""

from __future__ import annotations

import time
from typing import Dict, List

from bench_common import Case, Measurement, load


def _rhs_source(A, B) -> List[str]:
    """Lines computing d0..d3 (vehicle) from x0..x3, zr, dzr, fc (the force on the platform)."""
    inputs = ("zr", "dzr", "fc")
    lines = []
    for i in range(4):
        terms = [f"{A[i][j]!r} * x{j}" for j in range(4) if A[i][j] != 0.0]
        terms += [f"{B[i][j]!r} * {inputs[j]}" for j in range(3) if B[i][j] != 0.0]
        lines.append(f"d{i} = " + (" + ".join(terms) if terms else "0.0"))
    return lines


def build_rk4(system, case: Case):
    """(loop, road samples z_j on the step grid); ``loop(n, h, z_grid, rec)`` -> final state, rec[k] = x(t_k+1)."""
    from cargo_cosim.physics.cargo_vertical import StiffnessModel, securing_force_on_cargo_N
    from cargo_cosim.physics.suspension import QuarterVehicle
    from cargo_cosim.verification.common import cargo_setup, vehicle_params
    from cargo_cosim.verification.monolithic import noise_road

    road = noise_road(system)
    setup = cargo_setup(system)
    A, B, _, _ = QuarterVehicle(vehicle_params(system)).state_space()
    A, B = A.tolist(), B.tolist()
    if abs(road.dt_internal_s - case.step_size_s) > 1e-12:
        raise ValueError(f"RK4 runner: step {case.step_size_s} s must be the road grid {road.dt_internal_s} s")
    _, z_grid = road.sample_profile(case.stop_time_s + 2 * case.step_size_s)
    p = setup.params
    m3 = float(p.m_cargo_kg)
    if p.stiffness_model is StiffnessModel.EQUIVALENT:
        force = [f"F = -({float(p.k_securing_N_per_m)!r} * (x4 - x2) + {float(p.c_securing_Ns_per_m)!r} * (x5 - x3))"]
        ns: Dict[str, object] = {}
    else:
        force = ["F = law(p, x4 - x2, x5 - x3)"]
        ns = {"law": securing_force_on_cargo_N, "p": p}
    rhs = [*force, "fc = -F", *_rhs_source(A, B), "d4 = x5", f"d5 = F * {1.0 / m3!r}"]

    def stage(prefix: str, xs: List[str]) -> List[str]:
        out = [f"x{i} = {xs[i]}" for i in range(6)] + rhs
        return out + [f"{prefix}{i} = d{i}" for i in range(6)]

    body = ["def loop(n, h, zg, rec):",
            "    s0 = s1 = s2 = s3 = s4 = s5 = 0.0",
            "    inv_h = 1.0 / h",
            "    for k in range(n):"]
    inner: List[str] = ["za = zg[k]", "zb = zg[k + 1]", "zm = 0.5 * (za + zb)", "dz1 = dz2 = dz3 = (zb - za) * inv_h"]
    inner += ["zr = za", "dzr = dz1"] + stage("a", [f"s{i}" for i in range(6)])
    inner += ["zr = zm", "dzr = dz2"] + stage("b", [f"s{i} + 0.5 * h * a{i}" for i in range(6)])
    inner += stage("c", [f"s{i} + 0.5 * h * b{i}" for i in range(6)])
    inner += ["zr = zb", "dzr = dz3"] + stage("e", [f"s{i} + h * c{i}" for i in range(6)])
    inner += [f"s{i} = s{i} + h / 6.0 * (a{i} + 2.0 * (b{i} + c{i}) + e{i})" for i in range(6)]
    inner += ["r = rec[k]", "r[0] = s0; r[1] = s1; r[2] = s2; r[3] = s3; r[4] = s4; r[5] = s5"]
    body += ["        " + line for line in inner]
    body += ["    return s0, s1, s2, s3, s4, s5"]
    exec(compile("\n".join(body), "<rk4 loop>", "exec"), ns)  # noqa: S102 - generated from the model's matrices
    return ns["loop"], z_grid.tolist()


def run_rk4(case: Case) -> Measurement:
    started = time.perf_counter()
    system = load(case)
    loop, z_grid = build_rk4(system, case)
    n = case.n_steps
    rec = [[0.0] * 6 for _ in range(n)]
    t0, c0 = time.perf_counter(), time.process_time()
    final = loop(n, case.step_size_s, z_grid, rec)
    loop_s, loop_cpu_s = time.perf_counter() - t0, time.process_time() - c0
    names = ("vehicle.z_tire", "vehicle.v_tire", "vehicle.z_platform", "vehicle.v_platform", "cargo.z_cargo",
             "cargo.v_cargo")
    return Measurement(runner="", n_steps=n, loop_s=loop_s, total_s=time.perf_counter() - started,
                       loop_cpu_s=loop_cpu_s, final=dict(zip(names, final)))
