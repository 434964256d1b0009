"""Figures of the 6-DOF cargo model for the verification report: the cargo's pose and the rope tensions during a
braking manoeuvre (issue 7; the ``braking-0p8g-6dof`` variant, EN 12195-1 c_x = 0.8).

The paper's Figs. 14-16 equivalents of the 6-DOF model need no new function: pass the ``class-E-60kmh-6dof``
variant's ``vehicle.z_platform``, ``cargo.z_cargo``, ``cargo.tension_2``/``tension_5`` and ``cargo.kinetic_energy``
(m3 v^2 / 2, Eq. 27's cargo term) to :func:`cargo_cosim.report.figures.class_e_figures` with ``model="6-DOF"``.

:func:`braking_figure` draws on plain arrays, five panels over a shared time axis:

1. the manoeuvre: vehicle acceleration a_x (m/s^2, negative = braking) with the model's sliding-onset deceleration
   (friction + the ropes' downward pull) and the EN 12195-1 c_x g line;
2. the pose of the cargo frame O' relative to the platform: x, z displacement (mm) and the pitch (mrad), and the
   sliding distance of the bottom face (mm);
3. the six rope tensions (kN) with the strength S_p (Eq. 11), the EN 12195-1 required tension (Eq. 12) and the
   pretension (Eq. 10);
4. the change of each rope's tension since the first time (N), on its own scale;
5. the deck's normal forces at the four bottom corners (kN): braking shifts the load onto the front corners, a corner
   at 0 has lifted off.

:func:`braking_figure_from_columns` picks those arrays out of a run's columns (``"cargo.tension_1"`` ...), as
``run_ssp`` records them. :func:`six_dof_figures` runs the two variants of a packed system with the master and
writes all four figures (what ``cargo-cosim verify`` needs from this model). :func:`engines_figure` draws the
comparison with MuJoCo (issue 17): each rope's tension change and the sliding displacement against the braking
deceleration, both engines, on the slow and the fast ramp. Matplotlib through ``Figure`` + the Agg canvas (no
pyplot state).
"""

from __future__ import annotations

from pathlib import Path
from typing import Dict, Mapping, Optional, Union

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

DPI = 120
SIZE_IN = (9.0, 12.0)
MM_PER_M = 1e3
MRAD_PER_RAD = 1e3
KN_PER_N = 1e-3
G_EN12195_M_PER_S2 = 9.81
N_ROPES = 6
CORNER_LABELS = ("front left", "rear left", "rear right", "front right")


def _as_series(t: np.ndarray, name: str, values, columns: Optional[int] = None) -> np.ndarray:
    arr = np.asarray(values, dtype=float)
    shape = t.shape if columns is None else (t.size, columns)
    if arr.shape != shape:
        raise ValueError(f"{name} has shape {arr.shape}, expected {shape} (one row per time of t_s)")
    return arr


