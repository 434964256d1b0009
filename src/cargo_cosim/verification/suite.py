"""Everything ``cargo-cosim verify`` runs: the checks in order, the figures, one :class:`SuiteResult`.

Sections (issue 6): analytical, monolithic, convergence, third-party masters, each FMU alone, the C-vehicle
swap, the paper, the 6-DOF cargo (issue 7) and the 6-DOF cargo against MuJoCo (issue 17). Each section keeps its
rows, the settings it ran with, and the figures drawn from its runs (the runs themselves are not kept). A section
that cannot run (a tool missing, a file missing) becomes one failing row saying why, so the report always shows
every section; the exception is the MuJoCo section, an optional extra: without MuJoCo it has no rows and says
why it was skipped.
"""

from __future__ import annotations

import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Dict, List, Optional, Sequence

import numpy as np

from ..master import Algorithm
from ..physics.cargo_vertical import StiffnessModel
from ..report import figures
from . import progress as progress_module
from .rows import CheckRow, failure_row

Progress = Callable[[str], None]


@dataclass(frozen=True)
class SuiteSettings:
    """``quick`` shortens every record (for a smoke run); the defaults are the report's."""

    ssp_path: Path
    out_dir: Path
    quick: bool = False
    hosts: Sequence[str] = ("libcosim", "ecos-lib", "ecos-cli", "fmpy-ssp")
    c_vehicle: bool = True

    def duration(self, full_s: float, quick_s: float) -> float:
        return quick_s if self.quick else full_s


@dataclass
class Section:
    key: str
    title: str
    description: str
    rows: List[CheckRow] = field(default_factory=list)
    figures: Dict[str, Path] = field(default_factory=dict)
    details: List[str] = field(default_factory=list)
    wall_time_s: float = 0.0


@dataclass
class SuiteResult:
    sections: List[Section]

    @property
    def rows(self) -> List[CheckRow]:
        return [r for s in self.sections for r in s.rows]

    @property
    def passed(self) -> bool:
        rows = self.rows
        return bool(rows) and all(r.passed for r in rows)


def _run_listener(section: Section, progress: Progress, bar) -> progress_module.Listener:
    """Per run: advance the terminal's progress bar, or print one line (a pipe, a log file, CI)."""
    def listener(label: str, seconds: float, ok: bool) -> None:
        if bar is not None:
            bar.set_postfix_str(label[:60], refresh=False)
            bar.update(1)
        else:
            progress(f"[verify]   {label}: {seconds:.1f} s" + ("" if ok else " (failed)"))
    return listener


def _guard(section: Section, func: Callable[[], None], progress: Progress, terminal: bool = False) -> None:
    started = time.perf_counter()
    progress(f"[verify] {section.title} ...")
    bar = None
    if terminal:
        from tqdm import tqdm

        bar = tqdm(desc=section.title[:40], unit=" run", leave=False, dynamic_ncols=True)
    try:
        with progress_module.listening(_run_listener(section, progress, bar)):
            func()
    except Exception as exc:  # noqa: BLE001 - a broken check must show up in the report, not abort it
        section.rows.append(failure_row(section.key, "verify", "section ran", f"{type(exc).__name__}: {exc}"))
        section.details.append("```\n" + traceback.format_exc(limit=6) + "```")
    finally:
        if bar is not None:
            bar.close()
    section.wall_time_s = time.perf_counter() - started
    ok = sum(r.passed for r in section.rows)
    progress(f"[verify] {section.title}: {ok}/{len(section.rows)} rows pass ({section.wall_time_s:.0f} s)")
    for row in section.rows:
        if not row.passed:
            progress(f"[verify]   FAILED {row.tool}: {row.quantity}: " + (row.note or
                     f"value {row.value:.6g}, reference {row.reference:.6g}, error {row.error:.3g} > tolerance "
                     f"{row.tolerance:.3g}"))


