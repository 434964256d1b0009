"""Check: the SSP 2.0 system (``system-ssp2.ssp`` beside ``system.ssp``: the same system as an SSP 2.0 document on
the FMI 3.0 native FMUs, with the variants of ``system.ssp`` under their names and ``mixed`` with the pythonfmu
FMI 2.0 vehicle) against the SSP 1.0 system in run_ssp, same algorithm, same stepping loop, every recorded output
within 1e-12 of its range (issue 13). Each variant is compared with ``system.ssp``'s variant of the same name
(``mixed`` with its default system).
"""

from __future__ import annotations

from pathlib import Path
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from ..cargo.variants_6dof import NATIVE_PREFIX, VARIANTS
from ..master import Algorithm, LoopBackend, SimulationResult, SimulationSettings, simulate
from .common import load, signal_range
from .rows import CheckRow, range_row, status_row

CHECK = "SSP 2.0 / FMI 3.0"
RANGE_TOL = 1e-12
# (variant of system-ssp2.ssp, variant of system.ssp it must equal). The 6-DOF variants of system.ssp run the
# pythonfmu 6-DOF cargo, which agrees with the C one to the tolerance of verify's native section (its contact and
# friction arithmetic in another order), not to 1e-12; system-ssp2.ssp's 6-DOF variants run the C cores (FMI 3.0,
# and FMI 2.0 for native-*), so both are held to system.ssp's native-* variant of the same C cores.
PAIRS: Tuple[Tuple[Optional[str], Optional[str]], ...] = (
    (None, None), ("mixed", None), ("literal-eq13", "literal-eq13"), ("c-vehicle", "c-vehicle"),
    ("native", "native"),
    *((v, f"{NATIVE_PREFIX}{name}") for name in VARIANTS for v in (name, f"{NATIVE_PREFIX}{name}")))
LOOPS = (LoopBackend.PYTHON, LoopBackend.NATIVE)


def ssp2_archive(archive: Path) -> Path:
    """``system-ssp2.ssp`` beside ``system.ssp`` (as ``cargo-cosim build`` packs them)."""
    archive = Path(archive)
    return archive.with_name(archive.stem + "-ssp2" + archive.suffix)


def ssp2_check(archive: Path, *, stop_time_s: float = 5.0, parameter_set: Optional[str] = None,
               algorithms: Sequence[Algorithm] = (Algorithm.GAUSS_SEIDEL, Algorithm.JACOBI),
               loops: Sequence[LoopBackend] = LOOPS,
               pairs: Sequence[Tuple[Optional[str], Optional[str]]] = PAIRS) -> List[CheckRow]:
    """Rows per algorithm, loop, pair and recorded output: max|SSP 2.0 - SSP 1.0| / range."""
    ssp2 = ssp2_archive(archive)
    if not ssp2.is_file():
        return [status_row(CHECK, "run_ssp", f"{ssp2.name} beside {Path(archive).name}", False,
                           "run `cargo-cosim build`")]
    rows: List[CheckRow] = []
    for algorithm in algorithms:
        for loop in loops:
            settings = SimulationSettings(stop_time_s=stop_time_s, algorithm=algorithm, loop=loop)
            references: Dict[Optional[str], SimulationResult] = {}
            for variant2, variant1 in pairs:
                if variant1 not in references:
                    references[variant1] = simulate(load(archive, variant=variant1, parameter_set=parameter_set),
                                                    settings)
                ref = references[variant1]
                got = simulate(load(ssp2, variant=variant2, parameter_set=parameter_set), settings)
                tool = (f"run_ssp {algorithm.value} --loop {loop.value} {ssp2.name}"
                        + (f" --variant {variant2}" if variant2 else ""))
                # A run that fails (e.g. Jacobi's coupling of the stiff 6-DOF cargo diverging at h = 1 ms) must fail
                # the same way in both systems; the rows kept up to the failure are then compared like any others.
                same_failure = ref.error is not None and ref.error == got.error
                if ((ref.error or got.error) and not same_failure) or ref.names != got.names \
                        or not np.array_equal(ref.time_s, got.time_s):
                    rows.append(status_row(CHECK, tool, "ran, same recorded outputs and times", False,
                                           got.error or ref.error or f"{len(ref.names)} vs {len(got.names)} outputs"))
                    continue
                stopped = f"; both stopped: {ref.error}" if same_failure else ""
                for name in ref.names:
                    a = np.asarray(ref.column(name), dtype=float)  # Booleans come as bool columns
                    b = np.asarray(got.column(name), dtype=float)
                    rows.append(range_row(CHECK, tool, name, float(np.max(np.abs(b - a))), signal_range(a),
                                          RANGE_TOL, "", f"vs {Path(archive).name}"
                                          + (f" --variant {variant1}" if variant1 else "") + f", {stop_time_s:g} s"
                                          + stopped))
    return rows


__all__ = ["CHECK", "LOOPS", "PAIRS", "ssp2_archive", "ssp2_check"]
