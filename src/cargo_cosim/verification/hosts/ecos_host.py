"""Run an SSP system in ecos (github.com/Ecos-platform/ecos), the C++ co-simulation engine that ``ecospy`` ships.

Two ways into the same engine:

* :func:`run_ecos_cli` runs the native ``ecos`` executable in a separate process, the way a user without Python
  would. Exact invocation (cwd = a fresh folder, where ecos writes ``<ssp stem>.csv``)::

      LD_PRELOAD=<libpython3.x.so> PYTHONPATH=<this interpreter's sys.path> \\
      ecos simulate --path SYSTEM.ssp --startTime T0 --stepSize H --stopTime T1+H/2 \\
          [--parameterSet NAME] --csvConfig CsvConfig.xml --noParallel -l warn

  pythonfmu FMUs embed CPython: in a host that is not Python, libpython must be preloaded (its symbols are not
  linked into the FMU binary) and the interpreter must find numpy/scipy (``PYTHONPATH``). ecos needs Debian's
  ``libtbb12`` (``apt-get install -y libtbb12``).
* :func:`run_ecos_library` drives ``libecosc`` through ``ecospy.EcosSimulation`` in this process
  (``EcosSimulation(step_size=H, ssp_path=...)``, ``init(T0, NAME)``, ``step(1)``, ``get_real("comp::var")``) and
  reads every value in full double precision.

ecos' fixed-step algorithm is Jacobi (every instance steps from t_k values, then connections transfer). ecos
applies the SSD's inline ParameterBindings only when asked for by ParameterSet name (``--parameterSet`` /
``init(.., NAME)``); with no name the FMUs keep their own start values.

Quirks worked around here:

* The wheel ships without the executable bit; the adapter copies ``ecos`` and ``proxyfmu`` to a cache folder and
  marks them executable there (the installed package is left untouched).
* ``--stopTime T1`` with T1 an exact multiple of the step stops one step short (a ``t + h < stop`` test in
  double precision): the adapter passes T1 + H/2, which ends on exactly N steps.
* The CSV writer formats reals with ``std::to_string`` (``%f``: six decimals, absolute resolution 1e-6 in the
  variable's unit), and the time column with six significant digits: the grid index comes from the
  ``iterations`` column, and a comparison against CLI output must allow the 0.5e-6 rounding of the text.
"""

from __future__ import annotations

import csv
import os
import shutil
import stat
import subprocess
import sys
import sysconfig
import tempfile
import time
from pathlib import Path
from typing import Dict, List, Optional, Tuple

import numpy as np

from .base import HostError, HostRequest, HostRun, HostUnavailable, grid_indices, require_complete, split_name

TOOL_CLI = "ecos (native CLI)"
TOOL_LIB = "ecos (libecosc via ecospy)"
#: Absolute resolution of ecos' CSV numbers (std::to_string prints six decimals); rounding error <= half of it.
CSV_RESOLUTION = 1e-6
TIMEOUT_S = 1800.0


def _ecospy_dir() -> Path:
    try:
        import importlib.util

        spec = importlib.util.find_spec("ecospy")
    except (ImportError, ValueError) as exc:
        raise HostUnavailable(f"ecos: ecospy is not installed: {exc}") from exc
    if spec is None or spec.origin is None:
        raise HostUnavailable("ecos: ecospy is not installed (pip install ecospy)")
    return Path(spec.origin).parent


def ecospy_version() -> str:
    try:
        from importlib.metadata import version

        return version("ecospy")
    except Exception:  # noqa: BLE001 - metadata missing is not fatal for a version string
        return "unknown"


def _cache_dir() -> Path:
    base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    return base / "cargo-cosim" / f"ecos-{ecospy_version()}"


