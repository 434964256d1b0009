"""Check: the ``native`` variant (every component on its native C FMU, ``ssp/native.ssd``) against the default
system (the pythonfmu FMUs), in run_ssp's master with its defaults (Gauss-Seidel, linear extrapolation, native
loop), on several parameter sets: every recorded output within 1e-12 of its range (issue 12).

The variant must be ``SystemStructure.ssd`` with only the three ``source`` attributes changed
(:func:`native_variant_text`); a row says whether the packed file is.
"""

from __future__ import annotations

import zipfile
from pathlib import Path
from typing import List, Sequence

import numpy as np

from ..cargo.system import NATIVE_SOURCES
from ..master import SimulationSettings, simulate
from .common import load, signal_range
from .rows import CheckRow, range_row, status_row

CHECK = "native FMUs"
VARIANT = "native"
RANGE_TOL = 1e-12
PARAMETER_SETS = ("paper-sine", "class-E-60kmh", "ropes-class-E-60kmh", "harmonic-class-E-60kmh")
PYTHON_SOURCES = {"road": "resources/RoadProfile.fmu", "vehicle": "resources/VehicleSuspension.fmu",
                  "cargo": "resources/CargoSecuring.fmu"}


def _with_sources(text: str, sources: dict, what: str) -> str:
    """``text`` with each ``<ssd:Component name=C source=OLD>`` opening tag given its new source; ``sources`` maps
    C -> (OLD, NEW). Each tag must occur exactly once (else ValueError naming ``what``)."""
    for component, (old_source, new_source) in sources.items():
        old = f'<ssd:Component name="{component}" source="{old_source}">'
        if text.count(old) != 1:
            raise ValueError(f"{what}: expected one {old}")
        text = text.replace(old, f'<ssd:Component name="{component}" source="{new_source}">')
    return text


def native_variant_text(base_ssd_text: str) -> str:
    """``SystemStructure.ssd`` with each component's pythonfmu source replaced by its native FMU."""
    return _with_sources(base_ssd_text, {c: (src, NATIVE_SOURCES[c]) for c, src in PYTHON_SOURCES.items()},
                         "SystemStructure.ssd")


def native_variant_check(archive: Path, *, parameter_sets: Sequence[str] = PARAMETER_SETS,
                         stop_time_s: float = 5.0) -> List[CheckRow]:
    """Rows: the variant file, then per parameter set and recorded output max|native - pythonfmu| / range."""
    rows: List[CheckRow] = []
    with zipfile.ZipFile(archive) as z:
        base_text = z.read("SystemStructure.ssd").decode("utf-8")
        variant_text = z.read(f"{VARIANT}.ssd").decode("utf-8")
    rows.append(status_row(CHECK, "SSP files", f"{VARIANT}.ssd = SystemStructure.ssd with only the three sources "
                           "changed", variant_text == native_variant_text(base_text),
                           ", ".join(NATIVE_SOURCES.values())))
    for pset in parameter_sets:
        settings = SimulationSettings(stop_time_s=stop_time_s)
        default = simulate(load(archive, parameter_set=pset), settings)
        native = simulate(load(archive, variant=VARIANT, parameter_set=pset), settings)
        if default.names != native.names or not np.array_equal(default.time_s, native.time_s):
            rows.append(status_row(CHECK, f"run_ssp {pset}", "same recorded outputs and times", False,
                                   f"{len(default.names)} vs {len(native.names)} outputs"))
            continue
        for name in default.names:
            # as floats: Boolean outputs (slack, overload) come as bool columns
            ref = np.asarray(default.column(name), dtype=float)
            got = np.asarray(native.column(name), dtype=float)
            rows.append(range_row(CHECK, f"run_ssp {pset}", name, float(np.max(np.abs(got - ref))),
                                  signal_range(ref), RANGE_TOL, "",
                                  f"native vs pythonfmu FMUs, {stop_time_s:g} s, run_ssp defaults"))
    return rows


SIX_DOF_VARIANT = "braking-0p8g-6dof"
"""The 6-DOF case of the system comparison: ``native-braking-0p8g-6dof`` against ``braking-0p8g-6dof``."""


def native_6dof_text(variant_ssd_text: str) -> str:
    """A 6-DOF variant's .ssd with each component's pythonfmu source replaced by its native FMU."""
    from ..cargo.variants_6dof import NATIVE_SOURCES_6DOF

    return _with_sources(variant_ssd_text, {c: (f"resources/{Path(src).stem[:-1]}.fmu", src)
                                            for c, src in NATIVE_SOURCES_6DOF.items()}, "6-DOF variant")


