"""Issue 13: the FMI 3.0 native FMUs (``<Model>C3.fmu``) in ecos, a third-party FMI 3.0 host
(``cargo_cosim.verification.ecos_fmi3``, ``verification.hosts.ecos_alone``): alone against the FMI 2.0 C FMUs in
ecos and against FMPy, and the FMI 3.0 system (as the SSP 1.0 document ecos reads) against run_ssp on
``system-ssp2.ssp``. The ecos tests skip, with the reason, where ecos cannot run here (Debian's libtbb12 missing)."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

from cargo_cosim.cargo.system import FMI3_SOURCES
from cargo_cosim.verification.common import signal_range
from cargo_cosim.verification.ecos_fmi3 import FMI3_FOLDER, ecos_alone_rows, ecos_system_rows, fmi3_ssp1_text
from cargo_cosim.verification.hosts.ecos_alone import AloneJob, run_ecos_alone
from cargo_cosim.verification.native import PYTHON_SOURCES
from cargo_cosim.verification.native_alone import CASES, H_S, RANGE_TOL, Unpacked, run
from cargo_cosim.verification.rows import format_rows

REPO = Path(__file__).resolve().parents[2]


def _case(name: str):
    return next(c for c in CASES if c[0] == name)


def test_fmi3_ssp1_text_changes_only_the_three_sources():
    base = (REPO / "ssp" / "SystemStructure.ssd").read_text(encoding="utf-8")
    text = fmi3_ssp1_text(base)
    assert 'version="1.0"' in text.splitlines()[1]  # an SSP 1.0 document, which ecos reads
    changed = [(a, b) for a, b in zip(base.splitlines(), text.splitlines()) if a != b]
    assert len(base.splitlines()) == len(text.splitlines()) and len(changed) == 3
    for component, source in FMI3_SOURCES.items():
        assert f'<ssd:Component name="{component}" source="{source}">' in text
        assert PYTHON_SOURCES[component] not in text


def test_alone_job_refuses_inputs_of_the_wrong_shape(tmp_path):
    with pytest.raises(ValueError, match=r"inputs must be \(n_steps \+ 1\) x 2 values, got shape \(3, 1\)"):
        AloneJob(fmu=tmp_path / "x.fmu", parameters={}, input_names=("a", "b"), inputs=np.zeros((3, 1)),
                 outputs=("y",), step_size_s=1e-3)


@pytest.mark.thirdparty
@pytest.mark.slow
def test_ecos_alone_names_a_missing_variable(built_native_fmus, ecos_executable):
    job = AloneJob(fmu=built_native_fmus["RoadProfileC3"], parameters={}, input_names=(), inputs=np.zeros((3, 0)),
                   outputs=("no_such_output",), step_size_s=1e-3)
    (result,) = run_ecos_alone([job])
    assert result.error is not None and "has no variable 'no_such_output'" in result.error
    assert result.outputs.size == 0


@pytest.mark.thirdparty
@pytest.mark.slow
def test_fmi3_fmus_alone_in_ecos(built_native_fmus, ecos_executable):
    """Int32 parameters (profile, seed, stiffness_model, ...), Boolean outputs that switch (slack, overload,
    sliding), time-dependent outputs (the harmonic road, the lane change): each C3 FMU in ecos equals the C FMU in
    ecos and the C3 FMU in FMPy within 1e-12 of every output's range."""
    names = ("road-harmonic-class-E", "cargo-ropes-slack", "cargo6dof-braking-sliding", "manoeuvre-lane-change")
    rows, details = ecos_alone_rows(built_native_fmus, cases=[_case(n) for n in names])
    failed = [r for r in rows if not r.passed]
    assert not failed, format_rows(failed)
    by_tool = {}
    for r in rows:
        by_tool.setdefault(r.tool, {})[r.quantity] = r
    fmpy = by_tool["CargoSecuringC3 in ecos vs FMPy"]
    # the Booleans were compared and did switch in the run (range 1), so a dropped fmi3GetBoolean would show
    assert fmpy["cargo-ropes-slack: slack"].reference == 1.0 and fmpy["cargo-ropes-slack: overload"].reference == 1.0
    assert by_tool["CargoSecuring6DOFC3 in ecos vs FMPy"]["cargo6dof-braking-sliding: sliding"].reference == 1.0
    assert len(by_tool["CargoSecuringC3 (FMI 3.0) vs CargoSecuringC (FMI 2.0), ecos"]) == len(_case(names[1])[4])
    read_back = [r for r in rows if "parameters read back" in r.quantity]
    assert len(read_back) == 3 and "stiffness_model = 1 -> 1.0 / 1.0" in read_back[1].note
    assert "ecos accumulates its time" in details[0]


