"""The verification report's figures, drawn on plain arrays (from a run_ssp result or a monolithic reference).

Paper equivalents (Zhang et al., Machines 2023, 11, 745):

* :func:`sine_response_figures` -> Fig. 7 (tire), Fig. 8 (platform), Fig. 9 (cargo), Fig. 10 (all three) and
  Fig. 12 (the Eq. 15 sine excitation), displacements in mm against time in s;
* :func:`class_e_figures` -> Fig. 14 (cargo and platform displacement), Fig. 15 (tension of ropes 2 and 5 with the
  rope strength, Eq. 11, and the EN 12195-1 required tension, Eq. 12), Fig. 16 (cargo kinetic energy, the m3 term
  of Eq. 27) under the class E road at 60 km/h, once per securing-stiffness model;
* :func:`road_psd_figure`: the road's estimated displacement PSD against the ISO 8608 class lines
  Gd(n) = Gd(n0) (n / n0)^-2, n0 = 0.1 cycles/m;
* :func:`convergence_figure`: error against the monolithic solution vs communication step, log-log, with the
  fitted order of each algorithm and an order-1 guide line.

Matplotlib is used through ``Figure`` + the Agg canvas (no pyplot state, no display needed). Every function
writes PNG files and returns their paths.
"""

from __future__ import annotations

from pathlib import Path
from typing import Dict, Mapping, Optional, Sequence, Tuple

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

DPI = 120
SIZE_IN = (8.0, 4.5)
MM_PER_M = 1e3
KN_PER_N = 1e-3
#: ISO 8608 geometric-mean Gd(n0) of classes A..H, m^3 (n0 = 0.1 cycles/m): 16e-6 * 4^index.
ISO8608_CLASSES = {c: 16e-6 * 4.0**i for i, c in enumerate("ABCDEFGH")}
N0_CYCLES_PER_M = 0.1


def _title(ax, title: str, source: str = "") -> None:
    """Figure title on the first line, where the data came from on a smaller second line."""
    ax.set_title(title + (f"\n{source}" if source else ""), fontsize=11 if not source else 10)


def _figure() -> Tuple[Figure, object]:
    fig = Figure(figsize=SIZE_IN, dpi=DPI, layout="constrained")
    FigureCanvasAgg(fig)
    return fig, fig.add_subplot(1, 1, 1)


def _save(fig: Figure, path: Path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=DPI)
    return path


def _check_series(t_s: np.ndarray, **series: np.ndarray) -> np.ndarray:
    t = np.asarray(t_s, dtype=float)
    if t.ndim != 1 or t.size < 2:
        raise ValueError(f"t_s must be a 1-D array of at least 2 times, got shape {t.shape}")
    for name, values in series.items():
        if values is not None and np.shape(values) != t.shape:
            raise ValueError(f"{name} has shape {np.shape(values)}, expected {t.shape} like t_s")
    return t


def displacement_figure(path: Path, t_s: np.ndarray, curves: Mapping[str, np.ndarray], title: str,
                        styles: Optional[Mapping[str, dict]] = None, source: str = "") -> Path:
    """One plot of displacement curves (m, drawn in mm) against time (s); ``curves`` label -> series."""
    t = _check_series(t_s, **{f"curve {k!r}": v for k, v in curves.items()})
    fig, ax = _figure()
    for label, z_m in curves.items():
        ax.plot(t, np.asarray(z_m) * MM_PER_M, label=label, **(styles or {}).get(label, {"linewidth": 1.0}))
    ax.set_xlabel("time t (s)")
    ax.set_ylabel("displacement z (mm)")
    _title(ax, title, source)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper right")
    ax.set_xlim(t[0], t[-1])
    return _save(fig, path)


