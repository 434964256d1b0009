"""The ``run_ssp --plot`` figure: the recorded time series, with the securing verdict's limits when present.

With a cargo-securing component: (1) displacements in mm (road, platform, cargo: every recorded ``z*`` column),
(2) the six rope tensions in kN with the strength S_p (Eq. 11) and the EN 12195-1 required tension (Eq. 12) as
horizontal lines, (3) the slack/overload flags. Without one: up to eight recorded columns, one axis each.
"""

from __future__ import annotations

from pathlib import Path
from typing import Optional, Sequence

import numpy as np

_MAX_GENERIC_AXES = 8


def plot_result(path: Path, time_s: np.ndarray, names: Sequence[str], values: np.ndarray,
                units: Sequence[Optional[str]], securing=None, title: str = "") -> Path:
    """Write the figure to ``path`` (format from the suffix: .png, .pdf, .svg); ``securing`` a SecuringVerdict."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    col = {n: values[:, j] for j, n in enumerate(names)}
    unit = {n: u for n, u in zip(names, units)}
    if securing is not None:
        comp = securing.component
        fig, axes = plt.subplots(3, 1, figsize=(10, 9), sharex=True, height_ratios=(3, 3, 1))
        ax = axes[0]
        for n in names:
            var = n.rsplit(".", 1)[-1]
            if n == f"{comp}.z_platform":  # the cargo's copy of the vehicle output
                continue
            if var.startswith("z") and unit.get(n) in ("m", None):
                ax.plot(time_s, col[n] * 1e3, label=n, lw=1)
        ax.set_ylabel("displacement [mm]")
        ax.legend(loc="upper right", fontsize="small")
        ax.grid(True, alpha=0.3)
        ax = axes[1]
        for i in range(1, 7):
            n = f"{comp}.tension_{i}"
            if n in col:
                ax.plot(time_s, col[n] / 1e3, label=f"rope {i}", lw=1)
        if securing.strength_N:
            ax.axhline(securing.strength_N / 1e3, color="red", ls="--", label="strength S_p (Eq. 11)")
        if securing.required_tension_N:
            ax.axhline(securing.required_tension_N / 1e3, color="orange", ls=":", label="EN 12195-1 required (Eq. 12)")
        ax.set_ylabel("rope tension [kN]")
        ax.legend(loc="upper right", fontsize="small", ncol=2)
        ax.grid(True, alpha=0.3)
        ax = axes[2]
        for flag, offset in (("slack", 0.0), ("overload", 1.2)):
            n = f"{comp}.{flag}"
            if n in col:
                ax.step(time_s, col[n] + offset, where="post", label=flag)
        ax.set_yticks([0.5, 1.7], ["slack", "overload"])
        ax.set_ylim(-0.2, 2.4)
        ax.set_xlabel("time [s]")
        ax.grid(True, alpha=0.3)
    else:
        shown = list(names)[:_MAX_GENERIC_AXES]
        fig, axes = plt.subplots(max(1, len(shown)), 1, figsize=(10, 1.8 * max(1, len(shown)) + 1), sharex=True,
                                 squeeze=False)
        for ax, n in zip(axes[:, 0], shown):
            ax.plot(time_s, col[n], lw=1)
            ax.set_ylabel(f"{n}\n[{unit.get(n) or '-'}]", fontsize="small")
            ax.grid(True, alpha=0.3)
        axes[-1, 0].set_xlabel("time [s]")
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return Path(path)
