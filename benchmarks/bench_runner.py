"""Benchmark of run_ssp against its floors and peers, on the class-E set of ssp/build/system.ssp (issue 5).

    python benchmarks/bench_runner.py            # 100 s simulated at h = 1 ms (100 000 macro steps), 5 rounds
    python benchmarks/bench_runner.py --quick    # 10 s simulated, 5 rounds, accuracy over 10 s
    python benchmarks/bench_runner.py --write-readme   # also put the tables into README.md's bench section

Runners (each run in a fresh process, :mod:`bench_worker`), interleaved: round 1 runs A B C ..., round 2 again
A B C ..., so slow drifts of the machine's load hit every runner alike:

floor 1 (the three doStep calls in a bare loop), floor 2 (the exact FMI calls of our master per step through raw
ctypes pointers: Gauss-Seidel and Jacobi), floor 2 from C (the same calls and copies run by run_ssp's C
interpreter: what the FMUs themselves cost), run_ssp Gauss-Seidel and Jacobi (default native loop) and
Gauss-Seidel with --loop python, FMPy simulate_ssp, libcosim, ecos,
and the monolithic solution (pure-Python RK4 of the same equations). Prints per-step microseconds (median,
min..max, spread over the rounds), peak RSS, every runner's ratio to run_ssp and to both floors; then the
accuracy table (max z_cargo and max tension error against the monolithic solution for h = 1, 2, 5, 10 ms, with
and without input extrapolation), the whole-process run_ssp time of a 1 s simulation, and the targets.
A benchmark, not a test: nothing here asserts a time.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import time
from dataclasses import asdict
from pathlib import Path
from typing import Dict, List

import bench_report as report
from bench_common import REPO, Case, ensure_ssp, median

RUNNERS = ("floor1", "floor2", "floor2-jacobi", "floor2-native", "floor2-native-jacobi", "run_ssp-gs", "run_ssp-jacobi",
           "run_ssp-gs-python", "floor2-out10ms", "run_ssp-gs-out10ms", "fmpy", "libcosim", "ecos", "monolithic-rk4")
WORKER = Path(__file__).resolve().parent / "bench_worker.py"


def run_one(runner: str, case: Case) -> dict:
    proc = subprocess.run([sys.executable, str(WORKER), runner, case.to_json()], capture_output=True, text=True)
    for line in proc.stdout.splitlines():
        if line.startswith("BENCH-RESULT "):
            return json.loads(line[len("BENCH-RESULT "):])
    tail = (proc.stderr.strip().splitlines() or [f"exit code {proc.returncode}"])[-1]
    return {"runner": runner, "error": tail[-300:]}


def interleaved_per_step(cases: Dict[str, Case], runners, runs: int, width: int = 13) -> Dict[tuple, float]:
    """Round r runs every runner on every case (in that order), each in a fresh process, so slow drifts of the
    machine's load hit every pair alike; returns the median us/step per (case name, runner), printing each run."""
    per_step: Dict[tuple, List[float]] = {(s, r): [] for s in cases for r in runners}
    for rnd in range(1, runs + 1):
        for runner in runners:
            for system, case in cases.items():
                m = run_one(runner, case)
                if "error" in m:
                    print(f"  round {rnd} {runner} {system}: FAILED: {m['error']}")
                    continue
                us = m["loop_s"] / m["n_steps"] * 1e6
                per_step[(system, runner)].append(us)
                print(f"  round {rnd} {runner:{width}s} {system:9s} {us:8.2f} us/step")
    return {k: median(v) for k, v in per_step.items() if v}


