"""``cargo-cosim verify [--out DIR]``: run the cross-tool verification outside pytest and write its report.

Runs every check of :mod:`cargo_cosim.verification.suite` on ``ssp/build/system.ssp`` (or ``--ssp``), writes
``DIR/report.md`` (a table per check: tool, quantity, value, reference, error, tolerance, pass) and the figures
under ``DIR/figures/``, and exits 0 only when every row passes (1 otherwise, 2 on bad input).

Third-party hosts are compared value for value with our Jacobi run; for outputs with direct feedthrough, ecos
(which records them after the inputs of t_k are set, as our master does) with our raw rows, libcosim and FMPy
(which record them right after doStep, inputs of t_(k-1)) with our rows rebuilt as stale
(:mod:`cargo_cosim.verification.feedthrough`).
"""

from __future__ import annotations

import argparse
import shlex
import sys
from pathlib import Path

from ..errors import OptionError

DEFAULT_SSP = Path("ssp/build/system.ssp")
DEFAULT_OUT = Path("verification-report")
SECTION_KEYS = ("analytical", "monolithic", "convergence", "third-party", "fmu-alone", "swap", "paper", "six-dof",
                "six-dof-mujoco")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT, metavar="DIR",
                        help=f"folder for report.md and figures/ (default: {DEFAULT_OUT})")
    parser.add_argument("--ssp", type=Path, default=DEFAULT_SSP, metavar="SYSTEM.ssp",
                        help=f"the packed system (default: {DEFAULT_SSP}, written by `cargo-cosim build`)")
    parser.add_argument("--only", action="append", choices=SECTION_KEYS, metavar="SECTION",
                        help=f"run only this section (repeatable; one of {', '.join(SECTION_KEYS)})")
    parser.add_argument("--quick", action="store_true", help="shorter records (a smoke run; tolerances unchanged)")
    parser.add_argument("--no-c-vehicle", action="store_true", help="skip the C-vehicle swap (no C compiler)")


def run(args: argparse.Namespace) -> int:
    from ..report.verify_report import write_report
    from ..verification.rows import format_rows
    from ..verification.suite import SuiteSettings, run_suite

    ssp = Path(args.ssp)
    if not ssp.is_file():
        raise OptionError(f"--ssp {ssp}: no such file (run `cargo-cosim build` first to pack it)")
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise OptionError(f"--out {out}: exists and is not a folder")
    settings = SuiteSettings(ssp_path=ssp.resolve(), out_dir=out.resolve(), quick=args.quick,
                             c_vehicle=not args.no_c_vehicle)
    result = run_suite(settings, progress=lambda m: print(m, flush=True), only=args.only,
                       terminal=sys.stderr.isatty())
    command = "cargo-cosim verify " + " ".join(shlex.quote(a) for a in sys.argv[2:])
    report = write_report(settings.out_dir, result.sections, ssp, command.strip())
    failed = [r for r in result.rows if not r.passed]
    if failed:
        print(format_rows(failed))
        for r in failed:
            if r.note:
                print(f"  {r.tool}: {r.quantity}: {r.note}")
    print(f"wrote {report} ({len(result.rows)} rows, {len(failed)} failing)")
    return 0 if result.passed else 1
