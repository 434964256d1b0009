"""The ``run_ssp --plot`` figure of a run with a cargo-securing component (its post-processor's, :mod:`.postprocess`).

Three axes: (1) displacements in mm (road, platform, cargo: every recorded ``z*`` column), (2) the six rope
tensions in kN with the strength S_p (Eq. 11) and the EN 12195-1 required tension (Eq. 12) as horizontal lines,
slack/overload episodes shaded behind them, (3) the slack/overload episodes as labelled bars. Legends sit outside
the axes, right of the data, so no curve or limit line hides behind one.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Dict, Optional, Sequence

import numpy as np

from ..report.plots import episode_spans, pyplot, save_figure
from .verdict import N_ROPES, SecuringVerdict

_LEGEND: Dict[str, Any] = dict(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize="small", borderaxespad=0.0)
_FLAG_COLOURS = {"slack": "tab:blue", "overload": "tab:red"}


def plot_securing(path: Path, time_s: np.ndarray, names: Sequence[str], values: np.ndarray,
                  units: Sequence[Optional[str]], verdict: SecuringVerdict, title: str = "") -> Path:
    """Write the figure of ``verdict``'s component to ``path`` (format from the suffix: .png, .pdf, .svg)."""
    plt = pyplot()
    from matplotlib.patches import Patch  # noqa: PLC0415 - matplotlib only when a figure is drawn

    col = {n: values[:, j] for j, n in enumerate(names)}
    unit = {n: u for n, u in zip(names, units)}
    comp = verdict.component
    fig, axes = plt.subplots(3, 1, figsize=(12, 9), sharex=True, height_ratios=(3, 3, 1.2))
    ax = axes[0]
    for n in names:
        var = n.rsplit(".", 1)[-1]
        if n == f"{comp}.z_platform":  # the cargo's copy of the vehicle output
            continue
        if var.startswith("z") and unit.get(n) in ("m", None):
            ax.plot(time_s, col[n] * 1e3, label=n, lw=1)
    ax.set_ylabel("displacement [mm]")
    ax.legend(**_LEGEND)
    ax.grid(True, alpha=0.3)
    ax = axes[1]
    for flag in ("overload", "slack"):  # behind the curves
        n = f"{comp}.{flag}"
        for start, width in (episode_spans(time_s, col[n]) if n in col else []):
            ax.axvspan(start, start + width, color=_FLAG_COLOURS[flag], alpha=0.12, lw=0)
    for i in range(1, N_ROPES + 1):
        n = f"{comp}.tension_{i}"
        if n in col:
            ax.plot(time_s, col[n] / 1e3, label=f"rope {i}", lw=1)
    if verdict.strength_N:
        ax.axhline(verdict.strength_N / 1e3, color="red", ls="--", label="strength S_p (Eq. 11)")
    if verdict.required_tension_N:
        ax.axhline(verdict.required_tension_N / 1e3, color="orange", ls=":", label="EN 12195-1 required (Eq. 12)")
    ax.set_ylabel("rope tension [kN]")
    handles, labels = ax.get_legend_handles_labels()
    for flag in ("overload", "slack"):
        if f"{comp}.{flag}" in col:
            handles.append(Patch(color=_FLAG_COLOURS[flag], alpha=0.25))
            labels.append(f"{flag} episode")
    ax.legend(handles, labels, **_LEGEND)
    ax.grid(True, alpha=0.3)
    ax = axes[2]
    lanes = [flag for flag in ("slack", "overload") if f"{comp}.{flag}" in col]
    for lane, flag in enumerate(lanes):
        spans = episode_spans(time_s, col[f"{comp}.{flag}"])
        ax.broken_barh(spans, (lane + 0.1, 0.8), color=_FLAG_COLOURS[flag], alpha=0.8)
        total = sum(w for _, w in spans)
        ax.text(1.01, (lane + 0.5) / max(1, len(lanes)), f"{len(spans)} episode(s), {total:.3g} s on",
                transform=ax.transAxes, va="center", fontsize="small")
    ax.set_yticks([lane + 0.5 for lane in range(len(lanes))], [f"{flag} (shaded: on)" for flag in lanes])
    ax.set_ylim(0, max(1, len(lanes)))
    ax.set_xlabel("time [s]")
    ax.grid(True, axis="x", alpha=0.3)
    return save_figure(fig, path, title)