def braking_figure(
    path: Path,
    t_s: np.ndarray,
    a_longitudinal_m_per_s2: np.ndarray,
    displacement_m: np.ndarray,
    pitch_rad: np.ndarray,
    sliding_distance_m: np.ndarray,
    tensions_N: np.ndarray,
    corner_normal_N: np.ndarray,
    strength_N: float,
    required_tension_N: Optional[float] = None,
    pretension_N: Optional[float] = None,
    a_sliding_m_per_s2: Optional[float] = None,
    source: str = "",
) -> Path:
    """Write the braking figure (module docstring) to ``path`` (.png/.pdf/.svg) and return the path.

    Shapes: ``t_s`` (n,), ``displacement_m`` (n, 3) = x, y, z of O', ``tensions_N`` (n, 6), ``corner_normal_N``
    (n, 4) in the order front left, rear left, rear right, front right; the other series (n,).
    """
    t = np.asarray(t_s, dtype=float)
    if t.ndim != 1 or t.size < 2:
        raise ValueError(f"t_s must be a 1-D array of at least 2 times, got shape {t.shape}")
    a_x = _as_series(t, "a_longitudinal_m_per_s2", a_longitudinal_m_per_s2)
    disp = _as_series(t, "displacement_m", displacement_m, 3)
    pitch = _as_series(t, "pitch_rad", pitch_rad)
    slide = _as_series(t, "sliding_distance_m", sliding_distance_m)
    tensions = _as_series(t, "tensions_N", tensions_N, N_ROPES)
    normal = _as_series(t, "corner_normal_N", corner_normal_N, 4)
    if not strength_N > 0.0:
        raise ValueError(f"strength_N = {strength_N!r} must be > 0")

    fig = Figure(figsize=SIZE_IN, dpi=DPI, layout="constrained")
    FigureCanvasAgg(fig)
    ax_a, ax_p, ax_t, ax_d, ax_n = fig.subplots(5, 1, sharex=True, height_ratios=(2, 3, 3, 2, 2))
    suffix = f" ({source})" if source else ""
    fig.suptitle(f"6-DOF cargo during braking: pose and rope tensions{suffix}", fontsize=11)

    ax_a.plot(t, a_x, color="tab:blue", linewidth=1.0, label="vehicle a_x")
    ax_a.axhline(-0.8 * G_EN12195_M_PER_S2, color="tab:green", linewidth=0.9, linestyle="-.",
                 label="EN 12195-1 c_x g = -7.85 m/s^2")
    if a_sliding_m_per_s2 is not None:
        ax_a.axhline(-a_sliding_m_per_s2, color="tab:red", linewidth=0.9, linestyle="--",
                     label=f"sliding onset -{a_sliding_m_per_s2:.2f} m/s^2")
    ax_a.set_ylabel("a_x (m/s^2)")
    ax_a.legend(loc="lower left", fontsize=7)

    ax_p.plot(t, disp[:, 0] * MM_PER_M, color="tab:blue", linewidth=1.0, label="x (forward)")
    ax_p.plot(t, disp[:, 2] * MM_PER_M, color="tab:orange", linewidth=1.0, label="z (up)")
    ax_p.plot(t, slide * MM_PER_M, color="tab:red", linewidth=1.0, linestyle="--", label="sliding distance")
    ax_p.set_ylabel("displacement (mm)")
    twin = ax_p.twinx()
    twin.plot(t, pitch * MRAD_PER_RAD, color="tab:purple", linewidth=0.9, linestyle=":", label="pitch")
    twin.set_ylabel("pitch (mrad, + nose down)")
    handles = ax_p.get_legend_handles_labels()
    more = twin.get_legend_handles_labels()
    ax_p.legend(handles[0] + more[0], handles[1] + more[1], loc="upper left", fontsize=7)

    colors = ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown")
    for i in range(N_ROPES):
        ax_t.plot(t, tensions[:, i] * KN_PER_N, color=colors[i], linewidth=0.9, label=f"rope {i + 1}")
    ax_t.axhline(strength_N * KN_PER_N, color="red", linewidth=1.2,
                 label=f"strength S_p (Eq. 11) = {strength_N * KN_PER_N:.2f} kN")
    if required_tension_N:
        ax_t.axhline(required_tension_N * KN_PER_N, color="tab:green", linewidth=1.0, linestyle="-.",
                     label=f"EN 12195-1 required (Eq. 12) = {required_tension_N * KN_PER_N:.2f} kN")
    if pretension_N:
        ax_t.axhline(pretension_N * KN_PER_N, color="0.4", linewidth=0.8, linestyle=":",
                     label=f"pretension (Eq. 10) = {pretension_N * KN_PER_N:.2f} kN")
    ax_t.set_ylabel("rope tension (kN)")
    ax_t.legend(loc="lower left", fontsize=7, ncol=3)

    for i in range(N_ROPES):  # the changes are small against the pretension: show them on their own scale
        ax_d.plot(t, tensions[:, i] - tensions[0, i], color=colors[i], linewidth=0.9, label=f"rope {i + 1}")
    ax_d.set_ylabel("T - T(t0) (N)")
    ax_d.legend(loc="upper left", fontsize=7, ncol=6)

    for j in range(4):
        ax_n.plot(t, normal[:, j] * KN_PER_N, linewidth=0.9, label=CORNER_LABELS[j])
    ax_n.set_ylabel("corner normal force (kN)")
    ax_n.set_xlabel("time t (s)")
    ax_n.legend(loc="upper left", fontsize=7, ncol=4)
    for ax in (ax_a, ax_p, ax_t, ax_d, ax_n):
        ax.grid(True, alpha=0.3)
        ax.set_xlim(t[0], t[-1])
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=DPI)
    return path