def ecos_executable() -> Path:
    """Path of an executable copy of ecospy's native ``ecos`` (with ``proxyfmu`` beside it)."""
    binaries = _ecospy_dir() / "binaries"
    source = binaries / "ecos"
    if not source.is_file():
        raise HostUnavailable(f"ecos: {source} does not exist (ecospy ships no Linux executable?)")
    if os.access(source, os.X_OK):
        return source
    target_dir = _cache_dir()
    target_dir.mkdir(parents=True, exist_ok=True)
    for name in ("ecos", "proxyfmu"):
        src, dst = binaries / name, target_dir / name
        if src.is_file() and (not dst.is_file() or dst.stat().st_size != src.stat().st_size
                              or dst.stat().st_mtime < src.stat().st_mtime):
            tmp = dst.with_suffix(".tmp")
            shutil.copy2(src, tmp)
            tmp.chmod(tmp.stat().st_mode | stat.S_IXUSR | stat.S_IXGRP | stat.S_IXOTH)
            os.replace(tmp, dst)
    return target_dir / "ecos"


def missing_libraries(binary: Path) -> List[str]:
    """The shared libraries ``binary`` needs that the loader cannot find (``ldd``'s "not found" lines)."""
    try:
        ldd = subprocess.run(["ldd", str(binary)], capture_output=True, text=True, timeout=60)
    except (OSError, subprocess.SubprocessError):
        return []  # no ldd: let the run itself tell
    return [line.split()[0] for line in ldd.stdout.splitlines() if "not found" in line]


def runnable_ecos_executable() -> Path:
    """:func:`ecos_executable`, refused with :class:`HostUnavailable` when a library it links is missing."""
    binary = ecos_executable()
    missing = missing_libraries(binary)
    if missing:
        hint = " (Debian: apt-get install -y libtbb12)" if any("libtbb" in name for name in missing) else ""
        raise HostUnavailable(f"ecos: {binary} needs {', '.join(missing)}, not found here{hint}")
    return binary


def _library_hint(text: str) -> str:
    """The install hint for a loader failure: libtbb12 only when libtbb is what is missing."""
    return " (Debian: apt-get install -y libtbb12)" if "libtbb" in text else ""


def libpython_path() -> Path:
    """The shared libpython of this interpreter (what a non-Python host must preload for pythonfmu FMUs)."""
    libdir = Path(sysconfig.get_config_var("LIBDIR") or sys.base_prefix + "/lib")
    version = f"{sys.version_info.major}.{sys.version_info.minor}"
    names = [sysconfig.get_config_var("LDLIBRARY") or "", f"libpython{version}.so", f"libpython{version}.so.1.0"]
    candidates = [libdir / name for name in names if name.endswith((".so", ".so.1.0"))]
    for candidate in candidates:
        if candidate.is_file():
            return candidate
    raise HostUnavailable(
        f"ecos: no shared libpython{version}.so found (looked at {', '.join(map(str, candidates))}); "
        "pythonfmu FMUs in a non-Python host need a Python built with --enable-shared"
    )


def host_environment() -> Dict[str, str]:
    """Environment for a non-Python host that loads pythonfmu FMUs: LD_PRELOAD libpython, PYTHONPATH = sys.path."""
    env = dict(os.environ)
    preload = str(libpython_path())
    env["LD_PRELOAD"] = preload + (os.pathsep + env["LD_PRELOAD"] if env.get("LD_PRELOAD") else "")
    paths = [p for p in sys.path if p and Path(p).is_dir()]
    env["PYTHONPATH"] = os.pathsep.join(dict.fromkeys(paths))
    return env


def _csv_config_xml(variables: Tuple[str, ...]) -> str:
    by_component: Dict[str, List[str]] = {}
    for name in variables:
        component, variable = split_name(name)
        by_component.setdefault(component, []).append(variable)
    lines = ['<?xml version="1.0" encoding="UTF-8"?>',
             '<ecos:CsvConfig xmlns:ecos="http://github.com/Ecos-platform/libecos/resources/schema/CsvConfig" '
             'decimationFactor="1">', "  <ecos:components>"]
    for component, names in by_component.items():
        lines.append(f'    <ecos:component name="{component}">')
        lines += [f'      <ecos:variable name="{v}"/>' for v in names]
        lines.append("    </ecos:component>")
    lines += ["  </ecos:components>", "</ecos:CsvConfig>", ""]
    return "\n".join(lines)


