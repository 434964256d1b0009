"""Check: the native FMUs' win64 binaries really run, in a Windows process, and give their linux64 numbers.

A small FMI 2.0 host (``fmi2_host/fmi2_host.c``: Jacobi, inputs held, t_k = k h) is compiled twice from one
source, for Linux with the system compiler and for Windows with MinGW-w64 (``x86_64-w64-mingw32-gcc``); the
Windows build runs under Wine (Debian's ``wine64``), loading each FMU's ``binaries/win64/<id>.dll``, the Linux
build loads ``binaries/linux64/<id>.so``. Both step the same system (a packed variant whose components are
native FMUs, e.g. ``native`` on ``paper-sine``) with the same start values (resolved by our SSP reader) and
connections, and write every Real output at every step with 17 digits; the rows compare the two, column by
column, against 1e-12 of each signal's range (the two C libraries' sin/cos/exp may differ in the last bit).
"""

from __future__ import annotations

import os
import shutil
import subprocess
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import List, Optional, Sequence, Tuple

import numpy as np

from .common import load, signal_range
from .hosts import HostUnavailable
from .rows import CheckRow, range_row, status_row

CHECK = "win64 binaries"
RANGE_TOL = 1e-12
HOST_SOURCE = Path(__file__).resolve().parent / "fmi2_host" / "fmi2_host.c"
_PLATFORM_FOLDER = {"linux": "linux64", "windows": "win64"}
_SUFFIX = {"linux": ".so", "windows": ".dll"}


def wine_executable() -> str:
    """``wine64`` (or ``wine``) on PATH, or Debian's /usr/lib/wine/wine64; HostUnavailable with the fix."""
    for name in ("wine64", "wine"):
        found = shutil.which(name)
        if found:
            return found
    if Path("/usr/lib/wine/wine64").is_file():
        return "/usr/lib/wine/wine64"
    raise HostUnavailable("Wine is not installed (apt-get install wine64): the win64 binaries cannot be run here")


def build_host(platform: str, out_dir: Path) -> Path:
    """Compile the host for ``linux`` (cc) or ``windows`` (MinGW-w64); HostUnavailable if the compiler is missing."""
    from ..fmi.native.build import find_compiler, fmi_header_dir

    compiler = find_compiler(platform)
    if compiler is None:
        what = "a C compiler (cc)" if platform == "linux" else "MinGW-w64 (apt-get install gcc-mingw-w64-x86-64)"
        raise HostUnavailable(f"no {what}: the FMI host for {platform} cannot be built")
    out_dir.mkdir(parents=True, exist_ok=True)
    target = out_dir / ("fmi2_host.exe" if platform == "windows" else "fmi2_host")
    flags = ["-static-libgcc"] if platform == "windows" else ["-ldl"]
    command = [compiler, "-O2", "-std=c99", "-Wall", "-Wextra", f"-I{fmi_header_dir()}", str(HOST_SOURCE), "-o",
               str(target), *flags]
    done = subprocess.run(command, capture_output=True, text=True, timeout=300)
    if done.returncode != 0:
        raise RuntimeError(f"compiling the FMI host failed: {' '.join(command)}\n{done.stderr}")
    return target


@dataclass(frozen=True)
class HostRun:
    names: Tuple[str, ...]
    values: np.ndarray  # (rows, 1 + columns): time first
    command: str


