"""Cost per integrator substep of the 6-DOF cargo: the stick-spring friction (issue 17) against the regularised
Coulomb friction it replaced, in one run, printed as a ratio (issue 17 allows 1.5x).

"Old" is the physics package as it was right before the friction change: the parent of the oldest commit whose
message starts with ``6dof friction:`` (or ``--old-rev``), extracted with ``git archive`` into a temporary folder and
imported there as the package ``old_physics`` (the physics layer has relative imports only, so it imports as any
name). "New" is the working tree's ``cargo_cosim.physics``. Both step the default cargo (2 x 2 corners, 0.1 ms
substeps) with the same inputs: held at 0.8 g braking (stick) and sliding at 1.3 x the onset (slip). Each round
times ``--steps`` calls of ``step(x, u, 1 ms)`` (10 substeps each) of both models, alternating, by CPU time of this
process (robust to other processes on a shared machine); the ratio is the median of the rounds' ratios.

    python benchmarks/bench_friction.py [--rounds 7] [--steps 100] [--old-rev REV]
"""

from __future__ import annotations

import argparse
import importlib
import statistics
import subprocess
import sys
import tarfile
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
PHYSICS = "src/cargo_cosim/physics"
LIMIT = 1.5


def old_revision() -> str:
    """The parent of the oldest commit starting with '6dof friction:'."""
    out = subprocess.run(["git", "-C", str(REPO), "log", "--format=%H", "--grep=^6dof friction:"],
                         capture_output=True, text=True, check=True).stdout.split()
    if not out:
        raise SystemExit("bench_friction: no commit starting with '6dof friction:' in this history; use --old-rev")
    return out[-1] + "^"


def import_old(rev: str, folder: Path):
    """Extract ``PHYSICS`` at ``rev`` into ``folder/old_physics`` and import it."""
    archive = folder / "old.tar"
    with archive.open("wb") as f:
        subprocess.run(["git", "-C", str(REPO), "archive", rev, PHYSICS], stdout=f, check=True)
    with tarfile.open(archive) as tar:
        tar.extractall(folder, filter="data")
    (folder / PHYSICS).rename(folder / "old_physics")
    sys.path.insert(0, str(folder))
    return tuple(importlib.import_module(f"old_physics.{name}")
                 for name in ("cargo6dof_model", "cargo6dof_params", "cargo6dof_analysis"))


def _cpu_per_substep(cargo, x, u, steps: int) -> float:
    start = time.process_time()
    for _ in range(steps):
        x = cargo.step(x, u, 1e-3)
    return (time.process_time() - start) / (steps * cargo.substeps(1e-3))


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--rounds", type=int, default=7)
    parser.add_argument("--steps", type=int, default=100, help="1 ms steps per model and round")
    parser.add_argument("--old-rev", default=None, help="git revision of the old physics (default: see above)")
    args = parser.parse_args(argv)
    import numpy as np

    from cargo_cosim.physics import (
        cargo6dof_analysis as new_an,
        cargo6dof_model as new_model,
        cargo6dof_params as new_params,
    )

    rev = args.old_rev or old_revision()
    with tempfile.TemporaryDirectory() as tmp:
        old_model, old_params, old_an = import_old(rev, Path(tmp))
        rows = []
        for case, factor in (("stick, 0.8 g braking", None), ("slip, 1.3 x the onset", 1.3)):
            models = []
            for mod, par, an in ((old_model, old_params, old_an), (new_model, new_params, new_an)):
                cargo = mod.Cargo6Dof(par.Cargo6DofParams())
                a = 0.8 * 9.81 if factor is None else factor * an.sliding_onset_acceleration_m_per_s2(
                    cargo, np.array([-1.0, 0.0, 0.0]))
                u = par.make_inputs(a_longitudinal_m_per_s2=-a)
                x = cargo.initial_state()
                for _ in range(20):  # into the regime (stuck / sliding) before timing
                    x = cargo.step(x, u, 1e-3)
                models.append((cargo, x, u))
            ratios, old_t, new_t = [], [], []
            for _ in range(args.rounds):
                t_old = _cpu_per_substep(*models[0], args.steps)
                t_new = _cpu_per_substep(*models[1], args.steps)
                old_t.append(t_old)
                new_t.append(t_new)
                ratios.append(t_new / t_old)
            rows.append((case, statistics.median(old_t), statistics.median(new_t), statistics.median(ratios)))
    print(f"6-DOF cargo, CPU time per 0.1 ms substep (median of {args.rounds} rounds x {args.steps} steps); "
          f"old = {PHYSICS} at {rev}")
    print(f"{'case':24} {'old (us)':>10} {'new (us)':>10} {'new / old':>10}")
    for case, t_old, t_new, ratio in rows:
        print(f"{case:24} {1e6 * t_old:10.1f} {1e6 * t_new:10.1f} {ratio:10.3f}")
    worst = max(r[3] for r in rows)
    print(f"worst ratio {worst:.3f} (issue 17 allows {LIMIT}): {'within' if worst <= LIMIT else 'OVER'}")
    return 0 if worst <= LIMIT else 1


if __name__ == "__main__":
    sys.exit(main())
