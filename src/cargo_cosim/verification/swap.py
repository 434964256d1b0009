"""Check 6, swapping a model: the C VehicleSuspension swapped in through a variant .ssd.

``ssp/c-vehicle.ssd`` (packed by ``cargo-cosim build``) must be ``SystemStructure.ssd`` with one attribute
changed: the ``vehicle`` component's ``source`` points to ``resources/VehicleSuspensionC.fmu`` (the C
implementation of the same contract, :mod:`cargo_cosim.cargo.c_vehicle`). :func:`c_vehicle_variant_text` derives it
from the base file and the check (and a test) asserts that the variant in the archive equals the derivation
byte for byte, so "only the source changes" is checked, not assumed.

Comparison: the run with the C vehicle equals the run with the Python vehicle to within the integration
tolerance, in run_ssp (Jacobi and Gauss-Seidel) and in libcosim. Both vehicles integrate the same linear model
exactly over a step (zero-order hold, matrix exponential: scipy's ``expm`` in Python, a Pade-13 scaling and
squaring in C), so they differ by floating-point rounding of the exponential only (~1e-13 relative per step).
Tolerance: 1e-9 of each signal's range, the issue's cross-tool tolerance; measured values are in the rows.
libcosim's C-vehicle run is also compared with our Jacobi C-vehicle run; there libcosim's feedthrough outputs
(recorded before the inputs of t_k are set, ours after) are compared with our rows made stale
(:mod:`.feedthrough`), as in check 4.
"""

from __future__ import annotations

import shutil
import tempfile
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import Dict, List, Optional, Sequence

import numpy as np

from ..errors import SspError
from ..master import Algorithm, SimulationResult
from .common import ALGORITHM_LABEL, load, run_ours, signal_range
from .feedthrough import STALE_REBUILD_NEEDS
from .hosts import HostError, HostRequest, HostUnavailable, run_isolated
from .rows import CheckRow, failure_row, range_row, status_row
from .third_party import RECORDS_AFTER_INPUTS, compare_run, feedthrough_references

CHECK = "swap C vehicle"
VARIANT = "c-vehicle"
PYTHON_SOURCE = 'source="resources/VehicleSuspension.fmu"'
C_FMU_NAME = "VehicleSuspensionC.fmu"
C_SOURCE = f'source="resources/{C_FMU_NAME}"'
RANGE_TOL = 1e-9
COMPARED = ("vehicle.z_tire", "vehicle.z_platform", "vehicle.v_platform", "vehicle.a_platform", "cargo.z_cargo",
            "cargo.v_cargo", "cargo.F_platform", "cargo.tension_2", "cargo.tension_max")
#: What our runs record: the compared outputs and what rebuilding their stale feedthrough values needs.
RECORDED = COMPARED + tuple(n for n in STALE_REBUILD_NEEDS if n not in COMPARED)


def c_vehicle_variant_text(base_ssd_text: str) -> str:
    """``SystemStructure.ssd`` with the vehicle's source replaced by the C FMU (and nothing else changed)."""
    if base_ssd_text.count(PYTHON_SOURCE) != 1:
        raise SspError(f"SystemStructure.ssd must contain {PYTHON_SOURCE} exactly once to derive {VARIANT}.ssd "
                       f"(found {base_ssd_text.count(PYTHON_SOURCE)})")
    return base_ssd_text.replace(PYTHON_SOURCE, C_SOURCE)


def pack_with_c_vehicle(system_ssp: Path, c_fmu: Path, out: Path) -> Path:
    """A copy of ``system_ssp`` with the variant .ssd and ``resources/VehicleSuspensionC.fmu`` added (if the
    archive already holds them, it is copied as is). Entries are written in sorted order with fixed times."""
    with zipfile.ZipFile(system_ssp) as src:
        entries = {info.filename: src.read(info) for info in src.infolist() if not info.is_dir()}
    if "SystemStructure.ssd" not in entries:
        raise SspError(f"{system_ssp}: no SystemStructure.ssd")
    entries.setdefault(f"{VARIANT}.ssd", c_vehicle_variant_text(entries["SystemStructure.ssd"].decode()).encode())
    entries.setdefault(f"resources/{C_FMU_NAME}", Path(c_fmu).read_bytes())
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    with zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as dst:
        for name in sorted(entries):
            info = zipfile.ZipInfo(name, date_time=(1980, 1, 1, 0, 0, 0))
            info.compress_type = zipfile.ZIP_DEFLATED
            dst.writestr(info, entries[name])
    return out


