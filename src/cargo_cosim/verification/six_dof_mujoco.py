"""Issue 17 in the verify report: the CargoSecuring6DOF FMU against the same cargo rebuilt in MuJoCo.

The FMU runs alone in FMPy (``fmpy.simulate_fmu``, 1 ms steps, inputs from a table on the grid, held over each
step) with the parameters of the system's ``braking-0p8g-6dof`` variant (falling back to ``braking-0.8g-6dof``);
:mod:`.mujoco_cargo` builds the MuJoCo cargo from the same values (``params_from_fmu``: the FMU's own start
values, overridden by the variant's bindings, turned into a ``Cargo6DofParams`` as the FMU's ``setup`` does) and
holds the same load over each 1 ms (MuJoCo steps of 0.1 ms). MuJoCo starts from the nominal pose (bottom face at
deck height) and settles for 0.3 s (contact damping raised) and 0.2 s before each case; the FMU starts at its
static equilibrium.

Cases (``CASES``): rest; a slow (1.5 m/s^3 from 0.9 a*) and a fast (15 m/s^3 from rest) braking ramp to 1.08 a*
(a* = the FMU's ``a_sliding_longitudinal``); a steady 0.8 g braking and a steady 0.5 g left turn (ramped in over
0.2 s, held). Rows and tolerances (issue 17):

* rope tensions and the deck's total normal force at rest: relative 1e-4;
* the sliding onset of each ramp (first output with ``sliding``; MuJoCo: every contact at its friction cone) against
  MuJoCo's: relative 0.5 %; and the FMU's onset against a*: 0.5 %;
* sliding displacement after the onset (bottom-face centre at the end of the ramp minus at the FMU's onset): 5 %;
* each rope's tension change between rest and the end of the steady braking / cornering: 5 % or 5 N, and
  neither engine flags sliding there.

What differs between the engines by construction: MuJoCo's stick is rigid (noslip), the FMU's has the stick
springs' elastic pre-sliding displacement (``cargo6dof_contact``, 2.35 um at 0.8 g), which hands the ropes a few
newtons more; MuJoCo's contact points are the corners' midpoints between box and plane (0.04 mm higher).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Dict, List, Optional, Tuple

import numpy as np

from ..physics.cargo6dof_params import Cargo6DofParams, PlatformVertical
from ..physics.ropes import RopeParams, strength_N
from ..physics.securing_geometry import SecuringGeometry
from . import progress
from .rows import CheckRow, abs_row, rel_row, status_row

CHECK = "six-dof-mujoco"
VARIANTS = ("braking-0p8g-6dof", "braking-0.8g-6dof")
STEP_S = 1e-3
SETTLE_S = 0.3
REST_TOL = 1e-4
ONSET_TOL = 0.005
SLIDE_TOL = 0.05
TENSION_REL_TOL, TENSION_ABS_TOL_N = 0.05, 5.0
N_ROPES = 6
FMU_OUTPUTS = tuple(f"tension_{i}" for i in range(1, N_ROPES + 1)) + (
    "normal_force_total", "sliding_distance", "sliding", "x", "y")


def params_from_fmu(fmu_path: Path, start_values: Dict[str, float]) -> Cargo6DofParams:
    """The ``Cargo6DofParams`` that CargoSecuring6DOF's ``setup`` builds from its variables: the FMU's start
    values (modelDescription) with ``start_values`` (the system's bindings) on top."""
    from fmpy import read_model_description

    values = {}
    for v in read_model_description(str(fmu_path)).modelVariables:
        if v.causality == "parameter" and v.start is not None:
            values[v.name] = float(v.start) if v.type == "Real" else int(v.start)
    values.update({k: float(v) for k, v in start_values.items()})
    geometry = SecuringGeometry(values["cargo_length"], values["cargo_width"], values["cargo_height"],
                                values["gap_x"], values["gap_y"])
    rope = RopeParams(values["E_rope"], values["A_rope"], values["pretension_strain"], values["c_rope"])
    return Cargo6DofParams(
        m_cargo_kg=values["m_cargo"], geometry=geometry, rope=rope, g_m_per_s2=values["g"],
        contact_stiffness_N_per_m=values["contact_stiffness"], contact_damping_ratio=values["contact_damping"],
        contact_points_x=int(values["contact_points_x"]), contact_points_y=int(values["contact_points_y"]),
        friction_coefficient=values["mu"], stick_stiffness_N_per_m=values["stick_stiffness"],
        stick_damping_ratio=values["stick_damping"], lift_threshold_m=values["lift_threshold"],
        rope_strength_N=strength_N(values["nominal_load"], values["k_p"], values["k_r"], values["g"]),
        max_substep_s=values["max_substep"], platform_vertical=PlatformVertical(int(values["platform_vertical"])))


@dataclass(frozen=True)
class Case:
    """One load history: ``a_longitudinal(t)``, ``a_lateral(t)`` (m/s^2) over [0, duration_s]."""

    name: str
    description: str
    duration_s: float
    a_longitudinal: Callable[[np.ndarray], np.ndarray]
    a_lateral: Callable[[np.ndarray], np.ndarray] = lambda t: np.zeros_like(t)
    ramp: bool = False


def cases(a_star: float, quick: bool = False) -> Tuple[Case, ...]:
    """The five cases for the onset ``a_star`` (quick: shorter holds, same ramps)."""
    end = 1.08 * a_star
    slow_start, slow_rate, fast_rate = 0.9 * a_star, 1.5, 15.0
    pre = 0.2  # the slow ramp's start level: ramped in over 0.1 s, held 0.1 s
    hold = 0.5 if quick else 1.8

    def slow(t):
        return -np.where(t < pre, slow_start * np.minimum(t / 0.1, 1.0), slow_start + slow_rate * (t - pre))

    def steady(level):
        return lambda t: level * np.minimum(t / 0.2, 1.0)

    return (
        Case("rest", "at rest, no load", 0.2 if quick else 0.5, lambda t: np.zeros_like(t)),
        Case("slow ramp", f"braking {slow_rate:g} m/s3 from 0.9 a*", pre + (end - slow_start) / slow_rate, slow,
             ramp=True),
        Case("fast ramp", f"braking {fast_rate:g} m/s3 from rest", end / fast_rate, lambda t: -fast_rate * t,
             ramp=True),
        Case("braking 0.8 g", "braking 0.8 g (ramped in over 0.2 s)", 0.2 + hold, steady(-0.8 * 9.81)),
        Case("cornering 0.5 g", "left turn 0.5 g (ramped in over 0.2 s)", 0.2 + hold, lambda t: np.zeros_like(t),
             steady(0.5 * 9.81)),
    )


@dataclass
class Run:
    """One engine's record of one case, on the 1 ms grid."""

    t_s: np.ndarray
    a_longitudinal: np.ndarray
    a_lateral: np.ndarray
    tensions_N: np.ndarray  # (n, 6)
    normal_total_N: np.ndarray
    sliding_distance_m: np.ndarray  # bottom-face centre, horizontal
    x_m: np.ndarray  # O' forward
    sliding: np.ndarray  # bool


def _grid(case: Case) -> np.ndarray:
    return STEP_S * np.arange(int(round(case.duration_s / STEP_S)) + 1)


def run_fmu(fmu_path: Path, start_values: Dict[str, float], case: Case) -> Run:
    from fmpy import simulate_fmu

    t = _grid(case)
    # every input in the table (the unused ones 0), so FMPy does not warn about missing inputs
    names = ("a_longitudinal", "a_lateral", "z_platform", "v_platform", "a_platform", "pitch_platform",
             "roll_platform")
    table = np.zeros(t.size, dtype=[("time", np.float64)] + [(n, np.float64) for n in names])
    table["time"], table["a_longitudinal"], table["a_lateral"] = t, case.a_longitudinal(t), case.a_lateral(t)
    res = simulate_fmu(str(fmu_path), start_time=0.0, stop_time=float(t[-1]), step_size=STEP_S,
                       output_interval=STEP_S, start_values=dict(start_values), input=table,
                       output=list(FMU_OUTPUTS), apply_default_start_values=False)
    k = np.rint(res["time"] / STEP_S).astype(int)
    return Run(res["time"], case.a_longitudinal(t)[k], case.a_lateral(t)[k],
               np.column_stack([res[f"tension_{i}"] for i in range(1, N_ROPES + 1)]), res["normal_force_total"],
               res["sliding_distance"], res["x"], res["sliding"].astype(bool))


def run_mujoco(cargo, case: Case) -> Run:
    """The MuJoCo cargo (:class:`.mujoco_cargo.MujocoCargo`) from the nominal pose, settled, then the case."""
    p = cargo.params
    com = p.geometry.nominal_position_m + np.array([0.0, 0.0, -0.5 * p.geometry.cargo_height_m])
    cargo.reset(com, np.array([1.0, 0.0, 0.0, 0.0]))
    cargo.set_load()
    cargo.settle(SETTLE_S)
    cargo.step(0.2)
    t = _grid(case)
    ax, ay = case.a_longitudinal(t), case.a_lateral(t)
    tensions, normal, slide, x, sliding = [], [], [], [], []

    def record():
        state = cargo.contact_state()
        tensions.append(cargo.tensions_N())
        normal.append(float(state.normal_N.sum()))
        slide.append(cargo.bottom_displacement_m())
        x.append(float(cargo.origin_displacement_m()[0]))
        sliding.append(state.sliding)

    record()
    for k in range(t.size - 1):
        cargo.set_load(float(ax[k]), float(ay[k]))
        cargo.step(STEP_S)
        record()
    return Run(t, ax, ay, np.array(tensions), np.array(normal), np.array(slide), np.array(x), np.array(sliding))


def _onset(run: Run) -> Optional[Tuple[int, float]]:
    hits = np.flatnonzero(run.sliding)
    if hits.size == 0:
        return None
    k = int(hits[0])
    return k, abs(float(run.a_longitudinal[k]))


@dataclass
class Comparison:
    rows: List[CheckRow] = field(default_factory=list)
    runs: Dict[str, Tuple[Run, Run]] = field(default_factory=dict)  # case -> (FMU, MuJoCo)
    a_star: float = math.nan
    details: List[str] = field(default_factory=list)


def _tool(cargo) -> str:
    import mujoco

    return f"MuJoCo {mujoco.__version__} vs FMU (FMPy)"


def compare(ssp_path: Path, quick: bool = False, only: Optional[Tuple[str, ...]] = None) -> Comparison:
    """Run every case (or those named in ``only``; "rest" always, it is the reference of the tension changes) in
    both engines and build the rows (module docstring)."""
    from ..ssp import load_system
    from .mujoco_cargo import MujocoCargo

    flat, last_error = None, None
    for variant in VARIANTS:
        try:
            flat = load_system(ssp_path, variant=variant)
            break
        except Exception as exc:  # noqa: BLE001 - try the old variant name
            last_error = exc
    if flat is None:
        raise last_error
    component = flat.component("cargo")
    fmu, start = component.fmu_path, dict(component.start_values)
    params = params_from_fmu(fmu, start)
    cargo = MujocoCargo(params)
    tool = _tool(cargo)
    from ..physics.cargo6dof_analysis import sliding_onset_acceleration_m_per_s2
    from ..physics.cargo6dof_model import Cargo6Dof

    a_star = sliding_onset_acceleration_m_per_s2(Cargo6Dof(params), np.array([-1.0, 0.0, 0.0]))
    out = Comparison(a_star=a_star)
    out.details.append(
        f"Parameters of the {variant} variant's cargo ({fmu.name}): m = {params.m_cargo_kg:g} kg, mu = "
        f"{params.friction_coefficient:g}, g = {params.g_m_per_s2:g} m/s2, deck k = "
        f"{params.contact_stiffness_N_per_m:.3g} N/m, stick k_t = {params.stick_stiffness_N_per_m:.3g} N/m; "
        f"a* = {a_star:.4f} m/s2. MuJoCo solref scale "
        f"{cargo.contact_scale:.6g} (calibrated: each corner {params.contact_stiffness_N_per_m / 4:.4g} N/m).")
    rest = None
    for case in cases(a_star, quick):
        if only is not None and case.name != "rest" and case.name not in only:
            continue
        with progress.step(f"FMPy simulate_fmu {fmu.name}: {case.name}"):
            fmu_run = run_fmu(fmu, start, case)
        with progress.step(f"MuJoCo: {case.name}"):
            mj_run = run_mujoco(cargo, case)
        out.runs[case.name] = (fmu_run, mj_run)
        if case.name == "rest":
            rest = (fmu_run.tensions_N[-1], mj_run.tensions_N[-1])
            for i in range(N_ROPES):
                out.rows.append(rel_row(CHECK, tool, f"rest: tension_{i + 1}", fmu_run.tensions_N[-1, i],
                                        mj_run.tensions_N[-1, i], REST_TOL, "N", "issue 17: 1e-4"))
            out.rows.append(rel_row(CHECK, tool, "rest: deck normal force", fmu_run.normal_total_N[-1],
                                    mj_run.normal_total_N[-1], REST_TOL, "N", "issue 17: 1e-4"))
        elif case.ramp:
            out.rows += _ramp_rows(case, fmu_run, mj_run, a_star, tool)
        else:
            out.rows += _steady_rows(case, fmu_run, mj_run, rest, tool)
    return out


def _ramp_rows(case: Case, fmu_run: Run, mj_run: Run, a_star: float, tool: str) -> List[CheckRow]:
    rows = []
    fmu_on, mj_on = _onset(fmu_run), _onset(mj_run)
    if fmu_on is None or mj_on is None:
        return [status_row(CHECK, tool, f"{case.name}: both engines slide", False,
                           f"FMU onset {fmu_on}, MuJoCo onset {mj_on} (none = no sliding up to 1.08 a*)")]
    onset = f"{case.name}: sliding onset (braking deceleration)"
    rows.append(rel_row(CHECK, tool, onset, fmu_on[1], mj_on[1], ONSET_TOL, "m/s2",
                        f"{case.description}; MuJoCo: every contact at its cone; issue 17: 0.5 %"))
    rows.append(rel_row(CHECK, "FMU vs a_sliding_longitudinal", onset, fmu_on[1],
                        a_star, ONSET_TOL, "m/s2", "mu N / m - H / m, issue 17: 0.5 %"))
    k = fmu_on[0]
    slide_fmu = float(fmu_run.sliding_distance_m[-1] - fmu_run.sliding_distance_m[k])
    slide_mj = float(mj_run.sliding_distance_m[-1] - mj_run.sliding_distance_m[k])
    rows.append(rel_row(CHECK, tool, f"{case.name}: sliding displacement after the onset", slide_fmu, slide_mj,
                        SLIDE_TOL, "m", f"bottom-face centre from |a_x| = {fmu_on[1]:.3f} to "
                        f"{abs(fmu_run.a_longitudinal[-1]):.3f} m/s2; issue 17: 5 %"))
    return rows


def _steady_rows(case: Case, fmu_run: Run, mj_run: Run, rest, tool: str) -> List[CheckRow]:
    rows = []
    for i in range(N_ROPES):
        d_fmu = float(fmu_run.tensions_N[-1, i] - rest[0][i])
        d_mj = float(mj_run.tensions_N[-1, i] - rest[1][i])
        tol = max(TENSION_ABS_TOL_N, TENSION_REL_TOL * abs(d_mj))
        rows.append(abs_row(CHECK, tool, f"{case.name}: tension_{i + 1} change from rest", d_fmu, d_mj, tol, "N",
                            "issue 17: 5 % or 5 N"))
    slid = bool(np.any(fmu_run.sliding)) or bool(np.any(mj_run.sliding))
    rows.append(status_row(CHECK, tool, f"{case.name}: held (no sliding in either engine)", not slid,
                           f"FMU sliding distance {1e6 * float(fmu_run.sliding_distance_m[-1]):.3g} um, MuJoCo "
                           f"{1e6 * float(mj_run.sliding_distance_m[-1]):.3g} um"))
    return rows


__all__ = ["VARIANTS", "params_from_fmu", "Case", "cases", "Run", "run_fmu", "run_mujoco", "Comparison", "compare"]
