"""Benchmark of the native FMUs (issue 12): run_ssp on the ``native`` variant against the bare floor of the three
native doSteps, against libcosim and FMPy's simulate_ssp on the same native FMUs, and the pythonfmu system beside
it; and ``cargo-cosim envelope`` per case on both. A benchmark, not a test: nothing here asserts a time.

    python benchmarks/bench_native.py                 # class-E-60kmh, 20 s at h = 1 ms, 3 interleaved rounds
    python benchmarks/bench_native.py --no-envelope   # the per-step table only

Every runner is :mod:`bench_worker`'s (a fresh process per run, time of the stepping loop only), on an archive
whose ``SystemStructure.ssd`` is either the repository's (pythonfmu FMUs) or ``native.ssd`` (road, vehicle,
cargo on their native FMI 2.0 FMUs; the only difference is the three sources), so the same code measures both.
Targets (issue 12): run_ssp on the native variant at most 1.3x the floor of three native doSteps and at least 4x
faster than libcosim; the envelope on the native variant at least 4x faster per case than on the pythonfmu one.
"""

from __future__ import annotations

import argparse
import csv
import os
import shutil
import subprocess
import sys
import tempfile
import time
import zipfile
from pathlib import Path

from bench_common import Case, ensure_ssp, median
from bench_runner import interleaved_per_step

RUNNERS = ("floor1", "floor2-native", "run_ssp-gs", "fmpy", "libcosim")
LABELS = {"floor1": "floor 1: 3 doStep, bare loop", "floor2-native": "floor 2 from C: master's GS calls",
          "run_ssp-gs": "run_ssp Gauss-Seidel", "fmpy": "FMPy simulate_ssp", "libcosim": "libcosim (libcosimpy)"}


def native_archive(ssp: Path, folder: Path) -> Path:
    """A copy of ``ssp`` whose SystemStructure.ssd is its native.ssd (everything else byte for byte)."""
    out = folder / "system-native.ssp"
    with zipfile.ZipFile(ssp) as src, zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as dst:
        names = src.namelist()
        if "native.ssd" not in names:
            raise SystemExit(f"bench: {ssp} has no native.ssd (run `cargo-cosim build`)")
        for name in names:
            data = src.read("native.ssd") if name == "SystemStructure.ssd" else src.read(name)
            dst.writestr(name, data)
    return out


def envelope_seconds_per_case(ssp: Path, out: Path, stop_time_s: float) -> tuple:
    """One ``cargo-cosim envelope`` sweep (1 worker, 3 speeds x 2 classes x 1 seed): (whole sweep wall time / 6,
    the median of the cases' own ``wall_time_s`` in cases.csv). The first includes the sweep's fixed cost
    (Python and cluster start-up, scheduling) spread over 6 cases; the second is what each further case costs."""
    command = [sys.executable, "-c", "import sys; from cargo_cosim.cli import main; sys.exit(main())", "envelope",
               str(ssp), "--parameter-set", "ropes-class-E-60kmh",
               "--speeds", "30:90:30", "--classes", "C-D", "--seeds", "1", "--stop-time", repr(stop_time_s),
               "--workers", "1", "--out", str(out), "--quiet"]
    started = time.perf_counter()
    done = subprocess.run(command, capture_output=True, text=True)
    wall = time.perf_counter() - started
    if done.returncode != 0:
        raise SystemExit(f"bench: {' '.join(command)} failed: {done.stderr[-500:]}")
    with open(out / "cases.csv", newline="") as handle:
        per_case = [float(row["wall_time_s"]) for row in csv.DictReader(handle)]
    return wall / 6.0, median(per_case)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ssp", type=Path, help="system archive (default ssp/build/system.ssp)")
    parser.add_argument("--stop-time", type=float, default=20.0, help="simulated seconds per run (default 20)")
    parser.add_argument("--runs", type=int, default=3, help="interleaved rounds (default 3)")
    parser.add_argument("--no-envelope", action="store_true")
    parser.add_argument("--envelope-stop-time", type=float, default=10.0)
    args = parser.parse_args(argv)
    ssp = ensure_ssp(args.ssp)
    work = Path(tempfile.mkdtemp(prefix="cargo-cosim-bench-native-"))
    try:
        systems = {"pythonfmu": ssp, "native": native_archive(ssp, work)}
        cases = {k: Case(str(v), args.stop_time, 1e-3) for k, v in systems.items()}
        load = os.getloadavg()[0]
        print(f"bench_native: {ssp} (class-E-60kmh), {args.stop_time:g} s at h = 1 ms, {args.runs} rounds, "
              f"{os.cpu_count()} CPUs, load {load:.2f}")
        med = interleaved_per_step(cases, RUNNERS, args.runs, width=13)
        print("\n| runner | pythonfmu FMUs us/step | native FMUs us/step | pythonfmu / native |")
        print("|---|---:|---:|---:|")
        for runner in RUNNERS:
            a, b = med.get(("pythonfmu", runner)), med.get(("native", runner))
            fmt = lambda v: "-" if v is None else f"{v:.2f}"  # noqa: E731
            ratio = f"{a / b:.1f}x" if a and b else "-"
            print(f"| {LABELS[runner]} | {fmt(a)} | {fmt(b)} | {ratio} |")
        ours, floor = med.get(("native", "run_ssp-gs")), med.get(("native", "floor1"))
        if ours and floor:
            print(f"\nnative: run_ssp / floor 1 = {ours / floor:.2f} (target <= 1.3)")
        for peer in ("libcosim", "fmpy"):
            other = med.get(("native", peer))
            if ours and other:
                print(f"native: {LABELS[peer]} / run_ssp = {other / ours:.1f}x" +
                      (" (target >= 4)" if peer == "libcosim" else ""))
        if not args.no_envelope:
            (w_py, c_py) = envelope_seconds_per_case(systems["pythonfmu"], work / "env-py", args.envelope_stop_time)
            (w_nat, c_nat) = envelope_seconds_per_case(systems["native"], work / "env-native",
                                                       args.envelope_stop_time)
            print(f"\nenvelope, {args.envelope_stop_time:g} s per case, 6 cases, 1 worker:")
            print(f"  per case (median of the cases' own wall time): pythonfmu {c_py:.3f} s, native {c_nat:.3f} s: "
                  f"{c_py / c_nat:.1f}x (target >= 4)")
            print(f"  whole sweep / 6 (Python and cluster start-up included): pythonfmu {w_py:.2f} s, native "
                  f"{w_nat:.2f} s: {w_py / w_nat:.1f}x")
    finally:
        shutil.rmtree(work, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    raise SystemExit(main())