def _interface(fmu_path: Path) -> Dict[str, tuple]:
    from fmpy import read_model_description

    md = read_model_description(str(fmu_path))
    return {v.name: (v.causality, v.variability, v.type, v.unit or (v.declaredType.unit if v.declaredType else None),
                     v.start) for v in md.modelVariables}


@dataclass(frozen=True)
class SwapOutcome:
    rows: List[CheckRow]
    python: Dict[str, SimulationResult]
    c: Dict[str, SimulationResult]
    details: List[str]


def _compare(rows: List[CheckRow], tool: str, ref: Dict[str, np.ndarray], other: Dict[str, np.ndarray],
             names: Sequence[str]) -> None:
    for name in names:
        diff = float(np.max(np.abs(other[name] - ref[name])))
        rows.append(range_row(CHECK, tool, name, diff, signal_range(ref[name]), RANGE_TOL, "",
                              "C vehicle vs Python vehicle, same SSD bindings; exact ZOH in both"))


def swap_check(archive: Path, *, stop_time_s: float = 10.0,
               algorithms: Sequence[Algorithm] = (Algorithm.JACOBI, Algorithm.GAUSS_SEIDEL),
               third_party: bool = True, workdir: Optional[Path] = None) -> SwapOutcome:
    """``archive`` must hold both SystemStructure.ssd and the C variant (see :func:`pack_with_c_vehicle`)."""
    rows: List[CheckRow] = []
    with zipfile.ZipFile(archive) as z:
        base_text = z.read("SystemStructure.ssd").decode("utf-8")
        variant_text = z.read(f"{VARIANT}.ssd").decode("utf-8")
    rows.append(status_row(CHECK, "SSP files", f"{VARIANT}.ssd = SystemStructure.ssd with only the vehicle's "
                           "source changed", variant_text == c_vehicle_variant_text(base_text),
                           f"{C_SOURCE} instead of {PYTHON_SOURCE}, all other bytes equal"))
    base = load(archive)
    swapped = load(archive, variant=VARIANT)
    py_fmu, c_fmu = base.component("vehicle").fmu_path, swapped.component("vehicle").fmu_path
    same = _interface(py_fmu) == _interface(c_fmu)
    diffs = sorted(set(_interface(py_fmu).items()) ^ set(_interface(c_fmu).items()))
    rows.append(status_row(CHECK, "modelDescription", "C and Python vehicle: same variables, causality, "
                           "variability, type, unit, start", same, "; ".join(map(str, diffs[:4]))))
    python_runs, c_runs = {}, {}
    for algorithm in algorithms:
        label = ALGORITHM_LABEL[algorithm]
        python_runs[label] = run_ours(base, algorithm=algorithm, stop_time_s=stop_time_s, record=RECORDED)
        c_runs[label] = run_ours(swapped, algorithm=algorithm, stop_time_s=stop_time_s, record=RECORDED)
        _compare(rows, f"run_ssp {label}", {n: python_runs[label].column(n) for n in COMPARED},
                 {n: c_runs[label].column(n) for n in COMPARED}, COMPARED)
    if third_party:
        from ..ssp import unpack_ssp

        folder = unpack_ssp(Path(archive))
        h = base.default_experiment.step_size
        try:
            runs = {}
            for which, ssd in (("python", folder / "SystemStructure.ssd"), ("c", folder / f"{VARIANT}.ssd")):
                # libcosim loads a bare .ssd file (resolving sources beside it); that is how a variant is chosen.
                request = HostRequest(ssp_path=ssd, step_size_s=h, stop_time_s=stop_time_s, variables=COMPARED)
                runs[which] = run_isolated("libcosim", request)
            _compare(rows, "libcosim", runs["python"].series, runs["c"].series, COMPARED)
            ours_j = c_runs.get("Jacobi")
            if ours_j is not None:
                # And libcosim's C-vehicle run against our Jacobi C-vehicle run: the swap in a third-party master.
                # libcosim records feedthrough outputs before the inputs of t_k are set, our rows after them:
                # those rows compare with our rows made stale (verification.feedthrough), still at 1e-9.
                replaced, notes = feedthrough_references(swapped, ours_j, COMPARED, "libcosim",
                                                         RECORDS_AFTER_INPUTS["libcosim"])
                rows += compare_run(runs["c"], ours_j, COMPARED, check=CHECK, tol=RANGE_TOL, replaced=replaced,
                                    notes=notes, note="same files, same step",
                                    tool="libcosim vs ours Jacobi (C vehicle)")
        except (HostError, HostUnavailable) as exc:
            rows.append(failure_row(CHECK, "libcosim", "ran the C-vehicle variant", str(exc)))
    details: List[str] = []
    if workdir is not None:
        more, details = no_preload_rows(Path(c_fmu), Path(py_fmu), Path(workdir))
        rows += more
    return SwapOutcome(rows=rows, python=python_runs, c=c_runs, details=details)