def check_agreement(measurements: Dict[str, List[dict]], say) -> None:
    """Floor 2 must end where run_ssp ends (same calls, same values): compare the final values."""
    for floor, ours in (("floor2", "run_ssp-gs"), ("floor2-jacobi", "run_ssp-jacobi"),
                        ("floor2-native", "run_ssp-gs"), ("floor2-native-jacobi", "run_ssp-jacobi"),
                        ("floor2", "run_ssp-gs-python"), ("floor2-out10ms", "run_ssp-gs-out10ms")):
        a = next((m for m in measurements.get(floor, []) if "error" not in m), None)
        b = next((m for m in measurements.get(ours, []) if "error" not in m), None)
        if a is None or b is None:
            continue
        common = sorted(set(a["final"]) & set(b["final"]))
        worst = max((abs(a["final"][k] - b["final"][k]) for k in common), default=float("nan"))
        note = b.get("note", "")
        extrapolating = note.startswith("extrapolation=") and not note.startswith("extrapolation=none")
        verdict = ("identical: floor 2 replays the master exactly" if worst == 0.0 else
                   f"the calls are the master's; the values differ because floor 2 copies without the master's "
                   f"input extrapolation ({b['note']})" if extrapolating else "NOT identical")
        say(f"  {floor} vs {ours}: {len(common)} final values compared, largest difference {worst:.3g} ({verdict})")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="10 s simulated instead of 100 s (accuracy too)")
    parser.add_argument("--stop-time", type=float, help="simulated seconds per run (default 100, --quick 10)")
    parser.add_argument("--runs", type=int, default=5, help="interleaved rounds (default 5)")
    parser.add_argument("--runners", default=",".join(RUNNERS), help=f"comma separated subset of {','.join(RUNNERS)}")
    parser.add_argument("--accuracy-stop-time", type=float,
                        help="simulated seconds of the accuracy runs (default 20, --quick 10)")
    parser.add_argument("--accuracy-sets", default="class-E-60kmh,harmonic-class-E-60kmh,paper-sine",
                        help="parameter sets of the accuracy tables (default class-E-60kmh,harmonic-class-E-60kmh,"
                             "paper-sine; the targets are judged on the two class E sets)")
    parser.add_argument("--no-accuracy", action="store_true")
    parser.add_argument("--no-startup", action="store_true")
    parser.add_argument("--ssp", type=Path, help="system archive (default ssp/build/system.ssp, else packed)")
    parser.add_argument("--json", type=Path, help="write every measurement as JSON here")
    parser.add_argument("--write-readme", action="store_true",
                        help="write the tables into README.md between the bench markers (else docs/benchmarks.md)")
    parser.add_argument("--from-json", type=Path, metavar="RUN.json",
                        help="measure nothing: print (and with --write-readme write) the tables of a --json file")
    parser.add_argument("--rerun-accuracy", action="store_true",
                        help="with --from-json: measure the accuracy rows again (same sets and length; they depend on "
                             "the road realizations, the speed tables do not), keep the rest, save with --json")
    args = parser.parse_args(argv)
    if args.from_json is not None:
        saved = json.loads(args.from_json.read_text(encoding="utf-8"))
        if args.rerun_accuracy:
            from bench_accuracy import accuracy_table

            ssp = ensure_ssp(args.ssp)
            sets = list(dict.fromkeys(a["parameter_set"] for a in saved.get("accuracy", [])))
            acc_stop = saved.get("accuracy_stop_s", 20.0)
            print(f"accuracy over {acc_stop:g} s against the monolithic solution, sets {', '.join(sets)}:")
            accuracy = []
            for pset in sets:
                accuracy += accuracy_table(Case(str(ssp), acc_stop, 1e-3, pset), progress=print)
            saved["accuracy"] = [asdict(a) for a in accuracy]
            saved["accuracy_rerun"] = {
                "command": "python benchmarks/bench_runner.py " + " ".join(argv if argv is not None else sys.argv[1:]),
                "date_utc": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())}
            if args.json:
                args.json.write_text(json.dumps(saved, indent=1), encoding="utf-8")
        return render(saved, args.write_readme)
    stop = args.stop_time or (10.0 if args.quick else 100.0)
    acc_stop = args.accuracy_stop_time or (10.0 if args.quick else 20.0)
    runners = [r.strip() for r in args.runners.split(",") if r.strip()]
    unknown = [r for r in runners if r not in RUNNERS]
    if unknown or args.runs < 1:
        parser.error(f"unknown runner(s) {unknown}" if unknown else "--runs must be >= 1")
    ssp = ensure_ssp(args.ssp)
    case = Case(str(ssp), stop, 1e-3)
    command = "python benchmarks/bench_runner.py " + " ".join(argv if argv is not None else sys.argv[1:])
    load0 = os.getloadavg()
    say = print
    say(f"bench: {ssp} (class-E-60kmh), {stop:g} s at h = 1 ms = {case.n_steps} macro steps, {args.runs} rounds, "
        f"{os.cpu_count()} CPUs, load average {load0[0]:.2f}")

    measurements: Dict[str, List[dict]] = {r: [] for r in runners}
    started = time.perf_counter()
    for rnd in range(1, args.runs + 1):
        for runner in runners:
            m = run_one(runner, case)
            measurements[runner].append(m)
            if "error" in m:
                say(f"  round {rnd} {runner}: FAILED: {m['error']}")
            else:
                say(f"  round {rnd} {runner:15s} {m['loop_s'] / m['n_steps'] * 1e6:8.1f} us/step wall "
                    f"{m['loop_cpu_s'] / m['n_steps'] * 1e6:8.1f} CPU  (loop {m['loop_s']:.2f} s of "
                    f"{m['total_s']:.2f} s, {m['peak_rss_mib']:.0f} MiB)")
    cost_wall = time.perf_counter() - started
    load1 = os.getloadavg()

    accuracy = []
    if not args.no_accuracy:
        from bench_accuracy import accuracy_table

        say(f"\naccuracy over {acc_stop:g} s against the monolithic solution:")
        for pset in [p.strip() for p in args.accuracy_sets.split(",") if p.strip()]:
            accuracy += accuracy_table(Case(str(ssp), acc_stop, 1e-3, pset), progress=say)

    startup = None
    if not args.no_startup:
        from bench_startup import whole_process

        say("\nwhole-process run_ssp, 1 s simulated ...")
        startup = whole_process(ssp, runs=args.runs)

    saved = {"case": asdict(case), "runners": runners, "runs": args.runs, "command": command,
             "load_before": load0[0], "load_after": load1[0], "cost_wall_s": cost_wall, "accuracy_stop_s": acc_stop,
             "date_utc": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()), "cpus": os.cpu_count(),
             "python": f"{platform.python_implementation()} {platform.python_version()}",
             "measurements": measurements, "accuracy": [asdict(a) for a in accuracy], "startup": startup}
    if args.json:
        args.json.write_text(json.dumps(saved, indent=1), encoding="utf-8")
    return render(saved, args.write_readme)


