"""Benchmark of streamed results (issue 15): sink costs, the stepping loop against the code before streaming,
whole-process time and peak RSS with and without an output file, long runs, and kill -9 / SIGINT at random moments.

    python benchmarks/bench_streaming.py                       # sinks, loop, whole (10/100/1000 s)
    python benchmarks/bench_streaming.py --quick               # shorter runs, fewer rounds
    python benchmarks/bench_streaming.py --only long,kills     # the 3600 s runs; kill -9 x20 and SIGINT x20

Parts (``--only``, comma separated):

- ``sinks``: us per row of 27 columns for the CSV sink (format + write), the MDF 4 sink (extend + save), the
  statistics and verdict sinks, on the rows of a real class-E run fed in the master's blocks of 1024 rows.
- ``loop``: the stepping loop's us per step (``SimulationResult.loop_wall_time_s``, CPU of the process beside it)
  of this tree against ``--baseline`` (default: the commit before streaming, 0c8cd4a, unpacked with ``git
  archive``), each run in a fresh process, interleaved rounds; both keep the rows in memory (the default
  ``simulate()``), and this tree also with the rows streamed to a CSV sink.
- ``whole``: whole-process ``run_ssp`` wall time and peak RSS (``wait4``'s ``ru_maxrss``) for 10, 100, 1000 s with
  and without ``--output`` (CSV and .mf4), and the baseline's 100 s.
- ``long``: 3600 s with ``--output x.csv`` and ``x.mf4``: peak RSS against a 60 s run's.
- ``kills``: kill -9 at 20 random moments of a 300 s run (every ``.partial`` parses, whole rows only, rows equal an
  uninterrupted run's, an existing target untouched) and SIGINT at 20 random moments (exit 130, no traceback, no
  "[fatal]", rows kept).

A benchmark, not a test: it prints numbers and ratios, it asserts nothing (tests/master/test_run_ssp_streaming.py
holds the fast checks).
"""

from __future__ import annotations

import argparse
import json
import os
import random
import signal
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Dict, List, Optional, Tuple

from bench_common import REPO, ensure_ssp

BASELINE = "0c8cd4a"
PARAMETER_SET = "class-E-60kmh"

LOOP_WORKER = r"""
import json, resource, sys, time
from cargo_cosim.master import SimulationSettings, simulate
from cargo_cosim.ssp import load_system
ssp, stop, mode, out = sys.argv[1], float(sys.argv[2]), sys.argv[3], sys.argv[4]
system = load_system(ssp, parameter_set=%r)
settings = SimulationSettings(stop_time_s=stop)
kw = {}
if mode == "csv":
    from cargo_cosim.master.csv_sink import CsvSink
    kw["sinks"] = [CsvSink(out)]
cpu0 = time.process_time()
r = simulate(system, settings, **kw)
cpu = time.process_time() - cpu0
print(json.dumps({"loop_us": r.loop_wall_time_s / r.n_steps_done * 1e6, "wall_s": r.wall_time_s, "cpu_s": cpu,
                  "rss_mib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}))
""" % PARAMETER_SET


def _env(src: Optional[Path]) -> Dict[str, str]:
    env = dict(os.environ)
    if src is not None:
        env["PYTHONPATH"] = str(src)
    return env


def baseline_tree(rev: str, into: Path) -> Path:
    """``src/`` of ``rev`` unpacked into ``into`` (git archive; nothing in the work tree changes)."""
    archive = subprocess.run(["git", "-C", str(REPO), "archive", rev, "src"], capture_output=True, check=True).stdout
    subprocess.run(["tar", "-x", "-C", str(into)], input=archive, check=True)
    return into / "src"


MEASURE = r"""
import json, os, subprocess, sys, time
t0 = time.perf_counter()
with open(os.devnull, "w") as null:
    proc = subprocess.Popen(sys.argv[1:], stdout=null, stderr=subprocess.PIPE, text=True)
    err = proc.stderr.read()
    _, status, usage = os.wait4(proc.pid, 0)
print(json.dumps({"wall_s": time.perf_counter() - t0, "rss_mib": usage.ru_maxrss / 1024,
                  "code": os.waitstatus_to_exitcode(status), "stderr": err[-2000:]}))
"""


