"""Benchmark of FMI 3.0 components in run_ssp (issue 13): the per-step cost of the system on the FMI 3.0 native
FMUs (``system-ssp2.ssp``, SSP 2.0) against the same C cores through FMI 2.0 (``system.ssp``'s ``native.ssd``),
both stepping loops. A benchmark, not a test: nothing here asserts a time.

    python benchmarks/bench_fmi3.py                    # class-E-60kmh, 20 s at h = 1 ms, 3 interleaved rounds
    python benchmarks/bench_fmi3.py --stop-time 5 --runs 1

Every runner is :mod:`bench_worker`'s (a fresh process per run, time of the stepping loop only). Target (issue 13):
the per-step cost with FMI 3.0 components within 10 % of the FMI 2.0 one (same model), i.e. a ratio <= 1.10.
"""

from __future__ import annotations

import argparse
import os
import shutil
import sys
import tempfile
from pathlib import Path

from bench_common import Case, ensure_ssp
from bench_native import native_archive
from bench_runner import interleaved_per_step

RUNNERS = ("run_ssp-gs", "run_ssp-gs-python")
LABELS = {"run_ssp-gs": "run_ssp Gauss-Seidel, C loop", "run_ssp-gs-python": "run_ssp Gauss-Seidel, Python loop"}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ssp", type=Path, help="system archive (default ssp/build/system.ssp); its FMI 3.0 "
                        "sibling system-ssp2.ssp must lie beside it (cargo-cosim build packs both)")
    parser.add_argument("--stop-time", type=float, default=20.0, help="simulated seconds per run (default 20)")
    parser.add_argument("--runs", type=int, default=3, help="interleaved rounds (default 3)")
    args = parser.parse_args(argv)
    ssp = ensure_ssp(args.ssp)
    ssp2 = ssp.with_name(ssp.stem + "-ssp2" + ssp.suffix)
    if not ssp2.is_file():
        raise SystemExit(f"bench: {ssp2} missing (run `cargo-cosim build`)")
    work = Path(tempfile.mkdtemp(prefix="cargo-cosim-bench-fmi3-"))
    try:
        systems = {"FMI 2.0": native_archive(ssp, work), "FMI 3.0": ssp2}
        cases = {k: Case(str(v), args.stop_time, 1e-3) for k, v in systems.items()}
        print(f"bench_fmi3: {ssp} (class-E-60kmh), {args.stop_time:g} s at h = 1 ms, {args.runs} rounds, "
              f"{os.cpu_count()} CPUs, load {os.getloadavg()[0]:.2f}")
        med = interleaved_per_step(cases, RUNNERS, args.runs, width=17)
        print("\n| runner | FMI 2.0 native us/step | FMI 3.0 native us/step | FMI 3.0 / FMI 2.0 (target <= 1.10) |")
        print("|---|---:|---:|---:|")
        for runner in RUNNERS:
            a, b = med.get(("FMI 2.0", runner)), med.get(("FMI 3.0", runner))
            fmt = lambda v: "-" if v is None else f"{v:.2f}"  # noqa: E731
            ratio = f"{b / a:.2f}" if a and b else "-"
            print(f"| {LABELS[runner]} | {fmt(a)} | {fmt(b)} | {ratio} |")
    finally:
        shutil.rmtree(work, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    raise SystemExit(main())