def sine_response_figures(out_dir: Path, t_s: np.ndarray, z_road_m: np.ndarray, z_tire_m: np.ndarray,
                          z_platform_m: np.ndarray, z_cargo_m: np.ndarray, source: str,
                          prefix: str = "") -> Dict[str, Path]:
    """Figs. 7, 8, 9, 10 and 12 under the sine road; ``source`` (e.g. "run_ssp, Gauss-Seidel, h = 1 ms") is
    written into each title; ``prefix`` goes in front of the file names (e.g. "literal-")."""
    out = Path(out_dir)
    _check_series(t_s, z_road_m=z_road_m, z_tire_m=z_tire_m, z_platform_m=z_platform_m, z_cargo_m=z_cargo_m)
    paths = {
        "fig07": displacement_figure(out / f"{prefix}fig07_tire.png", t_s, {"tire z1": z_tire_m},
                                     "Fig. 7 equivalent: tire displacement, sine road (Eq. 15)",
                                     {"tire z1": {"color": "tab:green", "linewidth": 1.0}}, source),
        "fig08": displacement_figure(out / f"{prefix}fig08_platform.png", t_s, {"platform z2": z_platform_m},
                                     "Fig. 8 equivalent: platform displacement, sine road (Eq. 15)",
                                     {"platform z2": {"color": "tab:blue", "linewidth": 1.0}}, source),
        "fig09": displacement_figure(out / f"{prefix}fig09_cargo.png", t_s, {"cargo z3": z_cargo_m},
                                     "Fig. 9 equivalent: cargo displacement, sine road (Eq. 15)",
                                     {"cargo z3": {"color": "tab:red", "linewidth": 1.0}}, source),
        "fig10": displacement_figure(
            out / f"{prefix}fig10_all.png", t_s,
            {"road z": z_road_m, "tire z1": z_tire_m, "platform z2": z_platform_m, "cargo z3": z_cargo_m},
            "Fig. 10 equivalent: vehicle-cargo displacements, sine road (Eq. 15)",
            {"road z": {"color": "0.5", "linestyle": ":", "linewidth": 1.0},
             "tire z1": {"color": "tab:green", "linewidth": 1.0},
             "platform z2": {"color": "tab:blue", "linestyle": "--", "linewidth": 1.0},
             "cargo z3": {"color": "tab:red", "linewidth": 1.4}}, source),
        "fig12": displacement_figure(out / f"{prefix}fig12_sine_road.png", t_s, {"road z (Eq. 15)": z_road_m},
                                     "Fig. 12 equivalent: sinusoidal road excitation",
                                     {"road z (Eq. 15)": {"color": "k", "linewidth": 1.0}}, source),
    }
    return paths


def class_e_figures(out_dir: Path, t_s: np.ndarray, z_platform_m: np.ndarray, z_cargo_m: np.ndarray,
                    tension_2_N: np.ndarray, tension_5_N: np.ndarray, kinetic_energy_J: np.ndarray,
                    strength_N: float, en12195_required_N: float, pretension_N: Optional[float], model: str,
                    source: str) -> Dict[str, Path]:
    """Figs. 14, 15, 16 under the class E road for one securing-stiffness ``model`` ("equivalent"/"ropes")."""
    out = Path(out_dir)
    t = _check_series(t_s, z_platform_m=z_platform_m, z_cargo_m=z_cargo_m, tension_2_N=tension_2_N,
                      tension_5_N=tension_5_N, kinetic_energy_J=kinetic_energy_J)
    paths = {}
    paths["fig14"] = displacement_figure(
        out / f"fig14_class_e_displacement_{model}.png", t,
        {"cargo z3": z_cargo_m, "platform z2": z_platform_m},
        f"Fig. 14 equivalent: cargo and platform, class E road, 60 km/h, {model} securing",
        {"cargo z3": {"color": "tab:red", "linewidth": 0.9},
         "platform z2": {"color": "tab:blue", "linewidth": 0.9, "alpha": 0.8}}, source)

    fig, ax = _figure()
    ax.plot(t, np.asarray(tension_2_N) * KN_PER_N, color="tab:purple", linewidth=0.9, label="rope 2 tension")
    ax.plot(t, np.asarray(tension_5_N) * KN_PER_N, color="tab:orange", linewidth=0.9, linestyle="--",
            label="rope 5 tension")
    ax.axhline(strength_N * KN_PER_N, color="tab:red", linewidth=1.2,
               label=f"rope strength S_p (Eq. 11) = {strength_N * KN_PER_N:.2f} kN")
    ax.axhline(en12195_required_N * KN_PER_N, color="tab:green", linewidth=1.2, linestyle="-.",
               label=f"EN 12195-1 required (Eq. 12) = {en12195_required_N * KN_PER_N:.2f} kN")
    if pretension_N is not None:
        ax.axhline(pretension_N * KN_PER_N, color="0.4", linewidth=0.8, linestyle=":",
                   label=f"pretension (Eq. 10) = {pretension_N * KN_PER_N:.2f} kN")
    ax.set_xlabel("time t (s)")
    ax.set_ylabel("rope tension T (kN)")
    _title(ax, f"Fig. 15 equivalent: tension of ropes 2/5, class E road, 60 km/h, {model} securing", source)
    ax.grid(True, alpha=0.3)
    fig.legend(loc="outside lower center", ncol=3, fontsize=8)
    ax.set_xlim(t[0], t[-1])
    paths["fig15"] = _save(fig, out / f"fig15_class_e_tension_{model}.png")

    fig, ax = _figure()
    ax.plot(t, np.asarray(kinetic_energy_J), color="tab:brown", linewidth=0.9, label="cargo 1/2 m3 v3^2")
    ax.set_xlabel("time t (s)")
    ax.set_ylabel("cargo kinetic energy E_k (J)")
    _title(ax, f"Fig. 16 equivalent: cargo kinetic energy, class E road, 60 km/h, {model} securing", source)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper right")
    ax.set_xlim(t[0], t[-1])
    paths["fig16"] = _save(fig, out / f"fig16_class_e_kinetic_energy_{model}.png")
    return paths


