"""The envelope heatmap: speed x ISO 8608 class -> P95 rope utilization, with the utilization = 1 contour."""

from __future__ import annotations

from pathlib import Path
from typing import Dict, Sequence

import numpy as np


def envelope_heatmap(env_rows: Sequence[Dict[str, object]], path: Path, title: str = "") -> Path:
    """Write a PNG of P95 utilization per (road class, speed); cells that are not safe are hatched."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    speeds = sorted({float(r["speed_kmh"]) for r in env_rows})
    classes = sorted({str(r["road_class"]) for r in env_rows})
    grid = np.full((len(classes), len(speeds)), np.nan)
    safe = np.zeros_like(grid, dtype=bool)
    for r in env_rows:
        i, j = classes.index(str(r["road_class"])), speeds.index(float(r["speed_kmh"]))
        grid[i, j] = float(r["utilization_p95"])
        safe[i, j] = int(r["safe"]) == 1

    from matplotlib.colors import TwoSlopeNorm

    fig, ax = plt.subplots(figsize=(max(5.5, 2.5 + 0.9 * len(speeds)), 2.0 + 0.6 * len(classes)),
                           constrained_layout=True)
    # Diverging at utilization 1: green below (margin left), red above (tension beyond the rope's strength); the
    # decision lives near 1, so the colours span 0.5..1.5 and clip beyond (the numbers are printed in each cell).
    norm = TwoSlopeNorm(vmin=0.5, vcenter=1.0, vmax=1.5)
    image = ax.imshow(grid, origin="lower", aspect="auto", cmap="RdYlGn_r", norm=norm)
    if len(speeds) > 1 and len(classes) > 1 and np.isfinite(grid).all():
        ax.contour(np.arange(len(speeds)), np.arange(len(classes)), grid, levels=[1.0], colors="k", linewidths=2)
    for i in range(len(classes)):
        for j in range(len(speeds)):
            text = "failed" if not np.isfinite(grid[i, j]) else f"{grid[i, j]:.2f}"
            ax.text(j, i, text + ("" if safe[i, j] else "\nunsafe"), ha="center", va="center", fontsize=8)
    ax.set_xticks(range(len(speeds)), [f"{s:g}" for s in speeds])
    ax.set_yticks(range(len(classes)), classes)
    ax.set_xlabel("speed [km/h]")
    ax.set_ylabel("ISO 8608 road class")
    ax.set_title(title or "P95 rope utilization (max tension / strength)\nblack line: utilization = 1",
                 fontsize=10)
    fig.colorbar(image, ax=ax, label="P95 utilization [1]", extend="both")
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return Path(path)
