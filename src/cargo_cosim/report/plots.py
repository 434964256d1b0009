"""The ``run_ssp --plot`` figure of any system: up to eight recorded columns, one axis each.

A kind of component may draw its own figure instead (its post-processor's finding, :mod:`.postprocess`; the
cargo-securing one is :mod:`cargo_cosim.cargo.figure`); :func:`episode_spans` and :func:`save_figure` are the
pieces such figures share with this one.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, List, Optional, Sequence, Tuple

import numpy as np

_MAX_GENERIC_AXES = 8


def episode_spans(time_s: np.ndarray, flag: np.ndarray) -> List[Tuple[float, float]]:
    """(start, duration) of every run of rows with the flag on: from its first row's time to the next row's."""
    on = np.asarray(flag) > 0.5
    if not on.any():
        return []
    edges = np.diff(np.concatenate(([0], on.astype(np.int8), [0])))
    starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
    t_end = np.append(time_s[1:], time_s[-1])
    return [(float(time_s[a]), float(t_end[b - 1] - time_s[a])) for a, b in zip(starts, ends)]


def plot_result(path: Path, time_s: np.ndarray, names: Sequence[str], values: np.ndarray,
                units: Sequence[Optional[str]], title: str = "") -> Path:
    """Write the generic figure to ``path`` (format from the suffix: .png, .pdf, .svg)."""
    plt = pyplot()
    col = {n: values[:, j] for j, n in enumerate(names)}
    unit = {n: u for n, u in zip(names, units)}
    shown = list(names)[:_MAX_GENERIC_AXES]
    fig, axes = plt.subplots(max(1, len(shown)), 1, figsize=(10, 1.8 * max(1, len(shown)) + 1), sharex=True,
                             squeeze=False)
    for ax, n in zip(axes[:, 0], shown):
        ax.plot(time_s, col[n], lw=1)
        ax.set_ylabel(f"{n}\n[{unit.get(n) or '-'}]", fontsize="small")
        ax.grid(True, alpha=0.3)
    axes[-1, 0].set_xlabel("time [s]")
    return save_figure(fig, path, title)


def pyplot() -> Any:
    """matplotlib's pyplot on the non-interactive Agg backend (no display needed)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save_figure(fig: Any, path: Path, title: str = "") -> Path:
    """Title, tight layout, write ``path`` at 120 dpi, close."""
    import matplotlib.pyplot as plt

    if title:
        fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return Path(path)