def _config(system, platform: str, workdir: Path, step_size_s: float, n_steps: int) -> Tuple[str, List[str]]:
    """The host's configuration text for ``system`` (a FlatSystem of native FMUs) and the recorded labels."""
    from fmpy import read_model_description

    lines, labels, variables = [], [], {}
    for comp in system.components:
        folder = workdir / comp.name
        if not folder.is_dir():
            with zipfile.ZipFile(comp.fmu_path) as archive:
                archive.extractall(folder)
        md = read_model_description(str(folder / "modelDescription.xml"))
        identifier = md.coSimulation.modelIdentifier
        relative = f"{comp.name}/binaries/{_PLATFORM_FOLDER[platform]}/{identifier}{_SUFFIX[platform]}"
        if not (workdir / relative).is_file():
            raise HostUnavailable(f"{comp.fmu_path} has no {_PLATFORM_FOLDER[platform]} binary (built without MinGW?)")
        library = relative.replace("/", "\\") if platform == "windows" else str(workdir / relative)
        lines.append(f"fmu {comp.name} {library} {md.guid}")
        variables[comp.name] = {v.name: v for v in md.modelVariables}
        for name, value in comp.start_values.items():
            v = variables[comp.name][name]
            if v.type == "Real":
                lines.append(f"real {comp.name} {v.valueReference} {float(value)!r}")
            elif v.type in ("Integer", "Enumeration"):
                lines.append(f"int {comp.name} {v.valueReference} {int(value)}")
            else:
                raise ValueError(f"{comp.name}.{name}: the host sets Real and Integer start values only")
    for c in system.connections:
        if c.factor != 1.0 or c.offset != 0.0 or c.mapping is not None:
            raise ValueError(f"connection {c.source} -> {c.target} converts its value: the host connects plainly")
        src = variables[c.source.component][c.source.variable]
        dst = variables[c.target.component][c.target.variable]
        lines.append(f"connect {c.source.component} {src.valueReference} {c.target.component} {dst.valueReference}")
    for comp in system.components:
        for v in variables[comp.name].values():
            if v.causality == "output" and v.type == "Real":
                labels.append(f"{comp.name}.{v.name}")
                lines.append(f"record {comp.name} {v.valueReference} {comp.name}.{v.name}")
    lines.append(f"run {step_size_s!r} {n_steps}")
    return "\n".join(lines) + "\n", labels


def run_host(system, platform: str, workdir: Path, step_size_s: float, n_steps: int,
             host: Optional[Path] = None) -> HostRun:
    """Run ``system`` in the host built for ``platform`` (``windows``: under Wine, prefix in the cargo-cosim
    cache); raises HostUnavailable when the compiler or Wine is missing, RuntimeError when the run fails."""
    workdir.mkdir(parents=True, exist_ok=True)
    host = host or build_host(platform, workdir / f"host-{platform}")
    text, labels = _config(system, platform, workdir, step_size_s, n_steps)
    config = workdir / f"{platform}.cfg"
    config.write_text(text, encoding="utf-8")
    out = workdir / f"{platform}.csv"
    env = {k: v for k, v in os.environ.items() if k not in ("LD_PRELOAD", "PYTHONPATH", "PYTHONHOME")}
    if platform == "windows":
        from ..master.fmu_cache import cache_root

        env.update(WINEPREFIX=str(cache_root() / "wine-prefix"), WINEDEBUG="-all")
        command = [wine_executable(), str(host), config.name, out.name]
    else:
        command = [str(host), config.name, out.name]
    done = subprocess.run(command, cwd=workdir, env=env, capture_output=True, text=True, timeout=600)
    if done.returncode != 0 or not out.is_file():
        raise RuntimeError(f"{' '.join(command)} (in {workdir}) exited {done.returncode}: {done.stderr[-1500:]}")
    table = np.loadtxt(out, delimiter=",", skiprows=1, ndmin=2)
    return HostRun(("time", *labels), table, " ".join(command))


def windows_check(archive: Path, workdir: Path, *, variant: str = "native", parameter_set: Optional[str] = None,
                  stop_time_s: float = 5.0, overrides: Sequence[str] = ()) -> List[CheckRow]:
    """Rows: the host ran on both platforms, then every recorded output, win64 against linux64 (``overrides``:
    ``--set`` values, e.g. to bring a manoeuvre forward in a short run)."""
    system = load(archive, variant=variant, parameter_set=parameter_set, overrides=overrides)
    h = system.default_experiment.step_size or 1e-3
    n = int(round(stop_time_s / h))
    linux = run_host(system, "linux", workdir / "linux", h, n)
    windows = run_host(system, "windows", workdir / "windows", h, n)
    label = f"fmi2_host win64 under Wine vs linux64 ({variant}, {parameter_set or 'defaults'})"
    rows = [status_row(CHECK, label, "both ran every step", linux.values.shape == windows.values.shape
                       and linux.values.shape[0] == n + 1, f"{n} steps of {h:g} s; {windows.command}")]
    for j, name in enumerate(linux.names[1:], start=1):
        ref, got = linux.values[:, j], windows.values[:, j]
        rows.append(range_row(CHECK, label, name, float(np.max(np.abs(got - ref))), signal_range(ref), RANGE_TOL,
                              "", "same host source, same FMU sources; MinGW/msvcrt vs gcc/glibc"))
    return rows


__all__ = ["CHECK", "build_host", "run_host", "windows_check", "wine_executable"]