@pytest.mark.thirdparty
@pytest.mark.slow
def test_ecos_steps_from_accumulated_time(built_native_fmus, ecos_executable):
    """Why FMPy is driven from ecos' communication points: ecos' t_k is the running sum of h, and the harmonic
    road (500 harmonics up to high wavenumbers) tells it from k h by more than 1e-12 of its range; from ecos'
    points the two hosts agree exactly (same binary, same calls)."""
    case = _case("road-harmonic-class-E")
    _, _, parameters, inputs, outputs, n = case
    job = AloneJob(fmu=built_native_fmus["RoadProfileC3"], parameters=parameters, input_names=(),
                   inputs=np.zeros((n + 1, 0)), outputs=outputs, step_size_s=H_S)
    (got,) = run_ecos_alone([job])
    assert got.error is None and got.read_back == {"profile": 1.0}
    running_sum = np.concatenate(([0.0], np.cumsum(np.full(n, H_S))))
    assert np.array_equal(got.time_s, running_sum)  # np.cumsum adds left to right in double, as t += h does
    assert np.max(np.abs(got.time_s - H_S * np.arange(n + 1))) > 0.0
    unpacked = Unpacked(built_native_fmus["RoadProfileC3"])
    try:
        on_grid = run(unpacked, parameters, inputs, outputs, H_S, n)
        on_ecos_points = run(unpacked, parameters, inputs, outputs, H_S, n, communication_points_s=got.time_s.tolist())
    finally:
        unpacked.close()
    z = outputs.index("z")
    assert np.array_equal(got.outputs, on_ecos_points)
    assert np.max(np.abs(got.outputs[:, z] - on_grid[:, z])) > RANGE_TOL * signal_range(on_grid[:, z])


@pytest.mark.thirdparty
@pytest.mark.slow
def test_fmi3_system_in_ecos(system_ssp, built_fmus, built_native_fmus, ecos_executable, tmp_path):
    """The FMI 3.0 system in ecos (libecosc and CLI) vs run_ssp Jacobi on system-ssp2.ssp, and vs the FMI 2.0
    system in ecos (exactly equal); ecos refuses system-ssp2.ssp itself, and the details say with what."""
    from cargo_cosim.cargo.system import SSP2_DIR, pack_ssp2_system
    from cargo_cosim.verification.ssp2 import ssp2_archive

    archive = Path(shutil.copy(system_ssp, tmp_path / "system.ssp"))
    rows, _ = ecos_system_rows(archive, tmp_path / "work", stop_time_s=0.1)
    assert [r.passed for r in rows] == [False]  # no system-ssp2.ssp beside it yet: one failing row
    fmus = {p.name: p for p in list(built_fmus.values()) + list(built_native_fmus.values())}
    pack_ssp2_system(REPO / "ssp" / SSP2_DIR, fmus, ssp2_archive(archive))
    rows, details = ecos_system_rows(archive, tmp_path / "work", stop_time_s=2.0)
    failed = [r for r in rows if not r.passed]
    assert not failed, format_rows(failed)
    tools = {}
    for r in rows:
        tools.setdefault(r.tool, []).append(r)
    assert sorted(tools) == ["ecos (libecosc), FMI 3.0 vs FMI 2.0 system", "ecos (libecosc), FMI 3.0 vs ours Jacobi",
                             "ecos (native CLI), FMI 3.0 vs ours Jacobi"]
    assert all(len(v) == 25 for v in tools.values())  # every Float64 output of road, vehicle and cargo
    assert all(r.value == 0.0 for r in tools["ecos (libecosc), FMI 3.0 vs FMI 2.0 system"])
    assert all(r.reference > 0.0 for r in tools["ecos (libecosc), FMI 3.0 vs ours Jacobi"])
    written = (tmp_path / "work" / FMI3_FOLDER / "SystemStructure.ssd").read_text(encoding="utf-8")
    assert all(source in written for source in FMI3_SOURCES.values())
    assert any("Unsupported SSP version: '2.0'" in d for d in details), details


@pytest.mark.thirdparty
@pytest.mark.slow
def test_fmi3_fmu_runs_in_native_ecos_without_python(built_native_fmus, ecos_executable, tmp_path):
    """The native ecos executable with LD_PRELOAD, PYTHONPATH and PYTHONHOME removed runs an FMI 3.0 FMU, whose
    binaries/x86_64-linux library links no libpython."""
    from cargo_cosim.verification.native import no_python_rows

    rows = no_python_rows({"CargoSecuringC3": built_native_fmus["CargoSecuringC3"]}, tmp_path)
    assert [(r.tool, r.passed) for r in rows] == [("ecos (native CLI), no Python", True), ("ldd", True)], \
        format_rows(rows)
    assert rows[1].quantity == "CargoSecuringC3: binaries/x86_64-linux needs no libpython"
    assert "libm" in rows[1].note or "libc" in rows[1].note  # ldd listed what it does link
