"""What every benchmark runner shares: the system under test, the case (stop time, step), the recorded variables.

The system is the class-E set (``class-E-60kmh``: ISO 8608 class E filtered white noise at 60 km/h, Table 3
securing k3/c3) of ``ssp/build/system.ssp``. When that archive is missing (``cargo-cosim build`` has not packed
it yet) it is packed into a temporary folder from ``ssp/SystemStructure.ssd``, ``ssp/resources`` and the FMUs of
``models/build`` (variants that need other FMUs are left out).

Every runner records the same thing at every communication step: the master's default record (every output of
every component; the peers, which only record Reals, get every Real output).
"""

from __future__ import annotations

import json
import resource
import shutil
import sys
import tempfile
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Dict, List, Optional, Tuple

REPO = Path(__file__).resolve().parent.parent
DEFAULT_SSP = REPO / "ssp" / "build" / "system.ssp"
PARAMETER_SET = "class-E-60kmh"
FMU_NAMES = ("RoadProfile", "VehicleSuspension", "CargoSecuring")


@dataclass(frozen=True)
class Case:
    """One benchmark case: the archive, the simulated span [0, stop_time_s] and the communication step h."""

    ssp_path: str
    stop_time_s: float
    step_size_s: float = 1e-3
    parameter_set: str = PARAMETER_SET

    @property
    def n_steps(self) -> int:
        return int(round(self.stop_time_s / self.step_size_s))

    def to_json(self) -> str:
        return json.dumps(asdict(self))

    @staticmethod
    def from_json(text: str) -> "Case":
        return Case(**json.loads(text))


@dataclass
class Measurement:
    """What one run of one runner reports (times in seconds, memory in MiB).

    ``loop_s`` is the stepping alone (no load, instantiation or initialization), wall clock; ``loop_cpu_s`` the
    CPU time of this process over the same span (all its threads; robust against other processes' load on a
    shared machine); ``total_s`` the whole call of the runner in its process; ``peak_rss_mib`` the process's peak
    resident set size (``ru_maxrss``) at the end.
    ``final`` holds values at t_stop that runners which must agree can be compared by.
    """

    runner: str
    n_steps: int
    loop_s: float
    total_s: float
    loop_cpu_s: float = float("nan")
    peak_rss_mib: float = 0.0
    calls_per_step: Dict[str, int] = field(default_factory=dict)
    final: Dict[str, float] = field(default_factory=dict)
    note: str = ""

    @property
    def us_per_step(self) -> float:
        return self.loop_s / self.n_steps * 1e6


def peak_rss_mib() -> float:
    """This process's peak resident set size in MiB (Linux ``ru_maxrss`` is in KiB)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def ensure_ssp(path: Optional[Path]) -> Path:
    """The archive to benchmark: ``path``, else ssp/build/system.ssp, else one packed into a temporary folder."""
    if path is not None:
        path = Path(path)
        if not path.is_file():
            raise SystemExit(f"bench: {path}: no such .ssp file")
        return path
    if DEFAULT_SSP.is_file():
        return DEFAULT_SSP
    from cargo_cosim.ssp import pack_system

    fmus = {f"{name}.fmu": REPO / "models" / "build" / f"{name}.fmu" for name in FMU_NAMES}
    missing = [str(p) for p in fmus.values() if not p.is_file()]
    if missing:
        raise SystemExit(f"bench: no {DEFAULT_SSP} and FMUs missing ({', '.join(missing)}): run `cargo-cosim build`")
    folder = Path(tempfile.mkdtemp(prefix="cargo-cosim-bench-"))
    source = folder / "ssp"
    (source / "resources").mkdir(parents=True)
    shutil.copy2(REPO / "ssp" / "SystemStructure.ssd", source / "SystemStructure.ssd")
    for ssv in (REPO / "ssp" / "resources").glob("*.ssv"):
        shutil.copy2(ssv, source / "resources" / ssv.name)
    out = pack_system(source, fmus, folder / "system.ssp")
    print(f"bench: {DEFAULT_SSP} missing; packed {out}", file=sys.stderr)
    return out


def load(case: Case):
    """The case's FlatSystem (class-E parameter set applied)."""
    from cargo_cosim.ssp import load_system

    return load_system(Path(case.ssp_path), parameter_set=case.parameter_set)


def real_outputs(system) -> Tuple[str, ...]:
    """Every Real output of every component as ``component.variable`` (what the peers record)."""
    from fmpy import read_model_description

    from cargo_cosim.master.fmu_cache import unpacked_fmu

    names: List[str] = []
    for comp in system.components:
        md = read_model_description(str(unpacked_fmu(Path(comp.fmu_path))))
        names += [f"{comp.name}.{v.name}" for v in md.modelVariables if v.causality == "output" and v.type == "Real"]
    return tuple(names)


def start_values(system) -> Dict[str, object]:
    """The resolved start values of every component, hierarchical (``road.profile``), for hosts that take them."""
    return {f"{c.name}.{k}": v for c in system.components for k, v in c.start_values.items()}


def median(values: List[float]) -> float:
    s = sorted(values)
    n = len(s)
    return s[n // 2] if n % 2 else 0.5 * (s[n // 2 - 1] + s[n // 2])