def braking_figure_from_columns(
    path: Path,
    t_s: np.ndarray,
    columns: Mapping[str, np.ndarray],
    snapshot: Mapping[str, float],
    component: str = "cargo",
    manoeuvre: str = "manoeuvre",
    source: str = "",
) -> Path:
    """:func:`braking_figure` from recorded columns (``"<component>.<variable>"``) and the calculated parameters
    (``snapshot``: ``<component>.strength``, ``.required_tension``, ``.pretension``, ``.a_sliding_longitudinal``)."""

    def col(name: str) -> np.ndarray:
        try:
            return np.asarray(columns[name], dtype=float)
        except KeyError:
            raise KeyError(f"braking figure: column {name!r} was not recorded (have {sorted(columns)[:8]} ...)") \
                from None

    c = component
    a_name = f"{manoeuvre}.a_longitudinal" if f"{manoeuvre}.a_longitudinal" in columns else f"{c}.a_longitudinal"
    strength = snapshot.get(f"{c}.strength")
    if strength is None:
        raise KeyError(f"braking figure: {c}.strength not in the snapshot of calculated parameters")
    return braking_figure(
        path, t_s, col(a_name), np.column_stack([col(f"{c}.{n}") for n in ("x", "y", "z")]), col(f"{c}.pitch"),
        col(f"{c}.sliding_distance"), np.column_stack([col(f"{c}.tension_{i}") for i in range(1, N_ROPES + 1)]),
        np.column_stack([col(f"{c}.normal_force_{j}") for j in range(1, 5)]), float(strength),
        snapshot.get(f"{c}.required_tension"), snapshot.get(f"{c}.pretension"),
        snapshot.get(f"{c}.a_sliding_longitudinal"), source)


CLASS_E_VARIANT = "class-E-60kmh-6dof"
BRAKING_VARIANT = "braking-0p8g-6dof"
_CARGO_RECORD = ("z_cargo", "tension_2", "tension_5", "kinetic_energy", "x", "y", "z", "pitch", "sliding_distance") \
    + tuple(f"tension_{i}" for i in (1, 3, 4, 6)) + tuple(f"normal_force_{j}" for j in range(1, 5))
_CARGO_SNAPSHOT = ("strength", "required_tension", "pretension", "a_sliding_longitudinal")


def _run_variant(system: Union[str, Path], variant: str, stop_time_s: Optional[float], output_interval_s: float,
                 record: tuple):
    from ..errors import SimulationError
    from ..master import SimulationSettings, simulate
    from ..ssp import load_system

    flat = load_system(system, variant=variant)
    settings = SimulationSettings(stop_time_s=stop_time_s, output_interval_s=output_interval_s, record=record,
                                  snapshot=tuple(f"cargo.{p}" for p in _CARGO_SNAPSHOT))
    result = simulate(flat, settings)
    if result.error is not None:
        raise SimulationError(f"variant {variant}: {result.error}")
    return result, {n: result.values[:, j] for j, n in enumerate(result.names)}


