"""Whole-process ``run_ssp`` of a 1 s simulation: import, unpack, instantiate, run, write the CSV.

Command (the installed console script, not the pyenv shim, whose bash wrapper alone costs ~0.1-0.3 s)::

    run_ssp SYSTEM.ssp --parameter-set class-E-60kmh --stop-time 1 --output OUT.csv --force --quiet

Warm: the unpack caches (``$XDG_CACHE_HOME/cargo-cosim``, ``$CARGO_COSIM_CACHE_DIR``) hold this archive and its FMUs
from an earlier run (the case the target is about: unpacked FMUs cached by content hash between runs). Cold: both
caches point to an empty temporary folder, so the archive and every FMU are unpacked again.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Dict, List

from bench_common import PARAMETER_SET, median


def run_ssp_command() -> List[str]:
    script = Path(sys.executable).parent / "run_ssp"
    if script.is_file():
        return [str(script)]
    found = shutil.which("run_ssp")
    return [found] if found else [sys.executable, "-c", "import sys; from cargo_cosim.cli import run_ssp_main; "
                                                         "sys.exit(run_ssp_main())"]


class RunFailed(RuntimeError):
    pass


def _once(ssp: Path, out: Path, env: Dict[str, str]) -> float:
    command = run_ssp_command() + [str(ssp), "--parameter-set", PARAMETER_SET, "--stop-time", "1", "--output",
                                   str(out), "--force", "--quiet"]
    started = time.perf_counter()
    proc = subprocess.run(command, capture_output=True, text=True, env=env)
    wall = time.perf_counter() - started
    if proc.returncode != 0:
        raise RunFailed(f"run_ssp exit {proc.returncode}: {proc.stderr.strip()[-200:]}")
    return wall


def whole_process(ssp: Path, runs: int = 5) -> Dict[str, object]:
    with tempfile.TemporaryDirectory(prefix="cargo-cosim-bench-startup-") as folder:
        out = Path(folder) / "out.csv"
        env = dict(os.environ)
        failures: List[str] = []

        def attempt(e: Dict[str, str]):
            try:
                return _once(ssp, out, e)
            except RunFailed as exc:  # a crash is reported, not hidden, and does not end the benchmark
                failures.append(str(exc))
                return None

        attempt(env)  # fill the caches
        warm = [w for w in (attempt(env) for _ in range(runs)) if w is not None]
        cold_env = dict(env, XDG_CACHE_HOME=str(Path(folder) / "xdg"), CARGO_COSIM_CACHE_DIR=str(Path(folder) / "cc"))
        cold = attempt(cold_env)
    if not warm:
        raise RuntimeError("every whole-process run_ssp failed: " + "; ".join(failures))
    nan = float("nan")
    return {"warm_median_s": median(warm), "warm_min_s": min(warm), "warm_max_s": max(warm),
            "cold_s": nan if cold is None else cold, "failures": failures,
            "command": " ".join(Path(c).name if i == 0 else c for i, c in enumerate(run_ssp_command()))
            + f" SYSTEM.ssp --parameter-set {PARAMETER_SET} --stop-time 1 --output OUT.csv --force --quiet"}