def run_without_python(fmu: Path, workdir: Path, stop_time_s: float = 0.1, step_size_s: float = 1e-3,
                       variables: Sequence[str] = ("instance.k_tire",)):
    """Run ``fmu`` alone in the native ecos executable with LD_PRELOAD and PYTHONPATH removed from the
    environment; returns (invocation, {variable: values}) from ecos' CSV (instance name ``instance``)."""
    import os
    import subprocess

    from .hosts.ecos_host import parse_ecos_csv, runnable_ecos_executable

    workdir.mkdir(parents=True, exist_ok=True)
    env = {k: v for k, v in os.environ.items() if k not in ("LD_PRELOAD", "PYTHONPATH", "PYTHONHOME")}
    command = [str(runnable_ecos_executable()), "simulate", "--path", str(Path(fmu).resolve()), "--stepSize",
               repr(step_size_s), "--stopTime", repr(stop_time_s + 0.5 * step_size_s), "-l", "warn"]
    proc = subprocess.run(command, cwd=workdir, env=env, capture_output=True, text=True, timeout=300)
    result_csv = workdir / f"{Path(fmu).stem}.csv"
    if proc.returncode != 0 or not result_csv.is_file():
        raise HostError(f"ecos (no preload): exit {proc.returncode}: {(proc.stdout + proc.stderr).strip()[-300:]}")
    request = HostRequest(ssp_path=Path(fmu), step_size_s=step_size_s, stop_time_s=stop_time_s,
                          variables=tuple(variables))
    _, series = parse_ecos_csv(result_csv, request, "ecos (no preload)")
    return "env -u LD_PRELOAD -u PYTHONPATH " + " ".join(command), series


def no_preload_rows(c_fmu: Path, python_fmu: Path, workdir: Path) -> tuple:
    """Row: the C vehicle runs in ecos with no libpython preloaded (its k_tire start value is read back);
    detail text: what the pythonfmu vehicle does in the same place."""
    rows: List[CheckRow] = []
    details: List[str] = []
    start = _interface(c_fmu)["k_tire"][4]
    try:
        invocation, series = run_without_python(c_fmu, workdir / "c")
        value = float(series["instance.k_tire"][-1])
        rows.append(status_row(CHECK, "ecos (native CLI), no LD_PRELOAD", "C vehicle loads and runs: k_tire read "
                               f"back = {value:g} N/m (start {start})", value == float(start), invocation))
    except (HostError, HostUnavailable) as exc:
        rows.append(failure_row(CHECK, "ecos (native CLI), no LD_PRELOAD", "C vehicle runs", str(exc)))
    try:
        invocation, series = run_without_python(python_fmu, workdir / "python")
        value = float(series["instance.k_tire"][-1])
        details.append(f"For contrast, the pythonfmu VehicleSuspension.fmu in the same call (`{invocation}`) "
                       f"reports k_tire = {value:g} N/m (start {start}): "
                       + ("it ran." if value == float(start) else
                          "without libpython preloaded it silently returns zeros while ecos exits 0."))
    except (HostError, HostUnavailable) as exc:
        details.append(f"pythonfmu VehicleSuspension.fmu without preload: {exc}")
    return rows, details


def build_c_vehicle(out_dir: Optional[Path] = None) -> Path:
    """Build the C FMU into ``out_dir`` (default a temporary folder) and return it named VehicleSuspensionC.fmu."""
    from ..cargo.c_vehicle import build_c_fmu

    folder = Path(out_dir) if out_dir is not None else Path(tempfile.mkdtemp(prefix="cargo-cosim-cfmu-"))
    with tempfile.TemporaryDirectory(prefix="cfmu-build-") as tmp:
        built = build_c_fmu(Path(tmp))
        target = folder / C_FMU_NAME
        folder.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(built, target)
    return target
