"""Check: the FMI 3.0 native FMUs (``<Model>C3.fmu``) in ecos, a third-party FMI 3.0 host (issue 13).

ecos (ecospy 0.7) loads FMI 3.0 co-simulation FMUs through fmilibcpp's ``fmi3_slave``, alone and in systems it
builds from SSP 1.0 files; an SSP 2.0 document it refuses when loading (``Unsupported SSP version: '2.0'!``, a
test of the ``version`` attribute). Hence two checks:

* **alone** (:func:`ecos_alone_rows`): each C3 FMU on :data:`~.native_alone.CASES` (the same parameters, Int32
  ones among them, and the same inputs) in ecos, against the FMI 2.0 C FMU of the same model in ecos and against
  the C3 FMU in FMPy driven from ecos' communication points: ecos accumulates its time (t_(k+1) = t_k + h in
  double precision), which after thousands of steps is ~1e-12 s away from k h, enough to move the road's
  500-harmonic profile by 1e-11 of its range. Every output, the Booleans included (read with ``get_bool``:
  fmi3GetBoolean), within 1e-12 of its range; and each parameter read back after ``init`` (``get_integer`` of
  the Int32 ones: fmi3GetInt32) equal to the value set.
* **system** (:func:`ecos_system_rows`): :func:`fmi3_ssp1_text`, ``system.ssp``'s SSP 1.0 SystemStructure.ssd
  with the road, vehicle and cargo sources changed to the C3 FMUs, as ``SystemStructure.ssd`` of a folder with
  those FMUs, in ecos (libecosc and the native CLI, ``paper-sine`` bindings), against ``run_ssp`` on
  ``system-ssp2.ssp`` (the same system as SSP 2.0 on the same FMUs) with Jacobi, ecos' fixed-step algorithm, no
  extrapolation, every Float64 output, tolerance 1e-9 of the range as for the other third-party masters
  (section 4; what is left is ecos' accumulated time) plus the CSV's rounding for the CLI; and ecos' run of it
  against ecos' run of the FMI 2.0 twin (``native.ssd``: the C FMUs) within 1e-12.
"""

from __future__ import annotations

import re
import zipfile
from pathlib import Path
from typing import Dict, List, Sequence, Tuple

import numpy as np

from ..cargo.system import FMI3_SOURCES, NATIVE_SOURCES
from .common import signal_range
from .native import PYTHON_SOURCES, VARIANT, _with_sources
from .native_alone import CASES, H_S, Unpacked, run
from .rows import CheckRow, failure_row, range_row, status_row

CHECK = "native FMUs"
RANGE_TOL = 1e-12
#: section 4's tolerance for a third-party master against ours (rounding differences only)
THIRD_PARTY_TOL = 1e-9
#: ParameterSet name of the SSD's inline bindings (ecos applies bindings by name only)
BINDINGS = "paper-sine"
FMI3_FOLDER = "fmi3-ssp1"
FMI2_FOLDER = "fmi2-ssp1"


def fmi3_ssp1_text(base_ssd_text: str) -> str:
    """``SystemStructure.ssd`` (SSP 1.0) with each component's pythonfmu source replaced by its FMI 3.0 FMU."""
    return _with_sources(base_ssd_text, {c: (src, FMI3_SOURCES[c]) for c, src in PYTHON_SOURCES.items()},
                         "SystemStructure.ssd")


def _case_jobs(case, fmu: Path):
    from .hosts.ecos_alone import AloneJob

    _, _, parameters, inputs, outputs, n = case
    names = tuple(sorted(inputs(0.0)))
    values = np.array([[inputs(k * H_S)[a] for a in names] for k in range(n + 1)]).reshape(n + 1, len(names))
    return AloneJob(fmu=Path(fmu), parameters=dict(parameters), input_names=names, inputs=values,
                    outputs=tuple(outputs), step_size_s=H_S)


