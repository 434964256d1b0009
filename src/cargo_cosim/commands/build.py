"""``cargo-cosim build``: build the FMUs into fmus/build (then, added by the lead, the SSP and the C FMU).

Steps, in order; each prints what it wrote:
1. the three Python FMUs RoadProfile, VehicleSuspension, CargoSecuring (``cargo_cosim.fmi.build.build_all``);
2. (lead) compile the C FMU;
3. (lead) pack ssp/build/system.ssp from ssp/ and the FMUs of step 1.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from ..errors import OptionError


def add_arguments(parser: argparse.ArgumentParser) -> None:
    from ..fmi.build import DEFAULT_OUT_DIR, MODELS  # noqa: PLC0415 - keep `cargo-cosim --help` cheap

    parser.add_argument("--out-dir", type=Path, default=DEFAULT_OUT_DIR,
                        help=f"folder for the .fmu files (default: {DEFAULT_OUT_DIR})")
    parser.add_argument("--only", action="append", choices=MODELS, metavar="MODEL",
                        help=f"build only this FMU (repeatable; one of {', '.join(MODELS)})")


def run(args: argparse.Namespace) -> int:
    from ..fmi.build import build_fmu, model_scripts  # noqa: PLC0415

    out_dir = Path(args.out_dir)
    if out_dir.exists() and not out_dir.is_dir():
        raise OptionError(f"--out-dir {out_dir} exists and is not a folder")
    scripts = model_scripts()
    chosen = args.only or list(scripts)
    # -- step 1: the Python FMUs
    built = {}
    for name in chosen:
        built[name] = build_fmu(scripts[name], out_dir)
        print(f"built {built[name]}")
    # -- step 2 (lead): compile the C FMU here, e.g. `built["VehicleSuspensionC"] = build_c_fmu(...)`
    # -- step 3 (lead): pack ssp/build/system.ssp here from ssp/ and `built`
    return 0
