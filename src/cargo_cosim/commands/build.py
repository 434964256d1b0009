"""``cargo-cosim build``: build the FMUs into models/build and pack ssp/build/system.ssp.

Steps, in order; each prints what it wrote:
1. the Python FMUs, one per model script in fmus/ (``cargo_cosim.fmi.build``); with ``--update-readme`` also
   README.md's section "Using the FMUs in another simulator" (``cargo_cosim.fmi.usage_doc``);
2. the native C FMUs (``cargo_cosim.fmi.native``): each model of ``fmus/c`` as ``<Model>C.fmu`` (FMI 2.0) and
   ``<Model>C3.fmu`` (FMI 3.0), linux64 and win64 (MinGW-w64); a missing compiler is one line and the rest is
   built; skipped by ``--no-c``;
3. ``ssp/build/system.ssp`` from ssp/ (SystemStructure.ssd, the variants, resources/*.ssv) and every FMU built
   (skipped when ``--only`` builds a subset: the archive must hold every component source of every variant),
   and beside it ``system-ssp2.ssp`` from ssp/ssp2/: the same system as an SSP 2.0 document on the FMI 3.0 native
   FMUs, with the variant ``mixed`` (FMI 3.0 and pythonfmu FMI 2.0 components) and ``literal-eq13``.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from ..errors import FmuBuildError, OptionError


def add_arguments(parser: argparse.ArgumentParser) -> None:
    from ..fmi.build import DEFAULT_OUT_DIR, MODELS, MODELS_DIR

    parser.add_argument("--out-dir", type=Path, default=DEFAULT_OUT_DIR,
                        help=f"folder for the .fmu files (default: {DEFAULT_OUT_DIR})")
    parser.add_argument("--only", action="append", choices=MODELS, metavar="MODEL",
                        help=f"build only this FMU (repeatable; one of {', '.join(MODELS)}); no SSP is packed")
    parser.add_argument("--no-c", action="store_true",
                        help="do not compile the native C FMUs (<Model>C.fmu, FMI 2.0; <Model>C3.fmu, FMI 3.0; the "
                        "Python FMUs still need a C compiler for their FMI binary; `cargo-cosim doctor` checks)")
    parser.add_argument("--models", type=Path, default=MODELS_DIR, metavar="DIR",
                        help=f"folder of the models, one <Model>/<Model>.py (and C core) each (default: {MODELS_DIR})")
    parser.add_argument("--readme", type=Path, default=None, metavar="PATH",
                        help="also rewrite PATH's section 'Using the FMUs in another simulator' (between its "
                        "<!-- fmu-usage:start/end --> markers) from the built FMUs, e.g. --readme README.md")
    parser.add_argument("--ssp-source", type=Path, default=None,
                        help="folder with SystemStructure.ssd, variants and resources/ "
                             "(default: the repository's ssp/)")
    parser.add_argument("--ssp-out", type=Path, default=None,
                        help="where to write the packed system (default: <ssp-source>/build/system.ssp)")


def run(args: argparse.Namespace) -> int:
    from ..fmi.build import MODELS_DIR, PACKAGE_DIR, build_fmu, model_scripts
    from .doctor import missing_compiler

    models_dir = Path(args.models)
    if not models_dir.is_dir():  # a non-editable install carries the package, not the checkout's models/ and ssp/
        if models_dir == MODELS_DIR:
            raise OptionError(f"cargo-cosim build needs the source checkout's models/ and ssp/ folders, and this "
                              f"installation ({PACKAGE_DIR}) has none: in a clone of the repository run "
                              "`python3 -m pip install -e \".[all]\"` (README Quick start), then `cargo-cosim build`")
        raise OptionError(f"--models {models_dir}: no such folder")
    if args.readme is not None and not Path(args.readme).is_file():
        raise OptionError(f"--readme {args.readme}: no such file")
    if args.readme is not None and args.only:
        raise OptionError("--readme needs every Python FMU: do not combine it with --only")
    problem = missing_compiler()  # every FMU needs one: the Python FMUs' FMI binary is C
    if problem:
        raise FmuBuildError(problem)
    out_dir = Path(args.out_dir)
    if out_dir.exists() and not out_dir.is_dir():
        raise OptionError(f"--out-dir {out_dir} exists and is not a folder")
    scripts = model_scripts(models_dir)
    chosen = args.only or list(scripts)
    # -- step 1: the Python FMUs
    built = {}
    for name in chosen:
        built[name] = build_fmu(scripts[name], out_dir)
        print(f"built {built[name]}")
    if args.readme is not None:  # the variable tables come from these modelDescriptions (cargo_cosim.cargo.usage_doc)
        from ..cargo.usage_doc import update_readme

        changed = update_readme(Path(args.readme), built)
        print(f"{'updated' if changed else 'unchanged'} {args.readme} (Using the FMUs in another simulator)")
    # -- step 2: the native FMUs (no Python inside: any FMI host on Linux or Windows loads them as they are)
    if not args.no_c and not args.only:
        from ..fmi.native import build_native_fmus

        native = build_native_fmus(out_dir, models_dir=models_dir, c_root=models_dir)
        for note in native.notes:
            print(note)
        for stem, path in native.fmus.items():
            built[stem] = path
            print(f"built {path}")
    # -- step 3: the SSP archive
    if args.only or args.no_c:
        # the c-vehicle variant needs VehicleSuspensionC.fmu: an archive without it would not be self-contained
        print("ssp/build/system.ssp not packed (it needs every FMU: run without --only/--no-c)")
        return 0
    from ..cargo.system import SSP2_DIR, pack_ssp2_system
    from ..fmi.build import REPO_DIR
    from ..ssp import pack_system

    ssp_source = Path(args.ssp_source) if args.ssp_source is not None else REPO_DIR / "ssp"
    ssp_out = Path(args.ssp_out) if args.ssp_out is not None else ssp_source / "build" / "system.ssp"
    pack_system(ssp_source, {path.name: path for path in built.values()}, ssp_out)
    print(f"packed {ssp_out}")
    # the same system as an SSP 2.0 document on the FMI 3.0 native FMUs (ssp/ssp2, cargo_cosim.cargo.system)
    ssp2_source = ssp_source / SSP2_DIR
    if (ssp2_source / "SystemStructure.ssd").is_file():
        ssp2_out = ssp_out.with_name(ssp_out.stem + "-ssp2" + ssp_out.suffix)
        pack_ssp2_system(ssp2_source, {path.name: path for path in built.values()}, ssp2_out)
        print(f"packed {ssp2_out}")
    return 0
