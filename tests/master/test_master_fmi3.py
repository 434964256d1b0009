"""FMI 3.0 components in run_ssp (issue 13): the cargo system on the native FMI 3.0 FMUs, and mixed with FMI 2.0
FMUs, as SSP 1.0 documents and as the SSP 2.0 archive that `cargo-cosim build` packs (ssp/ssp2 ->
system-ssp2.ssp, default and ``mixed`` variant), gives the numbers of the FMI 2.0 system, both algorithms, both
stepping loops.

References: the native FMUs of one model share one C core between their FMI 2.0 and FMI 3.0 wrappers
(models/<Model>, cargo_cosim.fmi.native), so the FMI 3.0 system must equal the FMI 2.0 native system bit for bit;
against the pythonfmu FMUs (numpy physics, another order of operations) the bound is 1e-12 of each output's range,
as issue 13's check states.
"""

from __future__ import annotations

import shutil
import zipfile
from pathlib import Path
from typing import Dict

import numpy as np
import pytest

from cargo_cosim.cargo.system import generated_files_ssp2, pack_ssp2_system, system_structure, write_system_files
from cargo_cosim.master import Algorithm, SimulationSettings, simulate
from cargo_cosim.master.fmu3 import Fmu3Component
from cargo_cosim.master.settings import LoopBackend
from cargo_cosim.ssp import load_system
from cargo_cosim.ssp.writer import ssd_to_xml

STOP_S = 2.0  # 2000 steps of 1 ms: every coupling has acted many times, short enough for the suite
VARIANTS = {  # variant -> (road, vehicle, cargo) FMU files
    "python": ("RoadProfile", "VehicleSuspension", "CargoSecuring"),
    "native2": ("RoadProfileC", "VehicleSuspensionC", "CargoSecuringC"),
    "native3": ("RoadProfileC3", "VehicleSuspensionC3", "CargoSecuringC3"),
    "mixed-python": ("RoadProfileC3", "VehicleSuspension", "CargoSecuringC3"),  # FMI 3.0 <-> pythonfmu FMI 2.0
    "mixed-native": ("RoadProfileC3", "VehicleSuspensionC", "CargoSecuringC3"),  # FMI 3.0 <-> native FMI 2.0
}
# the SSP 2.0 documents of ssp/ssp2 packed as `cargo-cosim build` packs ssp/build/system-ssp2.ssp: variant -> the
# variant of that archive (None: its SystemStructure.ssd, on the FMI 3.0 native FMUs)
SSP2 = {"ssp2": None, "ssp2-mixed": "mixed"}