def run_measured(argv: List[str], env: Dict[str, str]) -> Tuple[float, float, int, str]:
    """(wall s, peak RSS MiB of that process, exit code, stderr).

    The process is started by a small helper process, not by this one: Linux counts in a process's peak RSS
    (``ru_maxrss``) the memory of the process it was forked from, up to its exec, so a child of a benchmark
    that has grown (an in-process reference run) would report the benchmark's size."""
    done = subprocess.run([sys.executable, "-c", MEASURE, *argv], env=env, capture_output=True, text=True)
    out = json.loads(done.stdout.strip().splitlines()[-1])
    return out["wall_s"], out["rss_mib"], out["code"], out["stderr"]


def run_ssp_argv(ssp: Path, stop: float, *extra: str) -> List[str]:
    return [sys.executable, "-c", "import sys; from cargo_cosim.cli import console_run_ssp; console_run_ssp()",
            str(ssp), "--parameter-set", PARAMETER_SET, "--stop-time", repr(stop), "--quiet", *extra]


# ------------------------------------------------------------------------------------------------------- parts
def part_sinks(ssp: Path, quick: bool) -> List[str]:
    import numpy as np

    from cargo_cosim.master import SimulationSettings, simulate
    from cargo_cosim.master.csv_sink import CsvSink
    from cargo_cosim.master.mdf_sink import Mdf4Sink
    from cargo_cosim.master.sinks import BLOCK_ROWS, Column, Outcome
    from cargo_cosim.cargo.verdict import SecuringVerdictSink
    from cargo_cosim.report.streaming import StatisticsSink
    from cargo_cosim.ssp import load_system

    r = simulate(load_system(ssp, parameter_set=PARAMETER_SET), SimulationSettings(stop_time_s=10.0))
    columns = list(r.columns)
    n_total = 50_000 if quick else 200_000
    reps = int(np.ceil(n_total / len(r.time_s)))
    time_s = np.concatenate([r.time_s + 10.0 * i for i in range(reps)])[:n_total]
    values = np.concatenate([r.values] * reps)[:n_total]
    lines = [f"sink costs: {len(columns)} columns, {n_total} rows of a class-E run in blocks of {BLOCK_ROWS}"]
    with tempfile.TemporaryDirectory() as tmp:
        makers = {
            "CSV (orjson digits, one write per block)": lambda: CsvSink(Path(tmp) / "r.csv"),
            "MDF 4 (asammdf extend + save)": lambda: Mdf4Sink(Path(tmp) / "r.mf4"),
            "statistics (min/max/RMS)": StatisticsSink,
            "securing verdict": lambda: SecuringVerdictSink("cargo", "vehicle.z_platform"),
        }
        for label, make in makers.items():
            best = float("inf")
            for _ in range(2 if quick else 3):
                sink = make()
                t0 = time.perf_counter()
                sink.open(columns)
                for a in range(0, n_total, BLOCK_ROWS):
                    sink.write(time_s[a:a + BLOCK_ROWS], values[a:a + BLOCK_ROWS])
                sink.close(Outcome(n_total))
                best = min(best, time.perf_counter() - t0)
            lines.append(f"  {label}: {best / n_total * 1e6:.2f} us/row")
        # the writer before streaming: csv.writer with repr, the whole array at the end
        import csv

        t0 = time.perf_counter()
        with open(Path(tmp) / "old.csv", "w", newline="") as handle:
            writer = csv.writer(handle, quoting=csv.QUOTE_NONE, lineterminator="\n", escapechar="\\")
            for t, row in zip(time_s.tolist(), values.tolist()):
                writer.writerow([repr(t)] + [repr(v) for v in row])
        lines.append(f"  CSV before streaming (csv.writer + repr): {(time.perf_counter() - t0) / n_total * 1e6:.2f} "
                     f"us/row")
    return lines