def ecos_alone_rows(native_fmus: Dict[str, Path], cases: Sequence = CASES) -> Tuple[List[CheckRow], List[str]]:
    """(rows, details) of every case whose model has both ``<Model>C`` and ``<Model>C3`` in ``native_fmus``."""
    from .hosts import HostError, HostUnavailable
    from .hosts.ecos_alone import INVOCATION, run_ecos_alone

    chosen = [c for c in cases if f"{c[1]}C" in native_fmus and f"{c[1]}C3" in native_fmus]
    if not chosen:
        return [], ["ecos alone: no model with both an FMI 2.0 and an FMI 3.0 native FMU"]
    jobs = [_case_jobs(c, native_fmus[f"{c[1]}{suffix}"]) for c in chosen for suffix in ("C3", "C")]
    try:
        runs = run_ecos_alone(jobs)
    except (HostError, HostUnavailable) as exc:
        return [failure_row(CHECK, "ecos alone", "the FMI 3.0 FMUs ran alone in ecos", str(exc))], []
    rows: List[CheckRow] = []
    drift_s = 0.0
    for i, case in enumerate(chosen):
        cid, model, parameters, inputs, outputs, n = case
        got3, got2 = runs[2 * i], runs[2 * i + 1]
        stem3 = f"{model}C3"
        if got3.error or got2.error:
            rows.append(failure_row(CHECK, f"{stem3} in ecos", f"{cid}: ran", got3.error or got2.error or ""))
            continue
        drift_s = max(drift_s, float(np.max(np.abs(got3.time_s - H_S * np.arange(n + 1)))))
        if parameters:
            same = all(got3.read_back[p] == float(v) and got2.read_back[p] == float(v) for p, v in parameters.items())
            rows.append(status_row(CHECK, f"{stem3} and {model}C in ecos", f"{cid}: parameters read back after init",
                                   same, ", ".join(f"{p} = {v!r} -> {got3.read_back[p]!r} / {got2.read_back[p]!r}"
                                                   for p, v in parameters.items())))
        unpacked = Unpacked(native_fmus[stem3])
        try:
            ref = run(unpacked, parameters, inputs, outputs, H_S, n, communication_points_s=got3.time_s.tolist())
        finally:
            unpacked.close()
        for j, name in enumerate(outputs):
            rows.append(range_row(CHECK, f"{stem3} (FMI 3.0) vs {model}C (FMI 2.0), ecos", f"{cid}: {name}",
                                  float(np.max(np.abs(got3.outputs[:, j] - got2.outputs[:, j]))),
                                  signal_range(got2.outputs[:, j]), RANGE_TOL, "",
                                  f"both in ecos, {n} steps of {H_S:g} s, same inputs"))
            rows.append(range_row(CHECK, f"{stem3} in ecos vs FMPy", f"{cid}: {name}",
                                  float(np.max(np.abs(got3.outputs[:, j] - ref[:, j]))), signal_range(ref[:, j]),
                                  RANGE_TOL, "", f"FMPy doStep from ecos' communication points, {n} steps of "
                                  f"{H_S:g} s, same inputs"))
    details = [f"ecos alone ({len(chosen)} cases, each C3 and C FMU): `{INVOCATION}`. ecos accumulates its time "
               f"(t_(k+1) = t_k + h): max |t_k - k h| = {drift_s:.3g} s; FMPy was driven from the same points."]
    return rows, details


def _write_folder(archive: zipfile.ZipFile, ssd_text: str, folder: Path) -> Path:
    """``folder`` with ``SystemStructure.ssd`` = ``ssd_text`` and the resources it names (ecos reads a folder or
    an .ssp, always its SystemStructure.ssd)."""
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "SystemStructure.ssd").write_text(ssd_text, encoding="utf-8")
    for name in sorted(set(re.findall(r'source="(resources/[^"]+)"', ssd_text))):
        target = folder / name
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_bytes(archive.read(name))
    return folder