def _analytical(settings: SuiteSettings, section: Section) -> None:
    from .analytical import analytical_check

    fig_dir = settings.out_dir / "figures"
    for variant in (None, "literal-eq13"):
        for algorithm in (Algorithm.JACOBI, Algorithm.GAUSS_SEIDEL):
            outcome = analytical_check(settings.ssp_path, variant=variant, algorithm=algorithm,
                                       stop_time_s=settings.duration(40.0, 32.0))
            section.rows += outcome.rows
            if algorithm is Algorithm.JACOBI:
                r = outcome.result
                prefix = "" if variant is None else "literal_"
                source = f"run_ssp Jacobi, h = {r.step_size_s * 1e3:g} ms" + ("" if variant is None else
                                                                                ", literal Eq. 13")
                section.figures.update({f"{prefix}{k}": v for k, v in figures.sine_response_figures(
                    fig_dir, r.time_s, r.column("road.z"), r.column("vehicle.z_tire"), r.column("vehicle.z_platform"),
                    r.column("cargo.z_cargo"), source, prefix=prefix).items()})


def _monolithic(settings: SuiteSettings, section: Section) -> None:
    from ..physics.road import estimate_psd_m3
    from .monolithic import monolithic_check, noise_road

    fig_dir = settings.out_dir / "figures"
    for model in (StiffnessModel.EQUIVALENT, StiffnessModel.ROPES):
        for algorithm in (Algorithm.JACOBI, Algorithm.GAUSS_SEIDEL):
            stop = settings.duration(20.0, 5.0) if model is StiffnessModel.EQUIVALENT else settings.duration(10.0, 3.0)
            outcome = monolithic_check(settings.ssp_path, model=model, algorithm=algorithm, stop_time_s=stop)
            section.rows += outcome.rows
            if algorithm is not Algorithm.JACOBI:
                continue
            r, setup = outcome.result, outcome.setup
            name = model.name.lower()
            label = outcome.rows[0].tool
            section.figures.update({f"{k}_{name}": v for k, v in figures.class_e_figures(
                fig_dir, r.time_s, r.column("vehicle.z_platform"), r.column("cargo.z_cargo"),
                r.column("cargo.tension_2"), r.column("cargo.tension_5"), r.column("cargo.kinetic_energy"),
                setup.strength_N, setup.en12195_required_N, setup.pretension_N, name, label).items()})
            if model is StiffnessModel.EQUIVALENT:
                from .common import load

                system = load(settings.ssp_path, parameter_set="class-E-60kmh")
                road = noise_road(system)
                z = r.column("road.z")
                dx = road.speed_m_per_s * r.step_size_s
                n, gd = estimate_psd_m3(z, dx)
                long_s = 600.0
                _, z_long = road.sample_profile(long_s)
                n_long, gd_long = estimate_psd_m3(z_long, road.dx_internal_m, nperseg=1 << 15)
                section.figures["road_psd"] = figures.road_psd_figure(
                    fig_dir / "road_psd_class_e.png", n, gd, "E", road.psd_m3(n),
                    source=f"run_ssp road.z, {r.time_s[-1]:g} s at {road.speed_m_per_s:g} m/s; same generator "
                           f"and seed over {long_s:g} s",
                    long_record=(n_long, gd_long, f"estimated (Welch), {long_s:g} s of the same generator"))
                section.details.append(
                    f"Class E road: {r.time_s[-1]:g} s at {road.speed_m_per_s:g} m/s = "
                    f"{r.time_s[-1] * road.speed_m_per_s:.0f} m, sigma of the generator {road.sigma_m * 1e3:.1f} mm, "
                    f"RMS of the record {np.sqrt(np.mean(z**2)) * 1e3:.1f} mm (a short record of a process with "
                    f"correlation length 1/(2 pi n00) = {1 / (2 * np.pi * road.n00_cycles_per_m):.0f} m).")
    section.details.append(
        "Without extrapolation the ROPES securing at 1 ms diverges from the monolithic solution (z_rel max "
        "9.5 mm vs 4.6 mm after 4 s, Jacobi): the one-step delay of F_cargo acts as negative damping "
        "(~ w h / 2 = 2.5 %) larger than the ropes' physical 0.7 %. Its rows use linear extrapolation.")


