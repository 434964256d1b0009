"""Statistics over the interleaved runs, the tables (plain text and Markdown) and the README section.

Per runner: median of the per-step microseconds over the runs, min..max and the spread (max - min) / median,
both for the wall clock and for the process's CPU time over the loop; median peak RSS, median time outside the
loop (load, unpack, instantiate, initialize, free). Ratios to run_ssp (Gauss-Seidel, our default) and to both
floors are ratios of medians, given as "wall / CPU"; the 1.15x target is judged on the *paired* ratio
run_ssp / floor 2 of each round (both ran back to back in the same round), median over rounds. On a shared
machine the wall clock carries the other processes' load; CPU time mostly does not (it still carries cache and
frequency effects), so both are shown.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Dict, List, Optional, Sequence

from bench_common import median

LABELS = {
    "floor1": "floor 1: 3 doStep, bare loop",
    "floor2": "floor 2: master's GS calls, raw ctypes",
    "floor2-jacobi": "floor 2: master's Jacobi calls, raw ctypes",
    "floor2-native": "floor 2 from C: master's GS calls",
    "floor2-native-jacobi": "floor 2 from C: master's Jacobi calls",
    "run_ssp-gs": "run_ssp Gauss-Seidel",
    "run_ssp-jacobi": "run_ssp Jacobi",
    "run_ssp-gs-python": "run_ssp GS, --loop python",
    "floor2-out10ms": "floor 2: GS calls, output every 10 ms",
    "run_ssp-gs-out10ms": "run_ssp GS, output every 10 ms",
    "fmpy": "FMPy simulate_ssp",
    "libcosim": "libcosim (libcosimpy)",
    "ecos": "ecos (libecosc via ecospy)",
    "monolithic-rk4": "monolithic RK4, pure Python",
}
OURS = "run_ssp-gs"


@dataclass
class RunnerStats:
    runner: str
    us_median: float
    us_min: float
    us_max: float
    cpu_median: float
    cpu_min: float
    cpu_max: float
    n_runs: int
    rss_mib: float
    outside_loop_s: float
    calls: Dict[str, int]
    note: str

    @property
    def spread(self) -> float:
        return (self.us_max - self.us_min) / self.us_median if self.us_median > 0 else math.nan


def summarize(measurements: Dict[str, List[dict]]) -> Dict[str, RunnerStats]:
    out = {}
    for runner, runs in measurements.items():
        ok = [m for m in runs if "error" not in m]
        if not ok:
            continue
        us = [m["loop_s"] / m["n_steps"] * 1e6 for m in ok]
        cpu = [m.get("loop_cpu_s", math.nan) / m["n_steps"] * 1e6 for m in ok]
        out[runner] = RunnerStats(
            runner=runner, us_median=median(us), us_min=min(us), us_max=max(us), cpu_median=median(cpu),
            cpu_min=min(cpu), cpu_max=max(cpu), n_runs=len(ok),
            rss_mib=median([m["peak_rss_mib"] for m in ok]),
            outside_loop_s=median([m["total_s"] - m["loop_s"] for m in ok]),
            calls=ok[0].get("calls_per_step", {}), note=ok[0].get("note", ""))
    return out


def paired_ratio(measurements: Dict[str, List[dict]], a: str, b: str, key: str = "loop_s") -> Optional[List[float]]:
    """Per round: per-step ``key`` (loop_s or loop_cpu_s) of ``a`` / that of ``b`` (rounds where both ran)."""
    ra, rb = measurements.get(a, []), measurements.get(b, [])
    out = []
    for ma, mb in zip(ra, rb):
        if "error" in ma or "error" in mb:
            continue
        out.append((ma.get(key, math.nan) / ma["n_steps"]) / (mb.get(key, math.nan) / mb["n_steps"]))
    return out or None


def _ratio(stats: Dict[str, RunnerStats], runner: str, base: str) -> str:
    if runner not in stats or base not in stats:
        return "-"
    a, b = stats[runner], stats[base]
    return f"{a.us_median / b.us_median:.2f} / {a.cpu_median / b.cpu_median:.2f}"


def cost_rows(stats: Dict[str, RunnerStats], order: Sequence[str]) -> List[List[str]]:
    rows = []
    for runner in order:
        if runner not in stats:
            continue
        s = stats[runner]
        cpu_spread = (s.cpu_max - s.cpu_min) / s.cpu_median if s.cpu_median > 0 else math.nan
        rows.append([LABELS.get(runner, runner), f"{s.us_median:.1f}", f"{s.us_min:.1f}..{s.us_max:.1f}",
                     f"{100 * s.spread:.0f}%", f"{s.cpu_median:.1f}", f"{s.cpu_min:.1f}..{s.cpu_max:.1f}",
                     f"{100 * cpu_spread:.0f}%", f"{s.rss_mib:.0f}", f"{s.outside_loop_s:.2f}",
                     _ratio(stats, runner, OURS), _ratio(stats, runner, "floor1"), _ratio(stats, runner, "floor2")])
    return rows


COST_HEADER = ["runner", "wall us/step", "min..max", "spread", "CPU us/step", "min..max", "spread", "peak RSS MiB",
               "outside loop s", "x run_ssp (wall / CPU)", "x floor 1", "x floor 2"]
ACC_HEADER = ["set", "runner", "algorithm", "h ms", "extrapolation", "max |z_cargo err| um", "rel. to max|z|",
              "max |tension err| N", "FMI calls per sim. s", "wall s"]


def accuracy_rows(rows) -> List[List[str]]:
    out = []
    for r in rows:
        tension = "-" if math.isnan(r.tension_error_N) else f"{r.tension_error_N:.3g}"
        out.append([r.parameter_set, r.runner, r.algorithm, f"{r.step_size_s * 1e3:g}", r.extrapolation,
                    f"{r.z_cargo_error_m * 1e6:.3g}",
                    f"{r.z_cargo_error_m / r.z_cargo_max_m:.1e}", tension,
                    f"{r.calls_per_s:.0f}" if r.calls_per_s else "-", f"{r.wall_s:.2f}" if r.wall_s else "-"])
    return out


def text_table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    widths = [max(len(str(x)) for x in col) for col in zip(header, *rows)]
    fmt = lambda cells: "  ".join(str(c).rjust(w) if i else str(c).ljust(w)  # noqa: E731
                                  for i, (c, w) in enumerate(zip(cells, widths)))
    return "\n".join([fmt(header), fmt(["-" * w for w in widths])] + [fmt(r) for r in rows])


def markdown_table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    rule = "|".join("---" if i == 0 else "---:" for i in range(len(header)))
    lines = ["| " + " | ".join(header) + " |", "|" + rule + "|"]
    lines += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return "\n".join(lines)


START, END = "<!-- bench:start -->", "<!-- bench:end -->"


def write_section(markdown: str, readme: Path, fallback: Path) -> Path:
    """Replace the text between the bench markers of ``readme``; without markers write ``fallback`` instead."""
    text = readme.read_text(encoding="utf-8") if readme.is_file() else ""
    if START in text and END in text:
        new = re.sub(re.escape(START) + r".*?" + re.escape(END), lambda _: f"{START}\n{markdown}\n{END}", text,
                     count=1, flags=re.S)
        readme.write_text(new, encoding="utf-8")
        return readme
    fallback.parent.mkdir(parents=True, exist_ok=True)
    fallback.write_text("# Benchmarks\n\n" + markdown + "\n", encoding="utf-8")
    return fallback


PIVOT_HEADER = ["set", "algorithm", "h ms", "z_cargo err um: none", "linear", "quadratic", "tension err N: none",
                "linear", "quadratic", "FMI calls per sim. s", "road known at t_k only: z err um"]


def accuracy_pivot_rows(rows) -> List[List[str]]:
    """One row per (set, algorithm, h): the three extrapolations side by side (for the README)."""
    def cell(x: float, scale: float = 1.0) -> str:
        return "-" if x is None or math.isnan(x) else f"{x * scale:.3g}"

    out = []
    keyed = {(r.parameter_set, r.algorithm, round(r.step_size_s * 1e3, 6), r.extrapolation): r
             for r in rows if r.runner == "run_ssp"}
    floors = {(r.parameter_set, round(r.step_size_s * 1e3, 6)): r for r in rows if r.runner != "run_ssp"}
    for (pset, alg, h_ms) in dict.fromkeys((k[0], k[1], k[2]) for k in keyed):
        got = [keyed.get((pset, alg, h_ms, ex)) for ex in ("none", "linear", "quadratic")]
        floor = floors.get((pset, h_ms))
        calls = sorted({int(round(g.calls_per_s)) for g in got if g is not None})
        out.append([pset, alg, f"{h_ms:g}"]
                   + [cell(g.z_cargo_error_m if g else None, 1e6) for g in got]
                   + [cell(g.tension_error_N if g else None) for g in got]
                   + [" / ".join(str(c) for c in calls), cell(floor.z_cargo_error_m if floor else None, 1e6)])
    return out