def native_6dof_check(archive: Path, *, variant: str = SIX_DOF_VARIANT, stop_time_s: float = 4.5,
                      overrides: Sequence[str] = ()) -> List[CheckRow]:
    """Rows: ``native-<variant>.ssd`` is ``<variant>.ssd`` with only the four sources changed; then per recorded
    output of run_ssp's master (defaults) max|native - pythonfmu| / range (``overrides``: ``--set`` values for
    both runs, e.g. to bring the manoeuvre forward in a short run)."""
    from ..cargo.variants_6dof import NATIVE_PREFIX, NATIVE_SOURCES_6DOF

    twin = f"{NATIVE_PREFIX}{variant}"
    rows: List[CheckRow] = []
    with zipfile.ZipFile(archive) as z:
        base_text = z.read(f"{variant}.ssd").decode("utf-8")
        twin_text = z.read(f"{twin}.ssd").decode("utf-8")
    rows.append(status_row(CHECK, "SSP files", f"{twin}.ssd = {variant}.ssd with only the four sources changed",
                           twin_text == native_6dof_text(base_text), ", ".join(NATIVE_SOURCES_6DOF.values())))
    settings = SimulationSettings(stop_time_s=stop_time_s)
    default = simulate(load(archive, variant=variant, overrides=overrides), settings)
    native = simulate(load(archive, variant=twin, overrides=overrides), settings)
    tool = f"run_ssp {twin} vs {variant}"
    if default.names != native.names or not np.array_equal(default.time_s, native.time_s):
        return rows + [status_row(CHECK, tool, "same recorded outputs and times", False,
                                  f"{len(default.names)} vs {len(native.names)} outputs")]
    note = f"native vs pythonfmu FMUs, {stop_time_s:g} s, run_ssp defaults" + (
        f", {' '.join(overrides)}" if overrides else "")
    for name in default.names:
        ref = np.asarray(default.column(name), dtype=float)
        got = np.asarray(native.column(name), dtype=float)
        rows.append(range_row(CHECK, tool, name, float(np.max(np.abs(got - ref))), signal_range(ref), RANGE_TOL, "",
                              note))
    return rows


__all__ = ["CHECK", "PARAMETER_SETS", "SIX_DOF_VARIANT", "VARIANT", "native_6dof_check", "native_6dof_text",
           "native_variant_check", "native_variant_text"]


def no_python_rows(native_fmus, workdir: Path) -> List[CheckRow]:
    """Each native FMU (FMI 2.0 and 3.0) in the native ecos executable (no Python anywhere in that process),
    with LD_PRELOAD, PYTHONPATH and PYTHONHOME removed: it runs and its first output is finite; and its Linux
    binary (``binaries/linux64``, FMI 3.0: ``binaries/x86_64-linux``) needs no libpython (``ldd``)."""
    import subprocess
    import zipfile

    from fmpy import read_model_description

    from .hosts import HostError, HostUnavailable
    from .rows import failure_row
    from .swap import run_without_python

    rows: List[CheckRow] = []
    for stem, fmu in sorted(native_fmus.items()):
        md = read_model_description(str(fmu))
        first = next(v.name for v in md.modelVariables
                     if v.causality == "output" and v.type in ("Real", "Float64"))
        try:
            invocation, series = run_without_python(Path(fmu), Path(workdir) / stem, variables=(f"instance.{first}",))
            ok = bool(np.all(np.isfinite(series[f"instance.{first}"])))
            rows.append(status_row(CHECK, "ecos (native CLI), no Python", f"{stem} runs; {first} finite", ok,
                                   invocation))
        except (HostError, HostUnavailable) as exc:
            rows.append(failure_row(CHECK, "ecos (native CLI), no Python", f"{stem} runs", str(exc)))
        folder = Path(workdir) / stem / "unzipped"
        with zipfile.ZipFile(fmu) as archive:
            archive.extractall(folder)
        platform = "x86_64-linux" if md.fmiVersion.startswith("3") else "linux64"
        library = folder / "binaries" / platform / f"{md.coSimulation.modelIdentifier}.so"
        ldd = subprocess.run(["ldd", str(library)], capture_output=True, text=True)
        needed = [line.split()[0] for line in ldd.stdout.splitlines() if "=>" in line or "ld-linux" in line]
        rows.append(status_row(CHECK, "ldd", f"{stem}: binaries/{platform} needs no libpython",
                               ldd.returncode == 0 and not any("python" in n for n in needed), " ".join(needed)))
    return rows


def libcosim_rows(archive: Path, *, stop_time_s: float = 2.0) -> List[CheckRow]:
    """libcosim (libcosimpy, in a child process) on the unpacked ``native.ssd`` against run_ssp's Jacobi run of
    the native variant (no extrapolation, as libcosim): the native FMUs in a third-party master; libcosim's
    feedthrough outputs compared with our rows rebuilt as stale (as section 4 does)."""
    from ..master import Algorithm
    from ..ssp import unpack_ssp
    from .common import run_ours
    from .hosts import HostError, HostRequest, HostUnavailable, run_isolated
    from .rows import failure_row
    from .swap import COMPARED, RECORDED
    from .third_party import RECORDS_AFTER_INPUTS, compare_run, feedthrough_references

    system = load(archive, variant=VARIANT)
    ours = run_ours(system, algorithm=Algorithm.JACOBI, stop_time_s=stop_time_s, record=RECORDED)
    folder = unpack_ssp(Path(archive))
    request = HostRequest(ssp_path=folder / f"{VARIANT}.ssd", step_size_s=system.default_experiment.step_size,
                          stop_time_s=stop_time_s, variables=COMPARED)
    try:
        run = run_isolated("libcosim", request)
    except (HostError, HostUnavailable) as exc:
        return [failure_row(CHECK, "libcosim", "ran the native variant", str(exc))]
    replaced, notes = feedthrough_references(system, ours, COMPARED, "libcosim", RECORDS_AFTER_INPUTS["libcosim"])
    return compare_run(run, ours, COMPARED, check=CHECK, tol=1e-9, replaced=replaced, notes=notes,
                       note="same files, same step", tool="libcosim vs ours Jacobi (native FMUs)")