def render(saved: dict, write_readme: bool, say=print) -> int:
    """Print the tables and targets of one collected run (and write them into the README section)."""
    from bench_accuracy import AccuracyRow

    measurements = saved["measurements"]
    runners = saved.get("runners", list(measurements))
    accuracy = [AccuracyRow(**a) for a in saved.get("accuracy", [])]
    startup = saved.get("startup")
    case = Case(**saved["case"])
    say("")
    check_agreement(measurements, say)
    stats = report.summarize(measurements)
    rows = report.cost_rows(stats, runners)
    say("")
    say(report.text_table(report.COST_HEADER, rows))
    for r in ("floor1", "floor2", "floor2-jacobi", "floor2-out10ms"):
        if r in stats:
            say(f"  FMI calls per step, {r}: {', '.join(f'{k} {v}' for k, v in stats[r].calls.items())}")
    if accuracy:
        say(f"\naccuracy over {saved.get('accuracy_stop_s', 0):g} s against the monolithic solution:")
        say(report.text_table(report.ACC_HEADER, report.accuracy_rows(accuracy)))
    if startup:
        say(f"\nwhole-process run_ssp, 1 s simulated: warm cache median {startup['warm_median_s']:.2f} s "
            f"({startup['warm_min_s']:.2f}..{startup['warm_max_s']:.2f}), cold cache {startup['cold_s']:.2f} s"
            f"\n  {startup['command']}")
        for failure in startup.get("failures", []):
            say(f"  FAILED run: {failure}")
    targets = evaluate_targets(stats, measurements, accuracy, startup)
    say("\ntargets:")
    for line in targets:
        say("  " + line)
    say(f"\ncost rounds took {saved.get('cost_wall_s', 0):.0f} s; load average {saved.get('load_before', 0):.2f} "
        f"at start, {saved.get('load_after', 0):.2f} after the rounds")
    if write_readme:
        md = markdown(saved, case, stats, rows, accuracy, startup, targets)
        where = report.write_section(md, REPO / "README.md", REPO / "docs" / "benchmarks.md")
        say(f"wrote the tables into {where}")
    return 0


