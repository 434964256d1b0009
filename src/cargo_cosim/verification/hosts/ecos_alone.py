"""Run FMUs alone in ecos (libecosc through ecospy), with inputs that change every step, in a child process.

:func:`run_ecos_alone` hands a list of :class:`AloneJob` to ``python -m cargo_cosim.verification.hosts.ecos_alone``
(an ``.npz`` in, an ``.npz`` out, as :mod:`.isolated` does for whole systems) so that a crash of the engine cannot
take ours down. Per job the child does, in one ecos simulation of one model (FMI 2.0 or 3.0: ecos' fmilibcpp
picks the version from the modelDescription)::

    s = EcosSimulationStructure(); s.add_model("model", FMU)
    sim = EcosSimulation(structure=s, step_size=H)
    set_integer / set_real / set_bool of every parameter and of the inputs of row 0
    init(0.0)                            -> row 0 of the outputs; the parameters read back
    n x (set the inputs of row k; step(1); get_real / get_integer / get_bool of the outputs)  -> rows 1..n

The integer and Boolean calls are ecos' own per type (on FMI 3.0 they become fmi3SetInt32/fmi3GetBoolean), so a
job with Int32 parameters and Boolean outputs goes through those paths. ecos steps from ``get_time()``, which it
accumulates (t_(k+1) = t_k + h in double precision, not t0 + k h); each run returns the time before every step
(row k) so that a reference host can be driven from the same communication points.

ecospy needs Debian's ``libtbb12``; without it the child exits 3 and :func:`run_ecos_alone` raises
:class:`HostUnavailable` with the loader's message.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from .. import progress
from .base import HostError, HostUnavailable

TOOL = "ecos (libecosc via ecospy), one model"
TIMEOUT_S = 1800.0
Value = Union[bool, int, float]
INVOCATION = ("EcosSimulationStructure().add_model('model', FMU); EcosSimulation(structure=..., step_size=h); "
              "set_integer/set_real/set_bool of the parameters and inputs; init(0.0); "
              "n x (set the inputs of t_k; step(1); get_real/get_integer/get_bool of the outputs)")


@dataclass(frozen=True)
class AloneJob:
    """One FMU alone: ``inputs[k]`` (columns ``input_names``) is set before the step from t_k (row 0 before
    ``init``); ``n_steps = len(inputs) - 1`` steps of ``step_size_s``."""

    fmu: Path
    parameters: Mapping[str, Value]
    input_names: Tuple[str, ...]
    inputs: np.ndarray
    outputs: Tuple[str, ...]
    step_size_s: float

    def __post_init__(self) -> None:
        shape = np.shape(self.inputs)
        if len(shape) != 2 or shape[0] < 2 or shape[1] != len(self.input_names):
            raise ValueError(f"{self.fmu}: inputs must be (n_steps + 1) x {len(self.input_names)} values, "
                             f"got shape {shape}")
        if not self.outputs:
            raise ValueError(f"{self.fmu}: at least one output to record is required")


@dataclass(frozen=True)
class AloneRun:
    """``outputs[k]`` after step k (row 0 after ``init``); ``time_s[k]`` ecos' ``get_time()`` at row k;
    ``read_back`` each parameter's value read from the FMU after ``init``; ``error`` the engine's message when
    the job failed (then the arrays are empty)."""

    outputs: np.ndarray
    time_s: np.ndarray
    read_back: Dict[str, float] = field(default_factory=dict)
    error: Optional[str] = None


def run_ecos_alone(jobs: Sequence[AloneJob]) -> List[AloneRun]:
    """Run ``jobs`` one after another in one child process; one :class:`AloneRun` per job, in order."""
    with tempfile.TemporaryDirectory(prefix="cargo-cosim-ecos-alone-") as folder, \
            progress.step(f"ecos, {len(jobs)} FMU runs alone"):
        source, target = Path(folder) / "jobs.npz", Path(folder) / "runs.npz"
        meta = [{"fmu": str(Path(j.fmu).resolve()), "parameters": [[k, v] for k, v in j.parameters.items()],
                 "input_names": list(j.input_names), "outputs": list(j.outputs), "step_size_s": j.step_size_s}
                for j in jobs]
        arrays: Dict[str, Any] = {f"in{i}": np.asarray(j.inputs, dtype=float) for i, j in enumerate(jobs)}
        np.savez(source, meta=np.array(json.dumps(meta)), **arrays)
        command = [sys.executable, "-m", "cargo_cosim.verification.hosts.ecos_alone", str(source), str(target)]
        try:
            proc = subprocess.run(command, capture_output=True, text=True, timeout=TIMEOUT_S)
        except subprocess.TimeoutExpired:
            raise HostError(f"{TOOL}: no result after {TIMEOUT_S} s") from None
        lines = proc.stderr.strip().splitlines()
        if proc.returncode == 3:
            raise HostUnavailable(lines[-1] if lines else f"{TOOL}: not available")
        if proc.returncode != 0 or not target.is_file():
            how = f"died by signal {-proc.returncode}" if proc.returncode < 0 else f"exit code {proc.returncode}"
            raise HostError(f"{TOOL}: the child process {how}: {lines[-1] if lines else 'no message'}")
        with np.load(target, allow_pickle=False) as data:
            results = json.loads(str(data["meta"]))
            return [AloneRun(outputs=data[f"out{i}"].copy(), time_s=data[f"t{i}"].copy(),
                             read_back=dict(r["read_back"]), error=r["error"]) for i, r in enumerate(results)]


# --- the child ----------------------------------------------------------------------------------------------

_REAL = ("Real", "Float64")
_INTEGER = ("Integer", "Int32", "Enumeration")


def _variable_types(fmu: str) -> Dict[str, str]:
    from fmpy import read_model_description

    return {v.name: v.type for v in read_model_description(fmu).modelVariables}


def _set(sim, types: Mapping[str, str], name: str, value: Value) -> None:
    identifier = f"model::{name}"
    kind = types[name]
    if kind in _REAL:
        sim.set_real(identifier, float(value))
    elif kind in _INTEGER:
        sim.set_integer(identifier, int(value))
    elif kind == "Boolean":
        sim.set_bool(identifier, bool(value))
    else:
        raise HostError(f"{TOOL}: {name} is a {kind}, which this adapter does not set")


def _get(sim, types: Mapping[str, str], name: str) -> float:
    identifier = f"model::{name}"
    kind = types[name]
    if kind in _REAL:
        return float(sim.get_real(identifier))
    if kind in _INTEGER:
        return float(sim.get_integer(identifier))
    if kind == "Boolean":
        return float(sim.get_bool(identifier))
    raise HostError(f"{TOOL}: {name} is a {kind}, which this adapter does not read")


def _run_job(spec: Mapping, inputs: np.ndarray) -> Tuple[np.ndarray, np.ndarray, Dict[str, float]]:
    from ecospy import EcosLib, EcosSimulation, EcosSimulationStructure

    types = _variable_types(spec["fmu"])
    for name in [p for p, _ in spec["parameters"]] + spec["input_names"] + spec["outputs"]:
        if name not in types:
            raise HostError(f"{TOOL}: {spec['fmu']} has no variable {name!r}")
    structure = EcosSimulationStructure()
    structure.add_model("model", spec["fmu"])
    sim = EcosSimulation(structure=structure, step_size=spec["step_size_s"])
    try:
        for name, value in spec["parameters"]:
            _set(sim, types, name, value)
        names = spec["input_names"]
        for name, value in zip(names, inputs[0]):
            _set(sim, types, name, value)
        if not sim.init(0.0):
            raise HostError(f"{TOOL}: init failed: {EcosLib.get_last_error()}")
        n = len(inputs) - 1
        rows = np.empty((n + 1, len(spec["outputs"])))
        times = np.empty(n + 1)
        rows[0] = [_get(sim, types, o) for o in spec["outputs"]]
        for k in range(n):
            times[k] = sim.get_time()
            for name, value in zip(names, inputs[k]):
                _set(sim, types, name, value)
            sim.step(1)
            rows[k + 1] = [_get(sim, types, o) for o in spec["outputs"]]
        times[n] = sim.get_time()
        read_back = {name: _get(sim, types, name) for name, _ in spec["parameters"]}
        sim.terminate()
    finally:
        sim.free()
        structure.free()
    return rows, times, read_back


def _child(argv: Sequence[str]) -> int:
    source, target = Path(argv[0]), Path(argv[1])
    try:
        from ecospy import EcosLib
    except (ImportError, OSError) as exc:
        hint = " (Debian: apt-get install -y libtbb12)" if "libtbb" in str(exc) else ""
        print(f"{TOOL}: ecospy cannot load libecosc here: {exc}{hint}", file=sys.stderr)
        return 3
    EcosLib.set_log_level("warn")
    with np.load(source, allow_pickle=False) as data:
        specs = json.loads(str(data["meta"]))
        inputs = [data[f"in{i}"].copy() for i in range(len(specs))]
    arrays: Dict[str, Any] = {}
    results = []
    for i, spec in enumerate(specs):
        try:
            rows, times, read_back = _run_job(spec, inputs[i])
            error = None
        except Exception as exc:  # noqa: BLE001 - ecospy raises a bare Exception with the engine's message
            rows, times, read_back, error = np.empty((0, 0)), np.empty(0), {}, f"{spec['fmu']}: {exc}"
        arrays[f"out{i}"], arrays[f"t{i}"] = rows, times
        results.append({"read_back": list(read_back.items()), "error": error})
    np.savez(target, meta=np.array(json.dumps(results)), **arrays)
    sys.stdout.flush()
    # Skip interpreter teardown: native engines have crashed in atexit hooks (see .isolated).
    os._exit(0)


__all__: Tuple[str, ...] = ("AloneJob", "AloneRun", "INVOCATION", "TOOL", "run_ecos_alone")


if __name__ == "__main__":  # pragma: no cover - exercised through run_ecos_alone
    sys.exit(_child(sys.argv[1:]))
