"""Check 4: libcosim, ecos (library and native CLI) and FMPy's simulate_ssp on our system.ssp vs our Jacobi run."""

from __future__ import annotations

import shutil

import numpy as np
import pytest

from cargo_cosim.verification.common import load
from cargo_cosim.verification.feedthrough import STALE_REBUILD_NEEDS, feedthrough_outputs, stale_feedthrough
from cargo_cosim.verification.hosts import HostRequest, HostUnavailable, run_isolated
from cargo_cosim.verification.hosts.ecos_host import parse_ecos_csv
from cargo_cosim.verification.rows import format_rows
from cargo_cosim.verification.third_party import HOSTS, RECORDS_AFTER_INPUTS, compare_run, third_party_check

pytestmark = pytest.mark.thirdparty


@pytest.mark.parametrize("host", HOSTS)
def test_host_series_equal_our_jacobi_series(system_ssp, host):
    outcome = third_party_check(system_ssp, stop_time_s=2.0, hosts=(host,))
    if host in outcome.unavailable:
        pytest.skip(outcome.unavailable[host])
    print(format_rows(outcome.rows))
    print(outcome.runs[host].invocation)
    assert len(outcome.rows) >= 20  # every Real output of road, vehicle and cargo
    # issue 6: 1e-9 of the range (ecos CLI: + the 0.5e-6 rounding of its CSV text), feedthrough outputs included
    failed = [r for r in outcome.rows if not r.passed]
    assert not failed, format_rows(failed)
    # Feedthrough outputs: ecos is compared with our raw rows, libcosim and FMPy with our rows made stale
    # (verification.feedthrough); each such row says which in its note.
    system = load(system_ssp)
    rows = {r.quantity: r for r in outcome.rows}
    feedthrough = feedthrough_outputs(system) & set(rows)  # the compared (Real) ones; cargo.overload is Boolean
    assert {"cargo.F_platform", "cargo.tension_max", "vehicle.a_platform"} <= feedthrough
    marker = "raw row" if RECORDS_AFTER_INPUTS[host] else "rebuilt as stale"
    assert all(marker in rows[name].note for name in feedthrough), [rows[n].note for n in feedthrough]
    assert not any("feedthrough" in r.note for name, r in rows.items() if name not in feedthrough)


def test_stale_hosts_differ_from_our_raw_feedthrough_rows(system_ssp):
    # Why libcosim needs the stale rebuild: its feedthrough values are those of the inputs of t_(k-1), which
    # differ from our rows (inputs of t_k) by far more than the 1e-9 tolerance (~1e-3 of the range at 1 ms:
    # one step of platform motion in the rope elongation), while its states equal ours.
    outcome = third_party_check(system_ssp, stop_time_s=1.0, hosts=("libcosim",))
    if "libcosim" in outcome.unavailable:
        pytest.skip(outcome.unavailable["libcosim"])
    raw = {r.quantity: r for r in compare_run(outcome.runs["libcosim"], outcome.ours,
                                              ("cargo.F_platform", "vehicle.a_platform", "cargo.z_cargo"))}
    assert raw["cargo.F_platform"].error > 1e-5 and raw["vehicle.a_platform"].error > 1e-5
    assert raw["cargo.z_cargo"].passed


def test_stale_rebuild_refuses_what_it_cannot_rebuild(system_ssp):
    from cargo_cosim.errors import UserInputError
    from cargo_cosim.master import Algorithm
    from cargo_cosim.verification.common import run_ours

    system = load(system_ssp)
    gauss_seidel = run_ours(system, algorithm=Algorithm.GAUSS_SEIDEL, stop_time_s=0.01, record=STALE_REBUILD_NEEDS)
    with pytest.raises(UserInputError, match="Jacobi"):
        stale_feedthrough(system, gauss_seidel)
    partial = run_ours(system, algorithm=Algorithm.JACOBI, stop_time_s=0.01, record=("cargo.z_cargo",))
    with pytest.raises(UserInputError, match="road.z"):
        stale_feedthrough(system, partial)


def test_libcosim_runs_an_ssd_without_step_annotation(system_ssp, tmp_path):
    # libcosimc segfaults on such an SSD when no step size is given; the adapter always gives one.
    from cargo_cosim.ssp import unpack_ssp

    folder = tmp_path / "system"
    shutil.copytree(unpack_ssp(system_ssp), folder)
    ssd = folder / "SystemStructure.ssd"
    text = ssd.read_text(encoding="utf-8")
    start, end = text.index("<ssd:Annotations>", text.index("<ssd:DefaultExperiment")), text.index("</ssd:Annotations>")
    ssd.write_text(text[:start] + text[end + len("</ssd:Annotations>"):], encoding="utf-8")
    assert "FixedStepAlgorithm" not in ssd.read_text(encoding="utf-8")
    request = HostRequest(ssp_path=ssd, step_size_s=1e-3, stop_time_s=0.2, variables=("cargo.z_cargo",))
    try:
        run = run_isolated("libcosim", request)
    except HostUnavailable as exc:
        pytest.skip(str(exc))
    # and the last sample is there (time_series_real_samples drops it when read from step 0)
    assert len(run.time_s) == 201 and run.time_s[-1] == pytest.approx(0.2)


def test_ecos_csv_parser_uses_the_iterations_column(tmp_path):
    csv = tmp_path / "x.csv"
    csv.write_text("iterations, time, cargo::z_cargo[REAL], road::z[REAL]\n0, 0, 0.000000, 0.000001\n"
                   "1, 0.001, 0.000002, 0.000003\n2, 0.002, 0.000004, 0.000005\n")
    request = HostRequest(ssp_path=tmp_path / "s.ssp", step_size_s=1e-3, stop_time_s=2e-3,
                          variables=("cargo.z_cargo",))
    t, series = parse_ecos_csv(csv, request)
    assert np.array_equal(t, [0.0, 1e-3, 2e-3])
    assert np.allclose(series["road.z"], [1e-6, 3e-6, 5e-6])


def test_request_refuses_bad_input(tmp_path):
    from cargo_cosim.errors import UserInputError

    with pytest.raises(UserInputError, match="step_size_s"):
        HostRequest(ssp_path=tmp_path, step_size_s=0.0, stop_time_s=1.0, variables=("a.b",))
    with pytest.raises(UserInputError, match="component.variable"):
        HostRequest(ssp_path=tmp_path, step_size_s=1e-3, stop_time_s=1.0, variables=("nodot",))
    with pytest.raises(UserInputError, match="whole number"):
        _ = HostRequest(ssp_path=tmp_path, step_size_s=3e-3, stop_time_s=1.0, variables=("a.b",)).n_steps