def part_loop(ssp: Path, quick: bool, baseline_src: Path, rounds: Optional[int] = None) -> List[str]:
    stop = 20.0 if quick else 100.0
    rounds = rounds or (2 if quick else 3)
    runs: Dict[str, List[dict]] = {"before (memory)": [], "streaming (memory)": [], "streaming (CSV sink)": []}
    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(rounds):
            for label in runs:
                src = baseline_src if label.startswith("before") else REPO / "src"
                mode = "csv" if "CSV" in label else "memory"
                out = subprocess.run([sys.executable, "-c", LOOP_WORKER, str(ssp), repr(stop), mode,
                                      str(Path(tmp) / "r.csv")], env=_env(src), capture_output=True, text=True)
                if out.returncode != 0:
                    return [f"loop: {label} failed: {out.stderr.strip()[-400:]}"]
                runs[label].append(json.loads(out.stdout.strip().splitlines()[-1]))
                os.unlink(Path(tmp) / "r.csv") if (Path(tmp) / "r.csv").exists() else None
    base = statistics.median(r["loop_us"] for r in runs["before (memory)"])
    lines = [f"stepping loop, {stop:g} s at 1 ms, {rounds} interleaved rounds (median us/step; ratio to before):"]
    for label, rs in runs.items():
        us = statistics.median(r["loop_us"] for r in rs)
        each = ", ".join(f"{r['loop_us']:.2f}" for r in rs)
        wall = statistics.median(r["wall_s"] for r in rs)
        lines.append(f"  {label}: {us:.2f} us/step (runs {each}), x {us / base:.3f}, whole simulate() {wall:.2f} s, "
                     f"peak RSS {max(r['rss_mib'] for r in rs):.0f} MiB")
    return lines


def part_whole(ssp: Path, quick: bool, baseline_src: Path) -> List[str]:
    spans = (10.0, 100.0) if quick else (10.0, 100.0, 1000.0)
    lines = ["whole-process run_ssp (class-E-60kmh, 1 ms, --quiet): wall s / peak RSS MiB"]
    results: Dict[Tuple[str, float], Tuple[float, float]] = {}
    with tempfile.TemporaryDirectory() as tmp:
        for stop in spans:
            for label, extra in (("no output", ()), ("--output x.csv", ("--output", str(Path(tmp) / "x.csv"),
                                                                        "--force")),
                                 ("--output x.mf4", ("--output", str(Path(tmp) / "x.mf4"), "--force"))):
                wall, rss, code, err = run_measured(run_ssp_argv(ssp, stop, *extra), _env(REPO / "src"))
                results[(label, stop)] = (wall, rss)
                lines.append(f"  {stop:6g} s  {label:15s} {wall:7.2f} s  {rss:6.0f} MiB" + ("" if code == 0 else
                                                                                          f"  exit {code}: {err[-200:]}"))
        for label, extra in (("no output", ()), ("--output x.csv", ("--output", str(Path(tmp) / "b.csv"),
                                                                    "--force"))):
            wall, rss, code, err = run_measured(run_ssp_argv(ssp, 100.0, *extra), _env(baseline_src))
            results[("before " + label, 100.0)] = (wall, rss)
            lines.append(f"  before streaming, 100 s {label:15s} {wall:7.2f} s  {rss:6.0f} MiB")
    for label in ("--output x.csv", "--output x.mf4"):
        ratio = results[(label, 100.0)][0] / results[("no output", 100.0)][0]
        lines.append(f"  100 s {label} / no output: {ratio:.3f} (target <= 1.3)")
    before = results[("before --output x.csv", 100.0)][0] / results[("before no output", 100.0)][0]
    lines.append(f"  before streaming: 100 s --output x.csv / no output: {before:.3f}")
    return lines


def part_long(ssp: Path, quick: bool) -> List[str]:
    long_s = 600.0 if quick else 3600.0
    lines = [f"long runs: peak RSS of {long_s:g} s against 60 s (wall s / peak RSS MiB)"]
    with tempfile.TemporaryDirectory() as tmp:
        rss: Dict[Tuple[str, float], float] = {}
        for suffix in ("csv", "mf4"):
            for stop in (60.0, long_s):
                out = Path(tmp) / f"x.{suffix}"
                wall, peak, code, err = run_measured(run_ssp_argv(ssp, stop, "--output", str(out), "--force"),
                                                     _env(REPO / "src"))
                rss[(suffix, stop)] = peak
                size = out.stat().st_size / 2 ** 20 if out.exists() else float("nan")
                lines.append(f"  {stop:6g} s --output x.{suffix}: {wall:7.1f} s, {peak:6.0f} MiB, file {size:.0f} MiB"
                             + ("" if code == 0 else f", exit {code}: {err[-200:]}"))
                out.unlink(missing_ok=True)
            lines.append(f"  x.{suffix}: peak RSS {long_s:g} s / 60 s = {rss[(suffix, long_s)] / rss[(suffix, 60.0)]:.3f}"
                         f" (target <= 1.2)")
    return lines


def _whole_rows(path: Path) -> Tuple[bool, int, List[List[str]]]:
    text = path.read_text()
    lines = text.split("\n")
    whole = text.endswith("\n") and all(len(line.split(",")) == 28 for line in lines[1:-1])
    return whole, len(lines) - 2, [line.split(",") for line in lines[1:-1]]


