"""Benchmark of streamed results (issue 15): sink costs, the stepping loop against the code before streaming,
whole-process time and peak RSS with and without an output file, long runs, and kill -9 / SIGINT at random moments.

    python benchmarks/bench_streaming.py                       # sinks, loop, whole (10/100/1000 s)
    python benchmarks/bench_streaming.py --quick               # shorter runs, fewer rounds
    python benchmarks/bench_streaming.py --only long,kills     # the 3600 s runs; kill -9 x20 and SIGINT x20
    python benchmarks/bench_streaming.py --only long,kills --formats mf4   # the same for .mf4 only

Parts (``--only``, comma separated):

- ``sinks``: us per row of 27 columns for the CSV sink (format + write), the MDF 4 sink (our streaming writer),
  asammdf's writer (append/extend + save: the MDF 4 sink before) as a peer, the statistics and verdict sinks, on
  the rows of a real class-E run fed in the master's blocks of 1024 rows, each also as a fraction of one step of
  the stepping loop measured in the same process.
- ``loop``: the stepping loop's us per step (``SimulationResult.loop_wall_time_s``, CPU of the process beside it)
  of this tree against ``--baseline`` (default: the commit before streaming, 0c8cd4a, unpacked with ``git
  archive``), each run in a fresh process, interleaved rounds; both keep the rows in memory (the default
  ``simulate()``), and this tree also with the rows streamed to a CSV sink.
- ``whole``: whole-process ``run_ssp`` wall time and peak RSS (``wait4``'s ``ru_maxrss``) for 10, 100, 1000 s with
  and without ``--output`` (CSV and .mf4), and the baseline's 100 s.
- ``long``: 3600 s with ``--output x.csv`` and ``x.mf4``: peak RSS against a 60 s run's, and the file's first
  60 001 rows (read back: the CSV's text, the .mf4 by asammdf) against the in-memory result of a 60 s run, bit
  for bit.
- ``kills``: a probe of what kill -9 inside one large write leaves; kill -9 at 20 random moments of a 300 s run
  (0..5 s after its ``.partial`` appeared)
  (every ``.partial`` parses -- the CSV up to its last newline, the .mf4 unfinalized, opened by asammdf --, its
  rows equal the same rows of an uninterrupted run, an existing target untouched) and SIGINT at 20 random moments
  (exit 130, no traceback, no "[fatal]", rows kept and equal, the .mf4 finalized).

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
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

from bench_common import REPO, ensure_ssp
from cargo_cosim.master.csv_sink import whole_rows
from cargo_cosim.master.mdf4_writer import ID_FINALIZED, ID_UNFINALIZED
from cargo_cosim.master.result import SimulationResult
from cargo_cosim.master.sinks import BLOCK_ROWS, Column, Outcome, Sink

BASELINE = "0c8cd4a"
PARAMETER_SET = "class-E-60kmh"

LOOP_WORKER = rf"""
import json, resource, sys, time
from cargo_cosim.master import SimulationSettings, simulate
from cargo_cosim.ssp import load_system
ssp, stop, mode, out = sys.argv[1], float(sys.argv[2]), sys.argv[3], sys.argv[4]
system = load_system(ssp, parameter_set={PARAMETER_SET!r})
settings = SimulationSettings(stop_time_s=stop)
kw = {{}}
if mode == "csv":
    from cargo_cosim.master.csv_sink import CsvSink
    kw["sinks"] = [CsvSink(out)]
