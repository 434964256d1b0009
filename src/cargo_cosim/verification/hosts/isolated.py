"""Run a host adapter in a child Python process, so that a crash of a native engine cannot take ours down.

libcosim and libecosc are C++ engines loaded into the process with ctypes; a segfault there (libcosim without a
step size is one) would kill the test runner or ``cargo-cosim verify``. :func:`run_isolated` starts
``python -m cargo_cosim.verification.hosts.isolated``, hands it the request as JSON on stdin and reads the series
back from an ``.npz`` file. A child that dies by a signal becomes a :class:`HostError` naming the signal.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Callable, Dict

import numpy as np

from .. import progress
from .base import HostError, HostRequest, HostRun, HostUnavailable

TIMEOUT_S = 1800.0


def _adapters() -> Dict[str, Callable[[HostRequest], HostRun]]:
    from .ecos_host import run_ecos_cli, run_ecos_library
    from .fmpy_host import run_fmpy_ssp
    from .libcosim_host import run_libcosim

    return {"libcosim": run_libcosim, "ecos-cli": run_ecos_cli, "ecos-lib": run_ecos_library,
            "fmpy-ssp": run_fmpy_ssp}


def _request_to_json(request: HostRequest) -> str:
    return json.dumps({
        "ssp_path": str(request.ssp_path), "step_size_s": request.step_size_s, "stop_time_s": request.stop_time_s,
        "start_time_s": request.start_time_s, "variables": list(request.variables),
        "parameter_set": request.parameter_set,
        "start_values": [[k, v] for k, v in request.start_values.items()],
    })


def _request_from_json(text: str) -> HostRequest:
    d = json.loads(text)
    return HostRequest(ssp_path=Path(d["ssp_path"]), step_size_s=d["step_size_s"], stop_time_s=d["stop_time_s"],
                       start_time_s=d["start_time_s"], variables=tuple(d["variables"]),
                       parameter_set=d["parameter_set"], start_values={k: v for k, v in d["start_values"]})


def run_isolated(adapter: str, request: HostRequest, label: str = "") -> HostRun:
    """Run adapter ``adapter`` ("libcosim", "ecos-cli", "ecos-lib", "fmpy-ssp") on ``request`` in a child;
    ``label`` names the run in the progress line (a run expected to fail says so there)."""
    if adapter not in _adapters():
        raise HostError(f"unknown host adapter {adapter!r} (known: {', '.join(_adapters())})")
    with tempfile.TemporaryDirectory(prefix="cargo-cosim-host-") as folder, \
            progress.step(label or f"{adapter}, {request.stop_time_s:g} s"):
        out = Path(folder) / "run.npz"
        command = [sys.executable, "-m", "cargo_cosim.verification.hosts.isolated", adapter, str(out)]
        try:
            proc = subprocess.run(command, input=_request_to_json(request), capture_output=True, text=True,
                                  timeout=TIMEOUT_S)
        except subprocess.TimeoutExpired:
            raise HostError(f"{adapter}: no result after {TIMEOUT_S} s") from None
        if proc.returncode < 0:
            name = signal.Signals(-proc.returncode).name
            raise HostError(f"{adapter}: the host process died by {name}: {proc.stderr.strip()[-400:]}")
        if proc.returncode == 3:
            raise HostUnavailable(proc.stderr.strip().splitlines()[-1])
        if proc.returncode != 0 or not out.is_file():
            lines = proc.stderr.strip().splitlines()
            raise HostError(lines[-1] if lines else f"{adapter}: exit code {proc.returncode}")
        with np.load(out, allow_pickle=False) as data:
            meta = json.loads(str(data["meta"]))
            series = {name: data[f"s{j}"].copy() for j, name in enumerate(meta["names"])}
            time_s = data["time_s"].copy()
    return HostRun(tool=meta["tool"], version=meta["version"], invocation=meta["invocation"], time_s=time_s,
                   series=series, notes=tuple(meta["notes"]), wall_time_s=meta["wall_time_s"])


def _child(argv) -> int:
    adapter, out = argv[0], Path(argv[1])
    request = _request_from_json(sys.stdin.read())
    try:
        run = _adapters()[adapter](request)
    except HostUnavailable as exc:
        print(str(exc), file=sys.stderr)
        return 3
    except HostError as exc:
        print(str(exc), file=sys.stderr)
        return 1
    names = list(run.series)
    meta = {"tool": run.tool, "version": run.version, "invocation": run.invocation, "notes": list(run.notes),
            "wall_time_s": run.wall_time_s, "names": names}
    arrays = {f"s{j}": run.series[name] for j, name in enumerate(names)}
    np.savez(out, meta=np.array(json.dumps(meta)), time_s=run.time_s, **arrays)
    sys.stdout.flush()
    # Skip interpreter teardown: native engines and embedded pythonfmu interpreters have crashed in atexit hooks.
    os._exit(0)


if __name__ == "__main__":  # pragma: no cover - exercised through run_isolated
    sys.exit(_child(sys.argv[1:]))