def part_kills(ssp: Path, quick: bool) -> List[str]:
    import numpy as np

    from cargo_cosim.master import SimulationSettings, simulate
    from cargo_cosim.ssp import load_system

    n = 5 if quick else 20
    rng = random.Random(15)
    lines = []
    with tempfile.TemporaryDirectory() as tmp:
        target = Path(tmp) / "x.csv"
        partial = Path(tmp) / "x.csv.partial"
        longest: Optional[List[List[str]]] = None
        kills = []
        for i in range(n):
            target.write_text("keep me\n")
            partial.unlink(missing_ok=True)
            proc = subprocess.Popen(run_ssp_argv(ssp, 300.0, "--output", str(target), "--force"), env=_env(REPO / "src"),
                                    stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            time.sleep(rng.uniform(0.8, 6.0))
            proc.kill()
            proc.wait()
            kept = target.read_text() == "keep me\n"
            whole, rows, cells = _whole_rows(partial) if partial.exists() else (True, 0, [])
            kills.append((kept, whole, rows))
            if longest is None or len(cells) > len(longest):
                longest = cells
        ref = simulate(load_system(ssp, parameter_set=PARAMETER_SET),
                       SimulationSettings(stop_time_s=float(longest[-1][0]) + 0.01 if longest else 1.0))
        ref_text = None
        equal = True
        if longest:
            names = [n.strip('"') for n in ("time," + ",".join(ref.names)).split(",")]
            got = np.array([[float(x) for x in row] for row in longest])
            want = np.column_stack([ref.time_s[:len(got)], ref.values[:len(got)]])
            equal = bool(np.array_equal(got, want))
            del names, ref_text
        lines.append(f"kill -9 x{n} at 0.8..6 s of a 300 s run: target intact {sum(k[0] for k in kills)}/{n}, "
                     f".partial whole rows {sum(k[1] for k in kills)}/{n}, rows kept {[k[2] for k in kills]}, "
                     f"the longest .partial ({len(longest or [])} rows) equal to an uninterrupted run: {equal}")
        codes, bad, kept_rows = [], 0, []
        for i in range(n):
            target.unlink(missing_ok=True)
            partial.unlink(missing_ok=True)
            proc = subprocess.Popen(run_ssp_argv(ssp, 300.0, "--output", str(target)), env=_env(REPO / "src"),
                                    stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
            time.sleep(rng.uniform(0.05, 4.0))
            proc.send_signal(signal.SIGINT)
            _, err = proc.communicate()
            codes.append(proc.returncode)
            bad += ("Traceback" in err) or ("[fatal]" in err) or len(err.strip().splitlines()) != 1
            whole, rows, _ = _whole_rows(target) if target.exists() else (True, -1, [])
            bad += not whole
            kept_rows.append(rows)
        lines.append(f"SIGINT x{n} at 0.05..4 s: exit codes {sorted(set(codes))}, runs with a traceback/[fatal]/"
                     f"more than one stderr line/cut row: {bad}, rows kept {kept_rows} (-1: interrupted before "
                     f"the output was opened)")
    return lines


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--only", default="sinks,loop,whole", help="parts: sinks, loop, whole, long, kills")
    parser.add_argument("--baseline", default=BASELINE, help="the commit to compare the loop against")
    parser.add_argument("--rounds", type=int, default=None, help="rounds of the loop part (default 3, --quick 2)")
    args = parser.parse_args()
    ssp = ensure_ssp(None)
    parts = [p.strip() for p in args.only.split(",") if p.strip()]
    print(f"bench_streaming on {os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.1f}", flush=True)
    with tempfile.TemporaryDirectory() as tmp:
        baseline_src = baseline_tree(args.baseline, Path(tmp)) if {"loop", "whole"} & set(parts) else None
        for part in parts:
            if part == "sinks":
                lines = part_sinks(ssp, args.quick)
            elif part == "loop":
                lines = part_loop(ssp, args.quick, baseline_src, args.rounds)
            elif part == "whole":
                lines = part_whole(ssp, args.quick, baseline_src)
            elif part == "long":
                lines = part_long(ssp, args.quick)
            elif part == "kills":
                lines = part_kills(ssp, args.quick)
            else:
                raise SystemExit(f"unknown part {part!r}")
            print("\n".join(lines), flush=True)
    print(f"load average at the end {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