def _convergence(settings: SuiteSettings, section: Section) -> None:
    from .convergence import convergence_check

    fig_dir = settings.out_dir / "figures"
    for parameter_set, key in (("paper-sine", "convergence"), ("class-E-60kmh", "convergence_class_e")):
        outcome = convergence_check(settings.ssp_path, parameter_set=parameter_set,
                                    stop_time_s=settings.duration(5.0, 2.0))
        section.rows += outcome.rows
        section.figures[key] = figures.convergence_figure(
            fig_dir / f"{key}.png", outcome.steps_s, outcome.errors, outcome.orders, "z_cargo (m)",
            f"parameter set {parameter_set}, {settings.duration(5.0, 2.0):g} s from rest")
        for label, errs in outcome.errors.items():
            section.details.append(f"{parameter_set} {label}: fitted order {outcome.orders[label]:.3f}; " + ", ".join(
                f"h = {h * 1e3:g} ms -> {e:.3e} m" for h, e in zip(outcome.steps_s, errs)))


def _third_party(settings: SuiteSettings, section: Section) -> None:
    from .third_party import third_party_check

    outcome = third_party_check(settings.ssp_path, stop_time_s=settings.duration(10.0, 2.0), hosts=settings.hosts)
    section.rows += outcome.rows
    for run in outcome.runs.values():
        section.details.append(f"**{run.tool}** ({run.version}, {run.wall_time_s:.1f} s): `{run.invocation}`"
                               + (f" Quirks worked around: {'; '.join(run.notes)}." if run.notes else ""))
    for host, why in outcome.unavailable.items():
        section.details.append(f"**{host}** not available: {why}")
    from ..ssp import load_system
    from .feedthrough import feedthrough_outputs
    from .third_party import RECORDS_AFTER_INPUTS

    names = sorted(feedthrough_outputs(load_system(settings.ssp_path)) & set(outcome.ours.names))
    raw_gap = []
    for host, run in outcome.runs.items():
        if RECORDS_AFTER_INPUTS[host] or not names:
            continue
        k = np.rint((run.time_s - outcome.ours.time_s[0]) / outcome.ours.step_size_s).astype(int)
        gaps = [(float(np.max(np.abs(run.series[n] - outcome.ours.column(n)[k])))
                 / max(float(np.ptp(outcome.ours.column(n))), 1e-300), n) for n in names if n in run.series]
        worst = max(gaps, default=(0.0, "-"))
        raw_gap.append(f"{run.tool} up to {worst[0]:.3g} of the range ({worst[1]})")
    after = sorted(h for h in outcome.runs if RECORDS_AFTER_INPUTS[h])
    stale = sorted(h for h in outcome.runs if not RECORDS_AFTER_INPUTS[h])
    section.details.append(
        "Sampling of direct-feedthrough outputs (" + ", ".join(names) + "): our master records them at t_k after "
        "the inputs of t_k are set (values as at that time), as ecos does (its recorder runs after the connection "
        "transfer); libcosim and FMPy record them right after doStep, with the inputs of t_(k-1) still set. "
        f"Hosts compared with our raw rows: {', '.join(after) or '-'}; with our rows rebuilt as stale from our "
        f"states (`verification.feedthrough.stale_feedthrough`, same 1e-9 tolerance): {', '.join(stale) or '-'}"
        + (f". Against our raw rows the stale hosts differ by {'; '.join(raw_gap)} (the two readings of the same "
           "output, not an error)" if raw_gap else "")
        + ". The states (no feedthrough) are compared directly for every host.")


def _fmu_alone(settings: SuiteSettings, section: Section) -> None:
    from .fmu_alone import fmu_alone_check

    section.rows += fmu_alone_check(settings.ssp_path)