def ecos_cli_command(request: HostRequest, csv_config: Path) -> List[str]:
    """The ``ecos simulate`` argument list for ``request`` (stop time nudged by H/2, see the module docstring)."""
    command = [
        str(ecos_executable()), "simulate", "--path", str(Path(request.ssp_path).resolve()),
        "--startTime", repr(request.start_time_s), "--stepSize", repr(request.step_size_s),
        # Quirk: an exact multiple of the step stops one step short.
        "--stopTime", repr(request.stop_time_s + 0.5 * request.step_size_s),
    ]
    if request.parameter_set:
        command += ["--parameterSet", request.parameter_set]
    command += ["--csvConfig", str(csv_config), "--noParallel", "-l", "warn"]
    return command


def parse_ecos_csv(path: Path, request: HostRequest, tool: str = TOOL_CLI) -> Tuple[np.ndarray, Dict[str, np.ndarray]]:
    """ecos CSV (``iterations, time, inst::var[REAL], ...``) -> (grid times, {"inst.var": values})."""
    with open(path, newline="", encoding="utf-8") as handle:
        rows = list(csv.reader(handle, skipinitialspace=True))
    if not rows or len(rows[0]) < 2 or rows[0][0].strip() != "iterations":
        raise HostError(f"{tool}: {path} does not look like an ecos CSV (header {rows[0] if rows else 'empty'})")
    header = [h.strip() for h in rows[0]]
    names = []
    for h in header[2:]:
        base = h.rsplit("[", 1)[0]
        component, _, variable = base.partition("::")
        names.append(f"{component}.{variable}")
    data = np.array([[float(x) for x in row] for row in rows[1:] if row], dtype=float)
    if data.size == 0:
        raise HostError(f"{tool}: {path} has no data rows")
    k = data[:, 0].astype(np.int64)
    time_s = request.start_time_s + request.step_size_s * k
    printed = data[:, 1]
    if np.any(np.abs(printed - time_s) > 1e-5 * np.maximum(1.0, np.abs(time_s))):
        raise HostError(f"{tool}: the time column disagrees with iterations x step (step {request.step_size_s} s)")
    return time_s, {name: data[:, 2 + j] for j, name in enumerate(names)}


def run_ecos_cli(request: HostRequest, workdir: Optional[Path] = None) -> HostRun:
    """Run ``request`` with the native ``ecos`` executable; values carry the CSV's 1e-6 absolute resolution."""
    if request.start_values:
        raise HostError(f"{TOOL_CLI}: the command line cannot set start values "
                        f"({', '.join(request.start_values)}); bind them in the SSD and pass parameter_set")
    own_dir = workdir is None
    folder = Path(tempfile.mkdtemp(prefix="cargo-cosim-ecos-")) if own_dir else Path(workdir)
    folder.mkdir(parents=True, exist_ok=True)
    try:
        csv_config = folder / "CsvConfig.xml"
        csv_config.write_text(_csv_config_xml(request.variables), encoding="utf-8")
        command = ecos_cli_command(request, csv_config)
        env = host_environment()
        started = time.perf_counter()
        try:
            proc = subprocess.run(command, cwd=folder, env=env, capture_output=True, text=True, timeout=TIMEOUT_S)
        except subprocess.TimeoutExpired:
            raise HostError(f"{TOOL_CLI}: no result after {TIMEOUT_S} s: {' '.join(command)}") from None
        wall = time.perf_counter() - started
        output = (proc.stdout + proc.stderr).strip()
        if "error while loading shared libraries" in output:
            last = output.splitlines()[-1]
            raise HostUnavailable(f"{TOOL_CLI}: {last}{_library_hint(last)}")
        result_csv = folder / f"{Path(request.ssp_path).stem}.csv"
        if proc.returncode != 0 or not result_csv.is_file():
            tail = "\n".join(output.splitlines()[-5:])
            raise HostError(f"{TOOL_CLI}: exit code {proc.returncode}, no {result_csv.name}: {tail}")
        time_s, series = parse_ecos_csv(result_csv, request)
    finally:
        if own_dir:
            shutil.rmtree(folder, ignore_errors=True)
    grid_indices(time_s, request, TOOL_CLI)
    require_complete(series, time_s, request, TOOL_CLI)
    invocation = (f"LD_PRELOAD={env['LD_PRELOAD']} PYTHONPATH=<sys.path of {sys.executable}> "
                  + " ".join(command))
    return HostRun(
        tool=TOOL_CLI, version=f"ecos {ecospy_version()}", invocation=invocation, time_s=time_s,
        series={name: series[name] for name in request.variables},
        notes=("executable copied to a cache folder with the x bit (the wheel ships it without)",
               "stopTime passed as T1 + H/2 (an exact multiple stops one step short)",
               f"CSV numbers have {CSV_RESOLUTION:g} absolute resolution (std::to_string)"),
        wall_time_s=wall,
    )