def ecos_system_rows(archive: Path, workdir: Path, *, stop_time_s: float = 10.0) -> Tuple[List[CheckRow],
                                                                                         List[str]]:
    """(rows, details): the FMI 3.0 system in ecos vs run_ssp on ``system-ssp2.ssp`` beside ``archive``, and vs
    ecos on the FMI 2.0 twin; details say what ecos does with ``system-ssp2.ssp`` itself."""
    from ..master import Algorithm
    from .common import load, run_ours
    from .hosts import CSV_RESOLUTION, HostError, HostRequest, HostUnavailable, run_isolated
    from .ssp2 import ssp2_archive
    from .third_party import RECORDS_AFTER_INPUTS, compare_run, compared_outputs, feedthrough_references

    ssp2 = ssp2_archive(archive)
    if not ssp2.is_file():
        return [status_row(CHECK, "ecos", f"{ssp2.name} beside {Path(archive).name}", False,
                           "run `cargo-cosim build`")], []
    with zipfile.ZipFile(archive) as z:
        base = z.read("SystemStructure.ssd").decode("utf-8")
        fmi3_dir = _write_folder(z, fmi3_ssp1_text(base), Path(workdir) / FMI3_FOLDER)
        fmi2_dir = _write_folder(z, z.read(f"{VARIANT}.ssd").decode("utf-8"), Path(workdir) / FMI2_FOLDER)
    system = load(ssp2)
    h = system.default_experiment.step_size
    if h is None:
        return [status_row(CHECK, "ecos", f"{ssp2.name} gives a step size", False, "no fixed-step annotation")], []
    variables = compared_outputs(system)
    ours = run_ours(system, algorithm=Algorithm.JACOBI, stop_time_s=stop_time_s, record=variables)
    details: List[str] = []

    def request(path: Path) -> HostRequest:
        return HostRequest(ssp_path=path, step_size_s=h, stop_time_s=stop_time_s, variables=variables,
                           parameter_set=BINDINGS)

    try:
        run_isolated("ecos-lib", request(ssp2), f"ecos-lib on {ssp2.name} (a probe: ecos 0.7 reads SSP 1.0 only)")
        details.append(f"ecos loaded {ssp2.name} (SSP 2.0) itself: compare it directly now.")
    except HostUnavailable as exc:
        return [failure_row(CHECK, "ecos", "the FMI 3.0 system ran in ecos", f"not available: {exc}")], details
    except HostError as exc:
        details.append(f"ecos on {ssp2.name} itself: {exc}")
    rows: List[CheckRow] = []
    runs = {}
    for host, folder in (("ecos-lib", fmi3_dir), ("ecos-cli", fmi3_dir), ("ecos-lib FMI 2.0", fmi2_dir)):
        try:
            runs[host] = run_isolated(host.split()[0], request(folder))
        except (HostError, HostUnavailable) as exc:
            rows.append(failure_row(CHECK, host, f"ran {folder.name}/SystemStructure.ssd", str(exc)))
    replaced, notes = feedthrough_references(system, ours, variables, "ecos", RECORDS_AFTER_INPUTS["ecos-lib"])
    what = (f"{FMI3_FOLDER}/SystemStructure.ssd (SSP 1.0, the C3 FMUs) vs run_ssp jacobi {ssp2.name}, same step; "
            "ecos accumulates its time")
    if "ecos-lib" in runs:
        rows += compare_run(runs["ecos-lib"], ours, variables, check=CHECK, tol=THIRD_PARTY_TOL, replaced=replaced,
                            notes=notes, note=what, tool="ecos (libecosc), FMI 3.0 vs ours Jacobi")
    if "ecos-cli" in runs:
        rows += compare_run(runs["ecos-cli"], ours, variables, check=CHECK, tol=THIRD_PARTY_TOL,
                            abs_allowance=0.5 * CSV_RESOLUTION, replaced=replaced, notes=notes,
                            note=what + "; CSV text: 0.5e-6 absolute rounding allowed",
                            tool="ecos (native CLI), FMI 3.0 vs ours Jacobi")
    if "ecos-lib" in runs and "ecos-lib FMI 2.0" in runs:
        fmi3_run, fmi2_run = runs["ecos-lib"], runs["ecos-lib FMI 2.0"]
        for name in variables:
            reference = fmi2_run.column(name)
            rows.append(range_row(CHECK, "ecos (libecosc), FMI 3.0 vs FMI 2.0 system", name,
                                  float(np.max(np.abs(fmi3_run.column(name) - reference))), signal_range(reference),
                                  RANGE_TOL, "", f"{FMI3_FOLDER} vs {FMI2_FOLDER} ({VARIANT}.ssd: "
                                  f"{', '.join(NATIVE_SOURCES.values())}), both in ecos, {stop_time_s:g} s"))
    details.append(f"ecos on the FMI 3.0 system: {FMI3_FOLDER}/SystemStructure.ssd = system.ssp's SystemStructure.ssd "
                   f"with the sources {', '.join(FMI3_SOURCES.values())} (SSP 1.0, which ecos reads), "
                   f"init(0, '{BINDINGS}'); Jacobi is ecos' only fixed-step algorithm.")
    return rows, details


__all__ = ["BINDINGS", "CHECK", "ecos_alone_rows", "ecos_system_rows", "fmi3_ssp1_text"]