def _swap(settings: SuiteSettings, section: Section) -> None:
    import zipfile

    from .swap import C_FMU_NAME, VARIANT, build_c_vehicle, pack_with_c_vehicle, swap_check

    with zipfile.ZipFile(settings.ssp_path) as z:
        names = set(z.namelist())
    if {f"{VARIANT}.ssd", f"resources/{C_FMU_NAME}"} <= names:
        archive = settings.ssp_path
        section.details.append(f"{archive} holds {VARIANT}.ssd and resources/{C_FMU_NAME} (cargo-cosim build).")
    else:
        work = settings.out_dir / "work"
        c_fmu = build_c_vehicle(work)
        archive = pack_with_c_vehicle(settings.ssp_path, c_fmu, work / "system-with-c-vehicle.ssp")
        section.details.append(f"{settings.ssp_path} lacks the C vehicle: built {c_fmu} with "
                               f"cargo_cosim.cargo.c_vehicle.build_c_fmu and packed {archive}.")
    outcome = swap_check(archive, stop_time_s=settings.duration(10.0, 2.0), workdir=settings.out_dir / "work" / "ecos")
    section.rows += outcome.rows
    section.details += outcome.details


def _six_dof(settings: SuiteSettings, section: Section) -> None:
    from ..report.figures_6dof import six_dof_figures
    from .six_dof import manoeuvre_rows

    section.rows += manoeuvre_rows(settings.ssp_path, stop_time_s=settings.duration(None, 2.5))
    fig_dir = settings.out_dir / "figures"
    fig_dir.mkdir(parents=True, exist_ok=True)
    section.figures.update({f"six_dof_{k}": v for k, v in six_dof_figures(
        settings.ssp_path, fig_dir, class_e_stop_time_s=settings.duration(10.0, 2.0),
        braking_stop_time_s=settings.duration(None, 2.5)).items()})


def _six_dof_mujoco(settings: SuiteSettings, section: Section) -> None:
    from ..report.figures_6dof import engines_figure
    from .mujoco_cargo import mujoco_available
    from .six_dof_mujoco import compare

    why = mujoco_available()
    if why is not None:
        section.details.append(f"Skipped: {why}.")
        return
    outcome = compare(settings.ssp_path, quick=settings.quick)
    section.rows += outcome.rows
    section.details += outcome.details
    ramps = {}
    for name, runs in outcome.runs.items():
        if name.endswith("ramp"):
            ramps[name] = {engine: {"a": np.abs(run.a_longitudinal), "tensions": run.tensions_N,
                                    "slide": run.sliding_distance_m} for engine, run in zip(("FMU", "MuJoCo"), runs)}
    section.figures["six_dof_mujoco"] = engines_figure(settings.out_dir / "figures" / "six_dof_mujoco_ramps.png",
                                                       ramps, outcome.a_star, "1 ms steps")


