"""Before/after benchmark of a change: run_ssp's per-step cost in this checkout against another checkout (issue 14).

    python benchmarks/bench_before_after.py --baseline ../old-checkout --baseline-python ../old-venv/bin/python
    python benchmarks/bench_before_after.py --baseline ../old --baseline-python ../old-venv/bin/python \
        --runners run_ssp-gs,run_ssp-jacobi,run_ssp-gs-python --stop-time 20 --runs 7

Each side runs its own ``benchmarks/bench_worker.py`` with its own interpreter on its own built
``ssp/build/system.ssp`` (run ``cargo-cosim build`` in both checkouts first), in a fresh process per run, and the
rounds are interleaved (round r: baseline A, current A, baseline B, current B, ...), so the machine's load drifts
hit both sides alike. Printed per runner: the median us/step of each side (wall clock of the stepping loop and
CPU time of the process over the same span), the spread over the rounds, and the ratios current / baseline of the
medians (wall, CPU) and of the fastest rounds (on a shared machine the fastest round is the least disturbed).
``CARGO_COSIM_CACHE_DIR`` of the baseline side is ``--baseline-cache`` when given (the runtime caches of two
checkouts must not mix). A benchmark, not a test: nothing here asserts a time.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path
from statistics import median
from typing import Dict, List, Optional, Tuple

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
DEFAULT_RUNNERS = ("run_ssp-gs", "run_ssp-jacobi")
PARAMETER_SET = "class-E-60kmh"


@dataclass(frozen=True)
class Side:
    """One checkout under test: its repository, the interpreter of its environment and its runtime cache."""

    label: str
    repo: Path
    python: str
    cache_dir: Optional[str]

    @property
    def archive(self) -> Path:
        return self.repo / "ssp" / "build" / "system.ssp"

    def run(self, runner: str, stop_time_s: float, step_size_s: float) -> Dict[str, float]:
        """One fresh-process run of ``runner``: the worker's measurement, or ``{"error": ...}``."""
        case = {"ssp_path": str(self.archive), "stop_time_s": stop_time_s, "step_size_s": step_size_s,
                "parameter_set": PARAMETER_SET}
        env = dict(os.environ)
        if self.cache_dir:
            env["CARGO_COSIM_CACHE_DIR"] = self.cache_dir
        proc = subprocess.run([self.python, str(self.repo / "benchmarks" / "bench_worker.py"), runner,
                               json.dumps(case)], capture_output=True, text=True, cwd=self.repo, env=env)
        for line in proc.stdout.splitlines():
            if line.startswith("BENCH-RESULT "):
                m = json.loads(line[len("BENCH-RESULT "):])
                n = max(int(m["n_steps"]), 1)
                return {"wall_us": m["loop_s"] / n * 1e6, "cpu_us": m["loop_cpu_s"] / n * 1e6}
        tail = (proc.stderr.strip().splitlines() or [f"exit code {proc.returncode}"])[-1]
        return {"error": tail[-300:]}


def spread(values: List[float]) -> str:
    return f"{min(values):.2f}..{max(values):.2f}" if values else "-"


def main(argv: Optional[List[str]] = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--baseline", type=Path, required=True, help="the other checkout (built)")
    parser.add_argument("--baseline-python", default=sys.executable,
                        help="interpreter of the baseline's environment (default: this one)")
    parser.add_argument("--baseline-cache", help="CARGO_COSIM_CACHE_DIR for the baseline side")
    parser.add_argument("--runners", default=",".join(DEFAULT_RUNNERS), help="comma separated bench_worker runners")
    parser.add_argument("--stop-time", type=float, default=20.0, help="simulated seconds per run (default 20)")
    parser.add_argument("--step-size", type=float, default=1e-3, help="communication step in s (default 1e-3)")
    parser.add_argument("--runs", type=int, default=5, help="interleaved rounds (default 5)")
    args = parser.parse_args(argv)

    sides = (Side("baseline", args.baseline.resolve(), args.baseline_python, args.baseline_cache),
             Side("current", REPO, sys.executable, os.environ.get("CARGO_COSIM_CACHE_DIR")))
    for side in sides:
        if not side.archive.is_file():
            print(f"bench_before_after: {side.archive}: missing; run `cargo-cosim build` in {side.repo}",
                  file=sys.stderr)
            return 2
    runners = [r.strip() for r in args.runners.split(",") if r.strip()]
    samples: Dict[Tuple[str, str], List[Dict[str, float]]] = {(s.label, r): [] for s in sides for r in runners}
    print(f"{args.stop_time:g} s simulated at h = {args.step_size:g} s, {args.runs} interleaved rounds")
    for rnd in range(1, args.runs + 1):
        for runner in runners:
            for side in sides:
                m = side.run(runner, args.stop_time, args.step_size)
                if "error" in m:
                    print(f"  round {rnd} {side.label:8s} {runner}: FAILED: {m['error']}")
                    continue
                samples[(side.label, runner)].append(m)
                print(f"  round {rnd} {side.label:8s} {runner:18s} {m['wall_us']:8.2f} us/step wall"
                      f"  {m['cpu_us']:8.2f} us/step cpu")

    print()
    print(f"{'runner':18s} {'baseline us/step (min..max)':>30s} {'current us/step (min..max)':>30s}"
          f" {'ratio wall':>11s} {'ratio cpu':>10s} {'ratio min':>10s}")
    for runner in runners:
        base, cur = samples[("baseline", runner)], samples[("current", runner)]
        if not base or not cur:
            print(f"{runner:18s} {'no result':>18s}")
            continue
        bw, cw = [m["wall_us"] for m in base], [m["wall_us"] for m in cur]
        bc, cc = [m["cpu_us"] for m in base], [m["cpu_us"] for m in cur]
        print(f"{runner:18s} {median(bw):10.2f} ({spread(bw):>17s}) {median(cw):10.2f} ({spread(cw):>17s})"
              f" {median(cw) / median(bw):11.3f} {median(cc) / median(bc):10.3f} {min(cw) / min(bw):10.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