cpu0 = time.process_time()
r = simulate(system, settings, **kw)
cpu = time.process_time() - cpu0
print(json.dumps({{"loop_us": r.loop_wall_time_s / r.n_steps_done * 1e6, "wall_s": r.wall_time_s, "cpu_s": cpu,
                  "rss_mib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}}))
"""


def _env(src: Path | None) -> dict[str, str]:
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


def run_measured(argv: list[str], env: dict[str, str]) -> tuple[float, float, int, str]:
    """(wall s, peak RSS MiB of that process, exit code, stderr).

    The process is started by a small helper process, not by this one: Linux counts in a process's peak RSS
    (``ru_maxrss``) the memory of the process it was forked from, up to its exec, so a child of a benchmark
    that has grown (an in-process reference run) would report the benchmark's size."""
    done = subprocess.run([sys.executable, "-c", MEASURE, *argv], env=env, capture_output=True, text=True, check=False)
    out = json.loads(done.stdout.strip().splitlines()[-1])
    return out["wall_s"], out["rss_mib"], out["code"], out["stderr"]


def run_ssp_argv(ssp: Path, stop: float, *extra: str) -> list[str]:
    return [sys.executable, "-c", "import sys; from cargo_cosim.cli import console_run_ssp; console_run_ssp()",
            str(ssp), "--parameter-set", PARAMETER_SET, "--stop-time", repr(stop), "--quiet", *extra]


# ------------------------------------------------------------------------------------------------------- parts
class AsammdfSink:
    """The MDF 4 sink before the streaming writer, as a peer: asammdf's ``MDF.append`` then ``extend`` per 8192
    rows, ``save`` at the end (the rows wait in asammdf's temporary file; nothing on disk before ``save``)."""

    def __init__(self, target: Path) -> None:
        self.target = target
        self.pending: list[tuple[np.ndarray, np.ndarray]] = []
        self.n = 0

    def open(self, columns: Sequence[Column]) -> None:
        from asammdf import MDF

        self.columns = list(columns)
        self.dtypes = [np.uint8 if c.type == "Boolean" else np.int64 if c.is_whole else np.float64 for c in columns]
        self.mdf = MDF(version="4.10")

    def write(self, time_s: np.ndarray, values: np.ndarray, text: object = None) -> None:
        self.pending.append((np.array(time_s), np.array(values)))
        if sum(len(t) for t, _ in self.pending) >= 8192:
            self._extend()

    def _extend(self) -> None:
        from asammdf import Signal

        if not self.pending:
            return
        times = np.concatenate([t for t, _ in self.pending])
        cols = np.ascontiguousarray(np.concatenate([v for _, v in self.pending]).T)
        self.pending = []
        samples = [cols[j].astype(dt) for j, dt in enumerate(self.dtypes)]
        if self.n == 0:
            self.mdf.append([Signal(x, times, name=c.name, unit=c.unit or "", comment=c.description or "")
                             for x, c in zip(samples, self.columns)], common_timebase=True)
        else:
            self.mdf.extend(0, [(times, None)] + [(x, None) for x in samples])
        self.n += len(times)

    def flush(self) -> None:
        pass

    def close(self, outcome: Outcome) -> None:
        self._extend()
        self.mdf.save(self.target, overwrite=True)
        self.mdf.close()


def part_sinks(ssp: Path, quick: bool) -> list[str]:
    from cargo_cosim.cargo.verdict import SecuringVerdictSink
    from cargo_cosim.master import SimulationSettings, simulate
    from cargo_cosim.master.csv_sink import CsvSink
    from cargo_cosim.master.mdf_sink import Mdf4Sink
    from cargo_cosim.report.streaming import StatisticsSink
    from cargo_cosim.ssp import load_system

    r = simulate(load_system(ssp, parameter_set=PARAMETER_SET), SimulationSettings(stop_time_s=10.0))
    step_us = r.loop_wall_time_s / r.n_steps_done * 1e6
    columns = list(r.columns)
    n_total = 50_000 if quick else 200_000
    reps = int(np.ceil(n_total / len(r.time_s)))
    time_s = np.concatenate([r.time_s + 10.0 * i for i in range(reps)])[:n_total]
    values = np.concatenate([r.values] * reps)[:n_total]
    lines = [(f"sink costs: {len(columns)} columns, {n_total} rows of a class-E run in blocks of {BLOCK_ROWS}; "
             f"stepping in the same process: {step_us:.2f} us/step (the 10 s run's loop)")]
    with tempfile.TemporaryDirectory() as tmp:
        makers: dict[str, Callable[[], Sink]] = {
            "CSV (orjson digits, one write per block)": lambda: CsvSink(Path(tmp) / "r.csv"),
            "MDF 4 (streaming writer, one write per block)": lambda: Mdf4Sink(Path(tmp) / "r.mf4"),
            "MDF 4 through asammdf (append/extend + save; the sink before)": lambda: AsammdfSink(Path(tmp) / "a.mf4"),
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
            us = best / n_total * 1e6
            lines.append(f"  {label}: {us:.2f} us/row ({us / step_us:.3f} x a step)")
        # the writer before streaming: csv.writer with repr, the whole array at the end
        import csv

        t0 = time.perf_counter()
        with open(Path(tmp) / "old.csv", "w", newline="") as handle:
            writer = csv.writer(handle, quoting=csv.QUOTE_NONE, lineterminator="\n", escapechar="\\")
            for t, row in zip(time_s.tolist(), values.tolist()):
                writer.writerow([repr(t)] + [repr(v) for v in row])
        lines.append(f"  CSV before streaming (csv.writer + repr): {(time.perf_counter() - t0) / n_total * 1e6:.2f} "
                     f"us/row")
    lines.append("  targets: CSV <= 5 us/row, MDF 4 <= 1 us/row")
    return lines


def part_loop(ssp: Path, quick: bool, baseline_src: Path, rounds: int | None = None) -> list[str]:
    stop = 20.0 if quick else 100.0
    rounds = rounds or (2 if quick else 3)
    runs: dict[str, list[dict[str, float]]] = {"before (memory)": [], "streaming (memory)": [],
                                               "streaming (CSV sink)": []}
    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(rounds):
            for label, done in runs.items():
                src = baseline_src if label.startswith("before") else REPO / "src"
                mode = "csv" if "CSV" in label else "memory"
                out = subprocess.run([sys.executable, "-c", LOOP_WORKER, str(ssp), repr(stop), mode,
                                      str(Path(tmp) / "r.csv")], env=_env(src), capture_output=True, text=True,
                                     check=False)
                if out.returncode != 0:
                    return [f"loop: {label} failed: {out.stderr.strip()[-400:]}"]
                done.append(json.loads(out.stdout.strip().splitlines()[-1]))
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


def part_whole(ssp: Path, quick: bool, baseline_src: Path) -> list[str]:
    spans = (10.0, 100.0) if quick else (10.0, 100.0, 1000.0)
    lines = ["whole-process run_ssp (class-E-60kmh, 1 ms, --quiet): wall s / peak RSS MiB"]
    results: dict[tuple[str, float], tuple[float, float]] = {}
    with tempfile.TemporaryDirectory() as tmp:
        for stop in spans:
            for label, extra in (("no output", ()), ("--output x.csv", ("--output", str(Path(tmp) / "x.csv"),
                                                                        "--force")),
                                 ("--output x.mf4", ("--output", str(Path(tmp) / "x.mf4"), "--force"))):
                wall, rss, code, err = run_measured(run_ssp_argv(ssp, stop, *extra), _env(REPO / "src"))
                results[(label, stop)] = (wall, rss)
                failed = "" if code == 0 else f"  exit {code}: {err[-200:]}"
                lines.append(f"  {stop:6g} s  {label:15s} {wall:7.2f} s  {rss:6.0f} MiB" + failed)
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


def reference(ssp: Path, stop_time_s: float) -> SimulationResult:
    """The in-memory result of an uninterrupted run (what a file's rows must equal to the last bit)."""
    from cargo_cosim.master import SimulationSettings, simulate
    from cargo_cosim.ssp import load_system

    return simulate(load_system(ssp, parameter_set=PARAMETER_SET), SimulationSettings(stop_time_s=stop_time_s))


def csv_rows(path: Path, max_rows: int | None = None, partial: bool = False) -> tuple[bool, list[str], np.ndarray]:
    """(whole rows only, header names, rows as floats) of a CSV (``partial``: read as its readers do, up to the
    last newline; whole is then whether there was a cut row after it)."""
    with open(path, "rb") as handle:
        data = handle.read() if max_rows is None else b"".join(handle.readline() for _ in range(max_rows + 1))
    kept = whole_rows(data) if partial else data
    lines = kept.decode().split("\n")[:-1]
    names = [n.strip('"') for n in lines[0].split(",")]
    cells = [line.split(",") for line in lines[1:]]
    whole = kept == data and all(len(c) == len(names) for c in cells)
    return whole, names, np.array([[float(x) for x in c] for c in cells]).reshape(len(cells), len(names))


def mf4_rows(path: Path, max_rows: int | None = None) -> tuple[bytes, list[str], np.ndarray]:
    """(the IDBLOCK's id_file on disk, names, rows as floats: time first) of an .mf4, read by asammdf."""
    from asammdf import MDF

    with open(path, "rb") as handle:
        ident = handle.read(8)
    with MDF(path) as mdf:
        names = [ch.name for ch in mdf.groups[0].channels if ch.name != "time"]
        signals = [mdf.get(n, record_offset=0, record_count=max_rows) for n in names]
    table = np.column_stack([signals[0].timestamps] + [s.samples.astype(float) for s in signals])
    return ident, ["time"] + names, table


def equal_to(ref: SimulationResult, names: list[str], rows: np.ndarray) -> bool:
    """The rows equal the first rows of ``ref``, every column bit for bit."""
    n = len(rows)
    if n == 0 or n > len(ref.time_s):
        return n == 0
    return bool(np.array_equal(rows[:, 0], ref.time_s[:n])) and all(
        np.array_equal(rows[:, j], ref.column(name)[:n]) for j, name in enumerate(names) if j > 0)


def part_long(ssp: Path, quick: bool, formats: Sequence[str] = ("csv", "mf4")) -> list[str]:
    long_s = 600.0 if quick else 3600.0
    short_s = 60.0
    # the reference goes a bit further: the last row of a run that stops at t lies after a last step shortened by
    # round-off (its time is the stop time), so it is not the row at t of a longer run
    ref = reference(ssp, short_s + 0.01)
    same_run = reference(ssp, short_s)  # the short file, every row, against the same run in memory
    n_compared = round(short_s / 1e-3) + 1
    lines = [(f"long runs: peak RSS of {long_s:g} s against {short_s:g} s (wall s / peak RSS MiB), and the first "
             f"{n_compared} rows against the in-memory result of a {short_s:g} s run")]
    with tempfile.TemporaryDirectory() as tmp:
        rss: dict[tuple[str, float], float] = {}
        for suffix in formats:
            for stop in (short_s, long_s):
                out = Path(tmp) / f"x.{suffix}"
                wall, peak, code, err = run_measured(run_ssp_argv(ssp, stop, "--output", str(out), "--force"),
                                                     _env(REPO / "src"))
                rss[(suffix, stop)] = peak
                size = out.stat().st_size / 2 ** 20 if out.exists() else float("nan")
                same = ""
                n_rows = n_compared if stop == short_s else min(n_compared, round(stop / 1e-3))
                against = same_run if stop == short_s else ref
                if out.exists():
                    if suffix == "csv":
                        _, names, rows = csv_rows(out, max_rows=n_rows)
                    else:
                        ident, names, rows = mf4_rows(out, max_rows=n_rows)
                        same = f"finalized {ident == ID_FINALIZED}, "
                    same += (f"{len(rows)} rows equal to the in-memory run to the last bit: "
                             f"{equal_to(against, names, rows)}")
                lines.append(f"  {stop:6g} s --output x.{suffix}: {wall:7.1f} s, {peak:6.0f} MiB, file {size:.0f} MiB, "
                             f"{same}" + ("" if code == 0 else f", exit {code}: {err[-200:]}"))
                out.unlink(missing_ok=True)
            lines.append(f"  x.{suffix}: peak RSS {long_s:g} s / {short_s:g} s = "
                         f"{rss[(suffix, long_s)] / rss[(suffix, short_s)]:.3f} (target <= 1.2)")
    return lines


def torn_write_probe(tmp: Path) -> str:
    """What a kill -9 inside one large write leaves (the reason readers of a CSV .partial stop at its last
    newline): a child writes 256 MB of rows in one os.write and is killed while the file grows."""
    path = tmp / "probe.csv"
    child = ("import os, sys; data = b'0.123456789,1.5,2.25,3.125\\n' * 10_000_000; "
             "fd = os.open(sys.argv[1], os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o666); print(len(data), flush=True); "
             "os.write(fd, data)")
    proc = subprocess.Popen([sys.executable, "-c", child, str(path)], stdout=subprocess.PIPE, text=True)
    total = int(proc.stdout.readline()) if proc.stdout is not None else 0
    deadline = time.monotonic() + 30
    while (not path.exists() or path.stat().st_size == 0) and time.monotonic() < deadline:
        pass
    proc.kill()
    proc.wait()
    data = path.read_bytes()
    path.unlink()
    cut = not data.endswith(b"\n")
    return (f"torn-write probe: one os.write of {total} bytes killed while the file grew: kept {len(data)} bytes "
            f"({len(data) % 4096} mod 4096), ends inside a row: {cut}")


def part_kills(ssp: Path, quick: bool, formats: Sequence[str] = ("csv", "mf4")) -> list[str]:
    n = 5 if quick else 20
    rng = random.Random(15)
    lines = []
    with tempfile.TemporaryDirectory() as tmp_name:
        tmp = Path(tmp_name)
        lines.append("  " + torn_write_probe(tmp))
        for suffix in formats:
            target = tmp / f"x.{suffix}"
            partial = tmp / f"x.{suffix}.partial"
            kills: list[tuple[bool, bool, str, list[str], np.ndarray]] = []
            for _ in range(n):
                target.write_text("keep me\n")
                partial.unlink(missing_ok=True)
                killed = subprocess.Popen(run_ssp_argv(ssp, 300.0, "--output", str(target), "--force"),
                                          env=_env(REPO / "src"), stdout=subprocess.DEVNULL,
                                          stderr=subprocess.DEVNULL)
                deadline = time.monotonic() + 120  # (under load the start alone can take seconds)
                while not partial.exists() and killed.poll() is None and time.monotonic() < deadline:
                    time.sleep(0.01)
                time.sleep(rng.uniform(0.0, 5.0))
                killed.kill()
                killed.wait()
                kept = target.read_text() == "keep me\n"
                if not partial.exists():
                    kills.append((kept, True, "none", [], np.empty((0, 0))))
                elif suffix == "csv":
                    whole, names, rows = csv_rows(partial, partial=True)
                    kills.append((kept, whole, "whole" if whole else "cut row dropped", names, rows))
                else:
                    try:
                        ident, names, rows = mf4_rows(partial)
                        state = "unfinalized" if ident == ID_UNFINALIZED else ident.decode(errors="replace")
                        kills.append((kept, True, state, names, rows))
                    except Exception as exc:  # noqa: BLE001 - a benchmark reports what it sees
                        kills.append((kept, False, f"asammdf: {exc}", [], np.empty((0, 0))))
            longest = max((len(k[4]) for k in kills), default=0)
            ref = reference(ssp, float(max(k[4][-1, 0] for k in kills if len(k[4]))) + 0.01) if longest else None
            with_rows = [k for k in kills if len(k[4])]
            equal = [ref is not None and equal_to(ref, k[3], k[4]) for k in with_rows]
            lines.append(f"kill -9 x{n} at 0..5 s after the .partial appeared, 300 s run --output x.{suffix}: "
                         "target intact "
                         f"{sum(k[0] for k in kills)}/{n}, .partial opened {sum(k[1] for k in kills)}/{n} "
                         f"({', '.join(sorted({k[2] for k in kills}))}), rows equal to an uninterrupted run's "
                         f"{sum(equal)}/{len(with_rows)} with rows, rows kept {[len(k[4]) for k in kills]}")
            del ref
        for suffix in formats:
            target = tmp / f"x.{suffix}"
            partial = tmp / f"x.{suffix}.partial"
            codes: list[int] = []
            kept_rows: list[int] = []
            results: list[tuple[list[str], np.ndarray]] = []
            bad = finalized = 0
            for _ in range(n):
                target.unlink(missing_ok=True)
                partial.unlink(missing_ok=True)
                proc = subprocess.Popen(run_ssp_argv(ssp, 300.0, "--output", str(target)), env=_env(REPO / "src"),
                                        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
                time.sleep(rng.uniform(0.05, 4.0))
                proc.send_signal(signal.SIGINT)
                _, err = proc.communicate()
                codes.append(proc.returncode)
                bad += ("Traceback" in err) or ("[fatal]" in err) or len(err.strip().splitlines()) != 1
                bad += partial.exists()
                if not target.exists():
                    kept_rows.append(-1)
                    continue
                if suffix == "csv":
                    whole, names, rows = csv_rows(target)
                    bad += not whole
                else:
                    ident, names, rows = mf4_rows(target)
                    finalized += ident == ID_FINALIZED
                kept_rows.append(len(rows))
                results.append((names, rows))
            longest = max((len(r) for _, r in results), default=0)
            ref = reference(ssp, float(max(r[-1, 0] for _, r in results if len(r))) + 0.01) if longest else None
            n_files = len(results)
            results = [(names, rows) for names, rows in results if len(rows)]
            n_equal = sum(ref is not None and equal_to(ref, names, rows) for names, rows in results)
            lines.append(f"SIGINT x{n} at 0.05..4 s --output x.{suffix}: exit codes {sorted(set(codes))}, runs with a "
                         f"traceback/[fatal]/more than one stderr line/cut row/.partial left: {bad}, "
                         + (f"finalized {finalized}/{n_files}, " if suffix == "mf4" else "")
                         + f"rows equal to an uninterrupted run's {n_equal}/{len(results)} with rows, "
                         f"rows kept {kept_rows} "
                         f"(-1: interrupted before the output was opened)")
            del ref
    return lines


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--only", default="sinks,loop,whole", help="parts: sinks, loop, whole, long, kills")
    parser.add_argument("--baseline", default=BASELINE, help="the commit to compare the loop against")
    parser.add_argument("--formats", default="csv,mf4", help="output formats of the long and kills parts")
    parser.add_argument("--rounds", type=int, default=None, help="rounds of the loop part (default 3, --quick 2)")
    args = parser.parse_args()
    ssp = ensure_ssp(None)
    parts = [p.strip() for p in args.only.split(",") if p.strip()]
    formats = [f.strip() for f in args.formats.split(",") if f.strip() in ("csv", "mf4")]
    print(f"bench_streaming on {os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.1f}", flush=True)
    with tempfile.TemporaryDirectory() as tmp:
        baseline_src = baseline_tree(args.baseline, Path(tmp)) if {"loop", "whole"} & set(parts) else Path(tmp)
        for part in parts:
            if part == "sinks":
                lines = part_sinks(ssp, args.quick)
            elif part == "loop":
                lines = part_loop(ssp, args.quick, baseline_src, args.rounds)
            elif part == "whole":
                lines = part_whole(ssp, args.quick, baseline_src)
            elif part == "long":
                lines = part_long(ssp, args.quick, formats)
            elif part == "kills":
                lines = part_kills(ssp, args.quick, formats)
            else:
                raise SystemExit(f"unknown part {part!r}")
            print("\n".join(lines), flush=True)
    print(f"load average at the end {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