def _native(settings: SuiteSettings, section: Section) -> None:
    import zipfile

    from .ecos_fmi3 import ecos_alone_rows, ecos_system_rows
    from .hosts import HostUnavailable
    from .native import libcosim_rows, native_6dof_check, native_variant_check, no_python_rows
    from .native_alone import native_alone_rows
    from .ssp2 import ssp2_check
    from .windows import windows_check

    work = settings.out_dir / "work" / "native"
    fmus = {}
    with zipfile.ZipFile(settings.ssp_path) as z:
        for name in z.namelist():
            if name.startswith("resources/") and name.endswith(".fmu"):
                target = work / "fmus" / Path(name).name
                target.parent.mkdir(parents=True, exist_ok=True)
                target.write_bytes(z.read(name))
                fmus[target.stem] = target

    def is_native(stem: str) -> bool:  # <Model>C (FMI 2.0) or <Model>C3 (FMI 3.0) beside <Model>.fmu
        return (stem.endswith("C") and stem[:-1] in fmus) or (stem.endswith("C3") and stem[:-2] in fmus)

    native = {stem: path for stem, path in fmus.items() if is_native(stem)}
    python = {stem: path for stem, path in fmus.items() if stem not in native}
    section.details.append(f"native FMUs in the archive: {', '.join(sorted(native)) or 'none'}.")
    section.rows += native_alone_rows(native, python)
    section.rows += native_variant_check(settings.ssp_path, stop_time_s=settings.duration(10.0, 2.0))
    section.rows += ssp2_check(settings.ssp_path, stop_time_s=settings.duration(10.0, 2.0))
    # the 6-DOF braking case; the quick form brings the 0.8 g braking forward to t = 0 so that it is in the run
    section.rows += native_6dof_check(settings.ssp_path, stop_time_s=settings.duration(4.5, 0.5),
                                      overrides=("manoeuvre.manoeuvre_start=0",) if settings.quick else ())
    section.rows += no_python_rows(native, work / "ecos")
    # the FMI 3.0 FMUs in ecos, a third-party FMI 3.0 host: alone, and the FMI 3.0 system as SSP 1.0 (ecos refuses 2.0)
    for rows, details in (ecos_alone_rows(native), ecos_system_rows(settings.ssp_path, work / "ecos-fmi3",
                                                                     stop_time_s=settings.duration(10.0, 2.0))):
        section.rows += rows
        section.details += details
    section.rows += libcosim_rows(settings.ssp_path, stop_time_s=settings.duration(10.0, 2.0))
    try:
        section.rows += windows_check(settings.ssp_path, work / "windows", stop_time_s=settings.duration(5.0, 1.0))
        # the 6-DOF cargo's win64 binary too: its braking twin with the braking from t = 0 and mu = 0.1 (it slides)
        section.rows += windows_check(settings.ssp_path, work / "windows-6dof", variant="native-braking-0p8g-6dof",
                                      stop_time_s=settings.duration(1.0, 0.3),
                                      overrides=("manoeuvre.manoeuvre_start=0", "manoeuvre.ramp_time=0",
                                                 "cargo.mu=0.1"))
    except HostUnavailable as exc:
        section.details.append(f"win64 under Wine not run: {exc}")


def _paper(settings: SuiteSettings, section: Section) -> None:
    from .paper import paper_check_rows

    section.rows += paper_check_rows()