def run_ecos_library(request: HostRequest) -> HostRun:
    """Run ``request`` in libecosc through ecospy in this process, reading full-precision values every step."""
    try:
        from ecospy import EcosLib, EcosSimulation
    except (ImportError, OSError) as exc:
        raise HostUnavailable(f"{TOOL_LIB}: ecospy cannot load libecosc here: {exc}{_library_hint(str(exc))}") from exc
    EcosLib.set_log_level("warn")
    identifiers = []
    for name in request.variables:
        component, variable = split_name(name)
        identifiers.append(f"{component}::{variable}")
    started = time.perf_counter()
    try:
        sim = EcosSimulation(step_size=request.step_size_s, ssp_path=str(Path(request.ssp_path).resolve()))
    except Exception as exc:  # noqa: BLE001 - ecospy raises a bare Exception with the engine's message
        raise HostError(f"{TOOL_LIB}: cannot load {request.ssp_path}: {exc}") from None
    try:
        for name, value in request.start_values.items():
            component, variable = split_name(name)
            _set_value(sim, f"{component}::{variable}", value)
        if not sim.init(request.start_time_s, request.parameter_set):
            raise HostError(f"{TOOL_LIB}: init failed: {EcosLib.get_last_error()}")
        n = request.n_steps
        values = np.empty((n + 1, len(identifiers)))
        values[0] = _read(sim, identifiers)
        for k in range(1, n + 1):
            sim.step(1)
            values[k] = _read(sim, identifiers)
        sim.terminate()
    finally:
        sim.free()
    time_s = request.grid_s()
    series = {name: values[:, j].copy() for j, name in enumerate(request.variables)}
    require_complete(series, time_s, request, TOOL_LIB)
    pset = "None" if request.parameter_set is None else repr(request.parameter_set)
    invocation = (f"EcosSimulation(step_size={request.step_size_s!r}, ssp_path={str(request.ssp_path)!r}); "
                  + (f"set_real/set_integer for {len(request.start_values)} start values; " if request.start_values
                     else "")
                  + f"init({request.start_time_s!r}, {pset}); {request.n_steps} x (step(1); get_real('comp::var'))")
    return HostRun(tool=TOOL_LIB, version=f"ecospy {ecospy_version()}", invocation=invocation, time_s=time_s,
                   series=series, wall_time_s=time.perf_counter() - started)


def _set_value(sim, identifier: str, value) -> None:
    try:
        if isinstance(value, bool):
            sim.set_bool(identifier, value)
        elif isinstance(value, int):
            sim.set_integer(identifier, value)
        else:
            sim.set_real(identifier, float(value))
    except Exception as exc:  # noqa: BLE001 - ecospy raises a bare Exception
        raise HostError(f"{TOOL_LIB}: setting {identifier} = {value!r} failed: {exc}") from None


def _read(sim, identifiers) -> List[float]:
    out = []
    for identifier in identifiers:
        try:
            out.append(sim.get_real(identifier))
        except Exception:  # noqa: BLE001 - not a Real: ecos keeps integers apart
            try:
                out.append(float(sim.get_integer(identifier)))
            except Exception as exc:  # noqa: BLE001
                raise HostError(f"{TOOL_LIB}: cannot read {identifier}: {exc}") from None
    return out


__all__: Tuple[str, ...] = ("run_ecos_cli", "run_ecos_library", "host_environment", "libpython_path",
                            "ecos_executable", "parse_ecos_csv", "CSV_RESOLUTION")