def evaluate_targets(stats, measurements, accuracy, startup) -> List[str]:
    out = []

    def have(*names):
        return all(n in stats for n in names)

    # the floor 2 (the calls from Python through ctypes), the same calls from C (the strict floor: what
    # the FMUs cost), and the Python backend against the Python floor
    for ours, floor in (("run_ssp-gs", "floor2"), ("run_ssp-jacobi", "floor2-jacobi"),
                        ("run_ssp-gs", "floor2-native"), ("run_ssp-jacobi", "floor2-native-jacobi"),
                        ("run_ssp-gs-python", "floor2"), ("run_ssp-gs-out10ms", "floor2-out10ms")):
        if have(ours, floor):
            paired = report.paired_ratio(measurements, ours, floor)
            paired_cpu = report.paired_ratio(measurements, ours, floor, "loop_cpu_s")
            r, rc = median(paired), median(paired_cpu)
            verdict = "met" if max(r, rc) <= 1.15 else "met on CPU time" if rc <= 1.15 else "NOT met"
            if ours == "run_ssp-gs-python":  # the fallback backend, not run_ssp's default: shown, not judged
                verdict = "info"
            out.append(f"[{verdict}] {ours} / {floor} <= 1.15: paired median wall {r:.3f} (rounds {min(paired):.3f}.."
                       f"{max(paired):.3f}), CPU {rc:.3f} (rounds {min(paired_cpu):.3f}..{max(paired_cpu):.3f})")
    for peer, factor in (("fmpy", 2.0), ("libcosim", 8.0)):
        if have("run_ssp-gs", peer):
            r = stats[peer].us_median / stats["run_ssp-gs"].us_median
            rc = stats[peer].cpu_median / stats["run_ssp-gs"].cpu_median
            verdict = "met" if min(r, rc) >= factor else "met on wall time" if r >= factor else "NOT met"
            out.append(f"[{verdict}] run_ssp >= {factor:g}x faster than {peer}: wall {r:.2f}x, CPU {rc:.2f}x")
    if "floor2" in stats:
        c = stats["floor2"].calls
        out.append("[info] our FMI calls per step (GS): " + ", ".join(f"{k} {v}" for k, v in c.items()))
    if accuracy:
        for pset in dict.fromkeys(a.parameter_set for a in accuracy):
            rows = [a for a in accuracy if a.parameter_set == pset]
            tag = f" ({pset})" if "class-E" in pset else f" (extra, {pset})"
            for alg in ("gauss-seidel", "jacobi"):
                base = next((a for a in rows if a.runner == "run_ssp" and a.algorithm == alg
                             and abs(a.step_size_s - 1e-3) < 1e-12 and a.extrapolation == "none"), None)
                for ex in ("linear", "quadratic"):
                    big = next((a for a in rows if a.runner == "run_ssp" and a.algorithm == alg
                                and abs(a.step_size_s - 1e-2) < 1e-12 and a.extrapolation == ex), None)
                    if base and big:
                        ok = big.z_cargo_error_m <= base.z_cargo_error_m
                        out.append(f"[{'met' if ok else 'NOT met'}]{tag} {alg}: 10 ms {ex} max z_cargo error "
                                   f"{big.z_cargo_error_m * 1e6:.3g} um <= 1 ms none "
                                   f"{base.z_cargo_error_m * 1e6:.3g} um")
            floor = next((a for a in rows if a.runner == "road known at t_k only"
                          and abs(a.step_size_s - 1e-2) < 1e-12), None)
            if floor:
                out.append(f"[info]{tag} 10 ms road-information floor (monolithic RK4 fed the road only at t_k, "
                           f"linear in between): {floor.z_cargo_error_m * 1e6:.3g} um max z_cargo error")
    if startup:
        ok = startup["warm_median_s"] < 1.5
        out.append(f"[{'met' if ok else 'NOT met'}] whole-process run_ssp 1 s < 1.5 s: warm median "
                   f"{startup['warm_median_s']:.2f} s (cold cache {startup['cold_s']:.2f} s)")
    return out