def six_dof_figures(system: Union[str, Path], out_dir: Path, class_e_stop_time_s: Optional[float] = None,
                    braking_stop_time_s: Optional[float] = None, output_interval_s: float = 0.005) -> Dict[str, Path]:
    """Run the ``class-E-60kmh-6dof`` and ``braking-0p8g-6dof`` variants of ``system`` (a packed .ssp or folder)
    and write the paper's Figs. 14-16 equivalents of the 6-DOF model (``fig14``..``fig16``, by
    :func:`cargo_cosim.report.figures.class_e_figures` with ``model="6-DOF"``) and the braking figure
    (``braking``) into ``out_dir``. Stop times default to the variants' (10 s and 4.5 s; the 6-DOF FMU needs
    ~5-10 s of wall time per simulated second). Raises SimulationError if a run fails."""
    from .figures import class_e_figures

    out = Path(out_dir)
    cargo = tuple(f"cargo.{n}" for n in _CARGO_RECORD)
    result, col = _run_variant(system, CLASS_E_VARIANT, class_e_stop_time_s, output_interval_s,
                               ("vehicle.z_platform",) + cargo)
    snap = result.snapshot
    paths = dict(class_e_figures(out, result.time_s, col["vehicle.z_platform"], col["cargo.z_cargo"],
                                 col["cargo.tension_2"], col["cargo.tension_5"], col["cargo.kinetic_energy"],
                                 snap["cargo.strength"], snap["cargo.required_tension"], snap.get("cargo.pretension"),
                                 "6-DOF", CLASS_E_VARIANT))
    result, col = _run_variant(system, BRAKING_VARIANT, braking_stop_time_s, output_interval_s,
                               ("manoeuvre.a_longitudinal",) + cargo)
    paths["braking"] = braking_figure_from_columns(out / "braking_6dof_pose_tensions.png", result.time_s, col,
                                                   result.snapshot, source=BRAKING_VARIANT)
    return paths


def engines_figure(path: Path, ramps: Mapping[str, Mapping[str, Mapping[str, np.ndarray]]], a_star_m_per_s2: float,
                   source: str = "") -> Path:
    """Tensions and slip against the braking deceleration for two engines (issue 17).

    ``ramps``: ramp name -> engine name -> series ``{"a": |a_x| (n,), "tensions": (n, 6) N, "slide": (n,) m}``
    (the first sample is the reference for the tension change). Two panels per ramp: the six ropes' tension change
    (N) and the bottom face's sliding displacement (mm), against |a_x| (m/s^2), one line style per engine, with the
    friction limit a* marked."""
    names = list(ramps)
    if not names:
        raise ValueError("engines_figure: no ramps given")
    fig = Figure(figsize=(11.0, 4.0 * len(names)), dpi=DPI, layout="constrained")
    FigureCanvasAgg(fig)
    axes = np.atleast_2d(fig.subplots(len(names), 2))
    suffix = f" ({source})" if source else ""
    fig.suptitle(f"6-DOF cargo on braking ramps: FMU against MuJoCo{suffix}", fontsize=11)
    styles = ("-", "--", ":", "-.")
    colors = ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown")
    for row, name in enumerate(names):
        ax_t, ax_s = axes[row]
        for k, (engine, series) in enumerate(ramps[name].items()):
            a = np.asarray(series["a"], dtype=float)
            tensions = np.asarray(series["tensions"], dtype=float)
            if tensions.shape != (a.size, N_ROPES):
                raise ValueError(f"engines_figure: {name}/{engine} tensions have shape {tensions.shape}, expected "
                                 f"({a.size}, {N_ROPES})")
            for i in range(N_ROPES):
                ax_t.plot(a, tensions[:, i] - tensions[0, i], color=colors[i], linestyle=styles[k % 4],
                          linewidth=1.0, label=f"{engine} rope {i + 1}" if k == 0 or i == 0 else None)
            ax_s.plot(a, np.asarray(series["slide"], dtype=float) * MM_PER_M, linestyle=styles[k % 4],
                      linewidth=1.2, label=engine)
        for ax in (ax_t, ax_s):
            ax.axvline(a_star_m_per_s2, color="0.3", linewidth=0.8, linestyle=":",
                       label=f"a* = {a_star_m_per_s2:.3f} m/s^2")
            ax.grid(True, alpha=0.3)
            ax.set_xlabel("braking deceleration |a_x| (m/s^2)")
        ax_t.set_ylabel("T - T(start) (N)")
        ax_t.set_title(f"{name}: rope tension change", fontsize=9)
        ax_t.legend(loc="upper left", fontsize=6, ncol=2)
        ax_s.set_ylabel("sliding displacement (mm)")
        ax_s.set_title(f"{name}: slip of the bottom face", fontsize=9)
        ax_s.legend(loc="upper left", fontsize=7)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=DPI)
    return path


__all__ = ["braking_figure", "braking_figure_from_columns", "six_dof_figures", "engines_figure"]
