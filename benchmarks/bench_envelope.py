"""Parallel efficiency of the safe-speed envelope on dask.distributed: the same sweep with 1 and 2 workers.

    python benchmarks/bench_envelope.py [--system ssp/build/system.ssp] [--cases 16] [--stop-time 20] [--repeat 2]

Prints the wall time of each sweep (cluster start-up included, as a user sees it), the per-case cost, the fixed
cost of the sweep (T1 minus the cases' own time: cluster start-up, scheduling, the store), and the parallel
efficiency ``T1 / (2 T2)`` (issue 8 target: >= 85 % on a 2-core machine). Runs are interleaved (1, 2, 1, 2, ...)
so that background load hits both alike; the median of the repeats is reported. The default case length is that
of `cargo-cosim envelope` (20 s); the efficiency falls with shorter cases, as the fixed cost (~1.2 s) weighs more.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "src"))

from cargo_cosim.sweep.cases import make_cases  # noqa: E402
from cargo_cosim.sweep.engine import run_sweep  # noqa: E402
from cargo_cosim.sweep.worker import SweepSettings  # noqa: E402


def one_sweep(settings: SweepSettings, cases, workers: int) -> tuple[float, float]:
    """Wall time of a whole sweep and the mean per-case time measured inside the workers, both in s."""
    with tempfile.TemporaryDirectory() as out:
        started = time.perf_counter()
        rows = run_sweep(settings, cases, Path(out), workers=workers, progress=False)
        wall = time.perf_counter() - started
    failed = [r for r in rows if r["status"] != "ok"]
    if failed:
        raise SystemExit(f"benchmark sweep failed: {failed[0]['case_id']}: {failed[0]['error']}")
    return wall, statistics.mean(float(r["wall_time_s"]) for r in rows)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--system", type=Path, default=REPO / "ssp" / "build" / "system.ssp")
    parser.add_argument("--cases", type=int, default=16, help="number of cases (speeds x 2 classes), default 16")
    parser.add_argument("--stop-time", type=float, default=20.0,
                        help="simulated seconds per case (default 20, as cargo-cosim envelope)")
    parser.add_argument("--repeat", type=int, default=2, help="sweeps per worker count (default 2)")
    args = parser.parse_args()
    if not args.system.exists():
        raise SystemExit(f"{args.system}: not found (run `cargo-cosim build` first)")
    n_speeds = max(1, args.cases // 2)
    cases = make_cases([30.0 + 5.0 * k for k in range(n_speeds)], ["C", "E"], seeds=1)
    settings = SweepSettings(str(args.system), stop_time_s=args.stop_time, parameter_set="ropes-class-E-60kmh")
    walls = {1: [], 2: []}
    per_case = {1: [], 2: []}
    for _ in range(args.repeat):
        for workers in (1, 2):
            wall, case_s = one_sweep(settings, cases, workers)
            walls[workers].append(wall)
            per_case[workers].append(case_s)
            print(f"  {workers} worker(s): {wall:6.2f} s for {len(cases)} cases", flush=True)
    t1, t2 = statistics.median(walls[1]), statistics.median(walls[2])
    print(f"\nsweep of {len(cases)} cases x {args.stop_time:g} s simulated, median of {args.repeat}:")
    print(f"{'workers':>8s} {'wall [s]':>9s} {'per case [s]':>13s} {'speed-up':>9s} {'efficiency':>11s}")
    print(f"{1:>8d} {t1:9.2f} {statistics.median(per_case[1]):13.3f} {1.0:9.2f} {100.0:10.1f}%")
    print(f"{2:>8d} {t2:9.2f} {statistics.median(per_case[2]):13.3f} {t1 / t2:9.2f} {100 * t1 / (2 * t2):10.1f}%")
    fixed_s = t1 - len(cases) * statistics.median(per_case[1])
    print(f"fixed cost of a sweep (T1 - cases x per-case time): {fixed_s:.2f} s")
    print(f"parallel efficiency T1 / (2 T2) = {100 * t1 / (2 * t2):.1f} % (target >= 85 %)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