def markdown(saved, case, stats, rows, accuracy, startup, targets) -> str:
    acc_stop = saved.get("accuracy_stop_s", 0.0)
    lines = [f"Made by `{saved.get('command', '').strip()}` on {saved.get('date_utc', '?')} "
             f"({saved.get('python', '?')}, "
             f"{saved.get('cpus', '?')} CPUs, load average {saved.get('load_before', 0):.1f} before / "
             f"{saved.get('load_after', 0):.1f} after: a shared machine, so wall times carry other processes' load "
             f"and CPU times are shown too): class-E-60kmh, {case.stop_time_s:g} s at h = 1 ms ({case.n_steps} "
             f"macro steps), {saved.get('runs', '?')} interleaved rounds, each run in a fresh process; time of the "
             "stepping loop only (see benchmarks/bench_worker.py). Ratios are \"wall / CPU\". Floor 1: the three "
             "doStep calls in a bare loop. Floor 2: the exact FMI calls run_ssp issues per step (traced from the "
             "master, same value references and order), replayed through the raw ctypes function pointers with "
             "preallocated arrays and plain copies (run_ssp's default linear input extrapolation is arithmetic on "
             "top of the same calls, counted as master overhead; without extrapolation floor 2 ends bit for bit "
             "where run_ssp ends, which the benchmark checks). Floor 2 from C: the same calls and copies run by "
             "run_ssp's own C interpreter, i.e. what the FMUs themselves cost; run_ssp's default loop is that "
             "interpreter (`--loop native`), so floor 2 from C is its true floor and the ctypes floor 2 the floor of "
             "any master that steps from Python (`--loop python` is measured against it). Every runner records "
             "every output at every step unless its name says otherwise; run_ssp runs with its defaults (linear "
             "extrapolation, native loop).", "",
             report.markdown_table(report.COST_HEADER, rows), ""]
    if "floor2" in stats:
        lines.append("FMI calls per macro step of run_ssp (= floor 2): "
                     + ", ".join(f"{k} {v}" for k, v in stats["floor2"].calls.items()) + ".")
        lines.append("")
    if accuracy and saved.get("accuracy_rerun"):
        rerun = saved["accuracy_rerun"]
        lines += [f"The accuracy rows below were measured again by `{rerun['command'].strip()}` on "
                  f"{rerun['date_utc']} (the road realizations changed: portable random generator); the speed "
                  "tables above are those of the run named first.", ""]
    if accuracy:
        lines += [f"Accuracy against the monolithic solution (LSODA, rtol 1e-10) over {acc_stop:g} s: max over every "
                  "communication point of |z_cargo - z_ref| and |tension_max - tension_ref|, per input extrapolation; "
                  "the last column is the monolithic RK4 (1 ms) fed the road only at the communication points, "
                  "linear in between: the best any master that samples the road output can do (at 1 ms: the RK4's "
                  "own error). harmonic-class-E-60kmh is the same class E spectrum by harmonic superposition over "
                  "ISO 8608's band (0.011..2.83 cycles/m: content up to 47 Hz at 60 km/h); the filtered white noise of "
                  "class-E-60kmh keeps its n^-2 spectrum up to its 1 ms grid (30 cycles/m), which a 10 ms step "
                  "aliases. paper-sine is an extra set with a smooth road.", "",
                  report.markdown_table(report.PIVOT_HEADER, report.accuracy_pivot_rows(accuracy)), ""]
    if startup:
        lines += [f"Whole-process `{startup['command']}`: warm cache median {startup['warm_median_s']:.2f} s "
                  f"({startup['warm_min_s']:.2f}..{startup['warm_max_s']:.2f}), cold cache {startup['cold_s']:.2f} s."
                  + "".join(f" FAILED run: {f}." for f in startup.get("failures", [])), ""]
    lines += ["Targets (the goals set for run_ssp's speed and accuracy):", ""] + [f"- {t}" for t in targets]
    return "\n".join(lines)


if __name__ == "__main__":
    sys.exit(main())
