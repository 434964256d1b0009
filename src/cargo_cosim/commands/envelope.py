"""``cargo-cosim envelope SYSTEM.ssp``: the safe-speed envelope over speeds x ISO 8608 road classes, on Dask."""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from ..errors import OptionError
from ..sweep.aggregate import ENVELOPE_FIELDS, envelope_rows, safe_speed_per_class
from ..sweep.cases import make_cases, parse_road_classes, parse_speeds_kmh
from ..sweep.store import write_csv
from ..sweep.worker import ROAD_PROFILE_FILTERED_NOISE, ROAD_PROFILE_HARMONIC, SweepSettings


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("system", metavar="SYSTEM.ssp", help="the SSP system (archive, folder or .ssd)")
    parser.add_argument("--speeds", default="30:90:15",
                        help="km/h: a list 40,60,80 or start:stop:step (default 30:90:15)")
    parser.add_argument("--classes", default="A-H", help="ISO 8608 classes, e.g. A-H or C,E (default A-H)")
    parser.add_argument("--seeds", type=int, default=3, help="road realizations per speed x class (default 3)")
    parser.add_argument("--base-seed", type=int, default=1, help="first road seed (default 1)")
    parser.add_argument("--stop-time", type=float, default=20.0, help="simulated time per case [s] (default 20)")
    parser.add_argument("--step-size", type=float, default=None, help="communication step [s] (default: the system's)")
    parser.add_argument("--parameter-set", default=None, help="parameter set NAME or FILE.ssv (as run_ssp)")
    parser.add_argument("--variant", default=None, help="variant .ssd of the system (as run_ssp)")
    parser.add_argument("--set", dest="overrides", action="append", default=[], metavar="COMP.VAR=VALUE",
                        help="override a start value in every case (as run_ssp); repeatable")
    parser.add_argument("--road-generator", choices=("filtered-noise", "harmonic"), default="filtered-noise",
                        help="ISO 8608 generator of the RoadProfile FMU: the paper's filtered white noise (default) "
                             "or harmonic superposition")
    parser.add_argument("--road-component", default="road", help="name of the RoadProfile component (default road)")
    parser.add_argument("--scheduler", default=None, metavar="ADDRESS",
                        help="an existing Dask scheduler, e.g. tcp://10.0.0.5:8786 (default: a local cluster)")
    parser.add_argument("--workers", type=int, default=2, help="worker processes of the local cluster (default 2)")
    parser.add_argument("--out", type=Path, default=Path("envelope"), help="output folder (default ./envelope)")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    parser.add_argument("--keep-failed", action="store_true",
                        help="on resume, do not run failed cases again (default: they are retried)")
    parser.add_argument("--restart", action="store_true",
                        help="start a new sweep in --out even if it holds one made with other options or another "
                             "archive (the old cases.csv becomes cases.csv.old)")


def run(args: argparse.Namespace) -> int:
    from ..sweep.engine import run_sweep

    if not Path(args.system).exists():
        raise OptionError(f"{args.system}: no such file or folder")
    if Path(args.out).exists() and not Path(args.out).is_dir():
        raise OptionError(f"--out {args.out}: exists and is not a folder (the envelope writes a folder)")
    if not (math.isfinite(args.stop_time) and args.stop_time > 0):
        raise OptionError(f"--stop-time {args.stop_time}: must be a finite number > 0 s")
    if args.step_size is not None and not (math.isfinite(args.step_size) and args.step_size > 0):
        raise OptionError(f"--step-size {args.step_size}: must be a finite number > 0 s")
    if args.workers < 1:
        raise OptionError(f"--workers {args.workers}: need at least 1")
    speeds = parse_speeds_kmh(args.speeds)
    classes = parse_road_classes(args.classes)
    cases = make_cases(speeds, classes, args.seeds, args.base_seed)
    settings = SweepSettings(
        system_path=str(Path(args.system).resolve()),
        stop_time_s=args.stop_time,
        step_size_s=args.step_size,
        parameter_set=args.parameter_set,
        variant=args.variant,
        overrides=tuple(args.overrides),
        road_component=args.road_component,
        road_profile=ROAD_PROFILE_HARMONIC if args.road_generator == "harmonic" else ROAD_PROFILE_FILTERED_NOISE,
    )
    rows = run_sweep(settings, cases, args.out, scheduler=args.scheduler, workers=args.workers,
                     progress=not args.quiet, retry_failed=not args.keep_failed, restart=args.restart)
    env = envelope_rows(rows)
    write_csv(args.out / "envelope.csv", ENVELOPE_FIELDS, env)
    from ..report.heatmap import envelope_heatmap

    envelope_heatmap(env, args.out / "envelope.png")
    failed = [r for r in rows if r["status"] != "ok"]
    print(f"{len(rows)} cases ({len(failed)} failed) -> {args.out / 'cases.csv'}, {args.out / 'envelope.csv'}, "
          f"{args.out / 'envelope.png'}")
    for r in failed[:5]:
        print(f"  failed {r['case_id']}: {r['error']}")
    print("highest speed tried with P95 utilization < 1, no slack, no overload:")
    for road_class, info in sorted(safe_speed_per_class(env).items()):
        speed = info["highest_safe_speed_kmh"]
        text = "none of the speeds tried" if speed is None else f"{speed:g} km/h"
        if info["unsafe_below"]:
            text += " (but a slower speed was unsafe)"
        print(f"  class {road_class}: {text}")
    return 0 if not failed else 1
