"""Check 4: libcosim, ecos (library and native CLI) and FMPy's simulate_ssp on our system.ssp vs our Jacobi run."""

from __future__ import annotations

import shutil

import numpy as np
import pytest

from cargo_cosim.verification.hosts import HostRequest, HostUnavailable, run_isolated
from cargo_cosim.verification.hosts.ecos_host import parse_ecos_csv
from cargo_cosim.verification.rows import format_rows
from cargo_cosim.verification.third_party import HOSTS, compare_run, third_party_check

pytestmark = pytest.mark.thirdparty


def stale_feedthrough(system, ours):
    """Our Jacobi rows' feedthrough outputs as a master records them *before* the inputs of t_k are set.

    Our master records a direct-feedthrough output after the inputs of the same output point are set (DESIGN.md
    "Master semantics": values as at that time); libcosim and FMPy read it right after doStep, with the inputs
    of t_(k-1) still set. Rebuilt from our recorded states with the physics the FMUs bundle: the cargo outputs
    at (z_cargo, v_cargo)(t_k) with (z_platform, v_platform)(t_(k-1)); the platform acceleration
    ``a(t_k) - D_a (u(t_k) - u(t_(k-1)))`` (output equation y = C x + D u of the quarter vehicle) with
    u = [z_road, dz_road, F_cargo] as transferred, F_cargo(t_k) being the stale cargo force of t_k (the coupling
    reads it before the cargo's inputs of t_k are set). Row 0 is as recorded (after initialization all agree).
    """
    from cargo_cosim.physics.cargo_vertical import CargoVertical
    from cargo_cosim.physics.suspension import QuarterVehicle
    from cargo_cosim.verification.common import cargo_setup, vehicle_params
    from cargo_cosim.verification.feedthrough import A_PLATFORM_ROW

    cargo = CargoVertical(cargo_setup(system).params)
    zc, vc = ours.column("cargo.z_cargo"), ours.column("cargo.v_cargo")
    zp, vp = ours.column("vehicle.z_platform"), ours.column("vehicle.v_platform")
    out = {name: ours.column(name).copy() for name in ours.names if name.startswith("cargo.")}
    for k in range(1, zc.size):
        o = cargo.outputs(np.array([zc[k], vc[k]]), zp[k - 1], vp[k - 1])
        out["cargo.F_platform"][k] = o.force_on_platform_N
        out["cargo.tension_max"][k] = o.max_tension_N
        out["cargo.utilization"][k] = o.max_tension_ratio
        for i in range(6):
            out[f"cargo.tension_{i + 1}"][k] = o.tensions_N[i]
            out[f"cargo.length_{i + 1}"][k] = o.lengths_m[i]
    _, _, _, d = QuarterVehicle(vehicle_params(system)).state_space()
    u = np.column_stack([ours.column("road.z"), ours.column("road.dz"), out["cargo.F_platform"]])
    a = ours.column("vehicle.a_platform").copy()
    a[1:] -= (u[1:] - u[:-1]) @ d[A_PLATFORM_ROW]
    out["vehicle.a_platform"] = a
    return out


@pytest.mark.parametrize("host", HOSTS)
def test_host_series_equal_our_jacobi_series(system_ssp, host):
    from cargo_cosim.verification.common import load
    from cargo_cosim.verification.feedthrough import feedthrough_outputs
    from cargo_cosim.verification.hosts import CSV_RESOLUTION

    outcome = third_party_check(system_ssp, stop_time_s=2.0, hosts=(host,))
    if host in outcome.unavailable:
        pytest.skip(outcome.unavailable[host])
    print(format_rows(outcome.rows))
    print(outcome.runs[host].invocation)
    assert len(outcome.rows) >= 20  # every Real output of road, vehicle and cargo
    # third_party_check's rows of feedthrough outputs assume our rows are stale (it compares libcosim/FMPy with
    # our raw rows, ecos with after-input values it rebuilds); since the master records feedthrough outputs
    # after the inputs of t_k (see stale_feedthrough), those rows are checked here against the right reference,
    # at the same 1e-9 of the range: ecos (records after the transfer) with our raw rows, libcosim and FMPy
    # (record before it) with our rows made stale. All other rows stay as third_party_check made them.
    system = load(system_ssp)
    feedthrough = sorted(feedthrough_outputs(system) & set(outcome.ours.names))
    assert {"cargo.F_platform", "vehicle.a_platform"} <= set(feedthrough)
    failed = [r for r in outcome.rows if not r.passed and r.quantity not in feedthrough]
    assert not failed, format_rows(failed)
    run = outcome.runs[host]
    if host.startswith("ecos"):
        rows = compare_run(run, outcome.ours, feedthrough,
                           abs_allowance=0.5 * CSV_RESOLUTION if host == "ecos-cli" else 0.0,
                           note="feedthrough output vs our raw (after-input) row")
    else:
        rows = compare_run(run, outcome.ours, feedthrough, replaced=stale_feedthrough(system, outcome.ours),
                           note="feedthrough output vs our row made stale (inputs of t_(k-1))")
    print(format_rows(rows))
    assert len(rows) == len(feedthrough) and all(r.passed for r in rows), format_rows([r for r in rows if not r.passed])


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