SECTIONS = (
    ("analytical", "1. Analytical: sine road vs the 3-DOF frequency response", _analytical,
     "run_ssp on paper-sine (default SSD and the literal-eq13 variant), steady-state amplitude and phase of "
     "z_tire, z_platform, z_cargo and the response frequency, against Eq. 16-22 (module "
     "`cargo_cosim.verification.analytical`)."),
    ("monolithic", "2. Monolithic: class E road vs one ODE on the same road", _monolithic,
     "run_ssp on class-E-60kmh (EQUIVALENT) and ropes-class-E-60kmh (ROPES) against "
     "`physics.reference.simulate_monolithic` on the same filtered-white-noise realization."),
    ("convergence", "3. Convergence: error vs communication step", _convergence,
     "Max |z_cargo error| against the monolithic solution for h = 0.5, 1, 2, 5, 10 ms, Jacobi and Gauss-Seidel, "
     "no extrapolation; fitted order p (expected 1 +- 0.25)."),
    ("third-party", "4. Third-party masters on ssp/build/system.ssp", _third_party,
     "libcosim, ecos (libecosc and the native CLI) and FMPy's simulate_ssp on the same archive at the same step, "
     "every Real output against our Jacobi run; tolerance 1e-9 of the signal range. Direct-feedthrough outputs: "
     "ecos records them as we do (after the inputs of t_k are set), libcosim and FMPy before (inputs of t_(k-1)), "
     "so those hosts' rows compare with our rows rebuilt as stale (each row's note says which)."),
    ("fmu-alone", "5. Each FMU alone in FMPy vs the physics layer", _fmu_alone,
     "fmpy.simulate_fmu of RoadProfile, VehicleSuspension, CargoSecuring with held inputs, against the physics "
     "functions they bundle."),
    ("swap", "6. Swapping a model: the C VehicleSuspension via a variant .ssd", _swap,
     "c-vehicle.ssd changes only the vehicle's source; run_ssp (Jacobi, Gauss-Seidel) and "
     "libcosim, C vehicle vs Python vehicle; libcosim's C-vehicle run vs ours (feedthrough outputs vs our rows "
     "rebuilt as stale, as in section 4)."),
    ("paper", "7. The paper: cargo-cosim paper-check rows", _paper,
     "Every number of Zhang et al. 2023 that the models compute, within its documented tolerance or documented "
     "as not reproducible."),
    ("six-dof", "8. The 6-DOF cargo: braking and cornering vs the EN 12195-1 balances", _six_dof,
     "The braking-0p8g-6dof and cornering-0p5g-6dof variants (CargoSecuring6DOF + DrivingManoeuvre): the run's "
     "sliding/tipping flags against the friction + lashing balance and the tipping moment balance that the FMU "
     "computes from the same ropes and friction; Figs. 14-16 equivalents of the 6-DOF model under class E and the "
     "cargo pose and rope tensions during braking (module `cargo_cosim.verification.six_dof`)."),
    ("six-dof-mujoco", "9. The 6-DOF cargo against MuJoCo", _six_dof_mujoco,
     "The same cargo rebuilt in MuJoCo (an independent multibody engine) from the FMU's parameters: box on a "
     "plane, six tension-only tendons, braking as tilted gravity, hard stick; rest, a slow and a fast braking ramp "
     "past the onset, steady 0.8 g braking and 0.5 g cornering, against the CargoSecuring6DOF FMU in FMPy "
     "(module `cargo_cosim.verification.six_dof_mujoco`; skipped without the `mujoco` extra)."),


    ("native", "10. Native FMUs: the C FMUs (FMI 2.0 and 3.0) against the pythonfmu FMUs", _native,
     "Each native FMU alone vs the pythonfmu FMU in FMPy on the same inputs (road with every generator, vehicle, "
     "cargo with both stiffness models and slack episodes, every manoeuvre, the 6-DOF cargo held, sliding, "
     "cornering and on a 3 x 3 grid); `--variant native` vs the default system in run_ssp on paper-sine and the "
     "class E sets, and `--variant native-braking-0p8g-6dof` vs `braking-0p8g-6dof`; every native FMU (FMI 2.0 and "
     "3.0) in the native ecos with no Python in the process; libcosim on the native variant against our Jacobi run "
     "(1e-9, as section 4); each FMI 3.0 FMU alone in ecos (every case above) against the FMI 2.0 FMU in ecos and "
     "against FMPy from ecos' communication points, the parameters (Int32 ones too) read back; the FMI 3.0 system "
     "in ecos (as an SSP 1.0 file: ecos refuses SSP 2.0) against run_ssp Jacobi on `system-ssp2.ssp` (1e-9, as "
     "section 4) and against the FMI 2.0 system in ecos; the win64 binaries of the native variant and of the 6-DOF "
     "braking twin under Wine vs linux64; the SSP 2.0 system (`system-ssp2.ssp`, FMI 3.0 native FMUs, and each of "
     "its variants) vs the SSP 1.0 system's variant of the same name in run_ssp, both algorithms, both stepping "
     "loops (modules `cargo_cosim.verification.native`, `native_alone`, `ecos_fmi3`, `windows`, `ssp2`). Tolerance "
     "1e-12 of each signal's range unless stated."),
)


def run_suite(settings: SuiteSettings, progress: Optional[Progress] = None,
              only: Optional[Sequence[str]] = None, terminal: bool = False) -> SuiteResult:
    """Run the sections (all, or those whose key is in ``only``) and return their rows and figures.

    ``progress`` gets a line per section start and end, per failing row (with its reason) and, unless
    ``terminal`` (then a progress bar per section counts the runs), per run."""
    progress = progress or (lambda message: None)
    settings.out_dir.mkdir(parents=True, exist_ok=True)
    sections = []
    for key, title, func, description in SECTIONS:
        if only and key not in only:
            continue
        if key == "swap" and not settings.c_vehicle:
            continue
        section = Section(key=key, title=title, description=description)
        _guard(section, lambda func=func, section=section: func(settings, section), progress, terminal)
        sections.append(section)
    return SuiteResult(sections=sections)