def road_psd_figure(path: Path, n_cycles_per_m: np.ndarray, gd_m3: np.ndarray, road_class: str,
                    model_psd_m3: Optional[np.ndarray] = None, source: str = "",
                    long_record: Optional[Tuple[np.ndarray, np.ndarray, str]] = None) -> Path:
    """Estimated road PSD (m^3) vs spatial frequency (cycles/m), with the ISO 8608 A..H class lines.

    ``long_record`` = (n, Gd, label) adds the estimate of a longer realization of the same generator, which
    resolves the low spatial frequencies that a short run cannot."""
    n = np.asarray(n_cycles_per_m, dtype=float)
    g = np.asarray(gd_m3, dtype=float)
    if n.shape != g.shape or n.ndim != 1:
        raise ValueError(f"n_cycles_per_m {n.shape} and gd_m3 {g.shape} must be 1-D of equal length")
    keep = n > 0
    fig, ax = _figure()
    band = np.logspace(np.log10(0.005), np.log10(10.0), 50)
    for cls, gd0 in ISO8608_CLASSES.items():
        bold = cls == road_class.upper()
        ax.loglog(band, gd0 * (band / N0_CYCLES_PER_M) ** -2.0, color="k" if bold else "0.7",
                  linewidth=1.4 if bold else 0.8, linestyle="-" if bold else "--")
        ax.text(band[0] * 1.08, gd0 * (band[0] * 1.08 / N0_CYCLES_PER_M) ** -2.0 * 1.6, cls, fontsize=8,
                va="bottom", fontweight="bold" if bold else "normal")
    if long_record is not None:
        n_long, g_long, label_long = long_record
        ok = np.asarray(n_long) > 0
        ax.loglog(np.asarray(n_long)[ok], np.asarray(g_long)[ok], color="tab:orange", linewidth=0.9, alpha=0.9,
                  label=label_long)
    ax.loglog(n[keep], g[keep], color="tab:red", linewidth=1.0, label="estimated (Welch), the run's road")
    if model_psd_m3 is not None:
        ax.loglog(n[keep], np.asarray(model_psd_m3, dtype=float)[keep], color="tab:blue", linewidth=1.0,
                  linestyle="-.", label="generator's own PSD")
    ax.plot([], [], color="k", linewidth=1.4, label=f"ISO 8608 class {road_class.upper()} (Gd(n0) n^-2)")
    ax.plot([], [], color="0.7", linewidth=0.8, linestyle="--", label="ISO 8608 classes A..H")
    ax.set_xlabel("spatial frequency n (cycles/m)")
    ax.set_ylabel("displacement PSD Gd(n) (m$^3$)")
    _title(ax, f"Road displacement PSD against the ISO 8608 classes A-H (class {road_class.upper()} road)", source)
    ax.set_xlim(0.005, 10.0)
    finite = g[keep][g[keep] > 0]
    low = min(ISO8608_CLASSES["A"] * (10.0 / N0_CYCLES_PER_M) ** -2.0, float(finite.min()) if finite.size else 1.0)
    ax.set_ylim(low / 3.0, ISO8608_CLASSES["H"] * (0.005 / N0_CYCLES_PER_M) ** -2.0)
    ax.grid(True, which="both", alpha=0.25)
    ax.legend(loc="upper right", fontsize=8)
    return _save(fig, path)


def convergence_figure(path: Path, steps_s: Sequence[float], errors: Mapping[str, Sequence[float]],
                       orders: Mapping[str, float], quantity: str, case: str = "") -> Path:
    """Log-log error vs communication step per algorithm, labelled with its fitted order; order-1 guide."""
    h = np.asarray(steps_s, dtype=float)
    fig, ax = _figure()
    markers = ["o", "s", "^", "D"]
    first = None
    for i, (label, err) in enumerate(errors.items()):
        e = np.asarray(err, dtype=float)
        if e.shape != h.shape:
            raise ValueError(f"errors[{label!r}] has shape {e.shape}, expected {h.shape} like steps_s")
        ax.loglog(h * 1e3, e, marker=markers[i % len(markers)], linewidth=1.2,
                  label=f"{label}: fitted order p = {orders[label]:.3f}")
        first = e if first is None else first
    if first is not None:
        guide = first[0] * (h / h[0])
        ax.loglog(h * 1e3, guide, color="0.5", linestyle=":", label="order 1 guide (error ~ h)")
    ax.set_xlabel("communication step h (ms)")
    ax.set_ylabel(f"max |error| of {quantity}")
    _title(ax, "Convergence against the monolithic solution (no extrapolation)", case)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(loc="upper left", fontsize=9)
    return _save(fig, path)