@pytest.fixture(scope="module")
def system_dir(built_fmus, built_native_fmus, tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("fmi3_system")
    write_system_files(folder)
    for path in list(built_fmus.values()) + list(built_native_fmus.values()):
        shutil.copy(path, folder / "resources" / path.name)
    for variant, (road, vehicle, cargo) in VARIANTS.items():
        ssd = system_structure(road_source=f"resources/{road}.fmu", vehicle_source=f"resources/{vehicle}.fmu",
                               cargo_source=f"resources/{cargo}.fmu")
        (folder / f"{variant}.ssd").write_bytes(ssd_to_xml(ssd))
    ssp2 = folder / "ssp2-source"
    for rel, data in generated_files_ssp2().items():
        (ssp2 / rel).parent.mkdir(parents=True, exist_ok=True)
        (ssp2 / rel).write_bytes(data)
    packed = pack_ssp2_system(ssp2, {p.name: p for p in list(built_fmus.values()) + list(built_native_fmus.values())},
                              folder / "system-ssp2.ssp")
    with zipfile.ZipFile(packed) as zf:  # only the FMUs its documents use
        assert sorted(n for n in zf.namelist() if n.endswith(".fmu")) == [  # (its 6-DOF variants are not here)
            "resources/CargoSecuringC.fmu", "resources/CargoSecuringC3.fmu", "resources/RoadProfileC.fmu",
            "resources/RoadProfileC3.fmu", "resources/VehicleSuspension.fmu", "resources/VehicleSuspensionC.fmu",
            "resources/VehicleSuspensionC3.fmu"]
    return folder


def _load(system_dir: Path, variant: str):
    if variant in SSP2:
        return load_system(system_dir / "system-ssp2.ssp", variant=SSP2[variant])
    return load_system(system_dir, variant=variant)


def _simulate(system, settings, **kwargs):
    """simulate(), and the backend that ran its stepping loop (``on_loop``)."""
    loops = []
    result = simulate(system, settings, on_loop=loops.append, **kwargs)
    return result, loops[0].backend


@pytest.fixture(scope="module")
def results(system_dir) -> Dict[tuple, object]:
    out = {}
    for algorithm in (Algorithm.JACOBI, Algorithm.GAUSS_SEIDEL):
        for loop in (LoopBackend.NATIVE, LoopBackend.PYTHON):
            settings = SimulationSettings(algorithm=algorithm, stop_time_s=STOP_S, loop=loop)
            for variant in list(VARIANTS) + list(SSP2):
                result, backend = _simulate(_load(system_dir, variant), settings)
                assert result.error is None, (variant, algorithm, loop, result.error)
                assert backend is loop, (variant, backend, result.loop_note)
                out[variant, algorithm, loop] = result
    return out


def _worst_of_range(a, b) -> float:
    """max |a - b| over each recorded column, relative to that column's range in ``a`` (absolute if constant)."""
    assert a.names == b.names and a.values.shape == b.values.shape
    np.testing.assert_array_equal(a.time_s, b.time_s)
    worst = 0.0
    for name in a.names:
        x, y = np.asarray(a.column(name), float), np.asarray(b.column(name), float)
        span = float(np.ptp(x))
        worst = max(worst, float(np.max(np.abs(x - y))) / (span if span > 0 else 1.0))
    return worst


ALGORITHMS = pytest.mark.parametrize("algorithm", [Algorithm.JACOBI, Algorithm.GAUSS_SEIDEL], ids=["jacobi", "gs"])
LOOPS = pytest.mark.parametrize("loop", [LoopBackend.NATIVE, LoopBackend.PYTHON], ids=["native", "python"])


@ALGORITHMS
@LOOPS
@pytest.mark.parametrize("variant", ["native3", "mixed-native", "ssp2"])
def test_fmi3_system_equals_the_fmi2_native_system_bit_for_bit(results, algorithm, loop, variant) -> None:
    fmi2, fmi3 = results["native2", algorithm, loop], results[variant, algorithm, loop]
    assert fmi3.names == fmi2.names
    np.testing.assert_array_equal(fmi3.values, fmi2.values)
    assert fmi3.n_steps_done == fmi2.n_steps_done == round(STOP_S / 1e-3)


@ALGORITHMS
@LOOPS
@pytest.mark.parametrize("variant", ["native3", "mixed-python", "ssp2", "ssp2-mixed"])
def test_fmi3_system_equals_the_pythonfmu_system_within_1e_12_of_range(results, algorithm, loop, variant) -> None:
    worst = _worst_of_range(results["python", algorithm, loop], results[variant, algorithm, loop])
    assert worst <= 1e-12, worst


@ALGORITHMS
def test_both_loops_give_identical_fmi3_results(results, algorithm) -> None:
    for variant in ("native3", "mixed-python", "ssp2", "ssp2-mixed"):
        np.testing.assert_array_equal(results[variant, algorithm, LoopBackend.NATIVE].values,
                                      results[variant, algorithm, LoopBackend.PYTHON].values)


def test_fmi3_booleans_and_types_reach_the_master(built_native_fmus) -> None:
    """CargoSecuringC3's slack/overload are fmi3Boolean (one byte) and arrive as the master's 0/1 Booleans;
    Float64 variables are the master's Real."""
    comp = Fmu3Component("cargo", built_native_fmus["CargoSecuringC3"])
    assert comp.variables["slack"].type.value == "Boolean"
    assert comp.variables["z_cargo"].type.value == "Real"
    assert comp.unsupported == {}
