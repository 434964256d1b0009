"""`cargo-cosim envelope` end to end on dask.distributed (issue 8): local clusters of 1 and 2 worker processes,
resume, a failing case, and a scheduler + worker started as separate processes on loopback."""

import csv
import os
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

from cargo_cosim.cli import main

pytestmark = pytest.mark.slow

# 2 speeds x 2 classes x 1 seed, 1.5 s simulated each: long enough for the road to excite the rope tensions
# (the filtered white noise starts at z = 0), short enough for CI.
SWEEP = ["--speeds", "40,80", "--classes", "C,E", "--seeds", "1", "--stop-time", "1.5",
         "--parameter-set", "ropes-class-E-60kmh", "--quiet"]
METRIC_COLUMNS = ("max_utilization", "slack_time_s", "overload_events", "max_cargo_platform_displacement_m",
                  "max_platform_acceleration_m_per_s2")


def _read(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def _metrics(rows):
    return {r["case_id"]: tuple(r[k] for k in ("status",) + METRIC_COLUMNS) for r in rows}


@pytest.fixture(scope="module")
def sweep_two_workers(system_ssp, tmp_path_factory):
    out = tmp_path_factory.mktemp("envelope2")
    code = main(["envelope", str(system_ssp), *SWEEP, "--workers", "2", "--out", str(out)])
    return code, out


def test_files_and_physics(sweep_two_workers):
    code, out = sweep_two_workers
    assert code == 0
    assert {p.name for p in out.iterdir()} >= {"cases.csv", "envelope.csv", "envelope.png", "sweep.json"}
    cases = _read(out / "cases.csv")
    assert [r["case_id"] for r in cases] == ["v40_C_s1", "v40_E_s1", "v80_C_s1", "v80_E_s1"]
    assert all(r["status"] == "ok" for r in cases), cases
    env = {(float(r["speed_kmh"]), r["road_class"]): r for r in _read(out / "envelope.csv")}
    assert len(env) == 4
    for speed in (40.0, 80.0):
        # ISO 8608: class E has 16 times the PSD of class C (4 per class), so at the same speed the rope
        # utilization must grow with roughness.
        assert float(env[(speed, "E")]["utilization_p95"]) > float(env[(speed, "C")]["utilization_p95"])


def test_one_worker_gives_identical_numbers(sweep_two_workers, system_ssp, tmp_path):
    _, out2 = sweep_two_workers
    assert main(["envelope", str(system_ssp), *SWEEP, "--workers", "1", "--out", str(tmp_path)]) == 0
    assert _metrics(_read(tmp_path / "cases.csv")) == _metrics(_read(out2 / "cases.csv"))
    assert (tmp_path / "envelope.csv").read_text() == (out2 / "envelope.csv").read_text()


def test_resume_skips_done_cases(sweep_two_workers, system_ssp, tmp_path):
    _, out2 = sweep_two_workers
    for name in ("cases.csv", "sweep.json"):
        (tmp_path / name).write_bytes((out2 / name).read_bytes())
    # Drop one case, as if the sweep had been interrupted before it finished.
    rows = _read(tmp_path / "cases.csv")
    with open(tmp_path / "cases.csv", "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows[:-1])
    before = {r["case_id"]: r["wall_time_s"] for r in rows[:-1]}
    assert main(["envelope", str(system_ssp), *SWEEP, "--workers", "1", "--out", str(tmp_path)]) == 0
    after = _read(tmp_path / "cases.csv")
    assert [r["case_id"] for r in after] == [r["case_id"] for r in rows]
    # the three done cases were kept as they were (their wall times are unchanged), the missing one was run
    assert {r["case_id"]: r["wall_time_s"] for r in after[:-1]} == before
    assert _metrics(after) == _metrics(rows)


def test_other_options_in_same_folder_are_refused(sweep_two_workers, system_ssp, capsys):
    _, out2 = sweep_two_workers
    code = main(["envelope", str(system_ssp), *SWEEP[:-1], "--stop-time", "2", "--quiet", "--out", str(out2)])
    assert code == 2
    assert "other options" in capsys.readouterr().err


def test_failing_case_is_recorded_and_retried_on_resume(system_ssp, tmp_path):
    from cargo_cosim.sweep.cases import make_cases
    from cargo_cosim.sweep.engine import run_sweep
    from cargo_cosim.sweep.worker import SweepSettings

    # a securing stiffness that makes the run diverge within 0.2 s: the case fails at run time
    code = main(["envelope", str(system_ssp), "--speeds", "60", "--classes", "E", "--seeds", "1", "--stop-time",
                 "0.2", "--set", "cargo.k_securing=1e10", "--workers", "1", "--quiet", "--out", str(tmp_path)])
    assert code == 1  # the sweep ran; a case failed
    (row,) = _read(tmp_path / "cases.csv")
    assert row["status"] == "failed" and "diverged" in row["error"]
    settings = SweepSettings(system_path=str(Path(system_ssp).resolve()), stop_time_s=0.2,
                             overrides=("cargo.k_securing=1e10",))
    cases = make_cases([60.0], ["E"], 1)
    ran: list = []
    rows = run_sweep(settings, cases, tmp_path, workers=1, progress=False, on_row=ran.append)
    assert len(ran) == 1 and len(rows) == 1 and rows[0]["status"] == "failed"  # retried by default, one row
    ran.clear()
    rows = run_sweep(settings, cases, tmp_path, workers=1, progress=False, on_row=ran.append, retry_failed=False)
    assert ran == [] and len(rows) == 1  # --keep-failed


def test_a_bad_value_is_refused_before_the_first_case(system_ssp, tmp_path, capsys):
    code = main(["envelope", str(system_ssp), "--speeds", "60", "--classes", "E", "--seeds", "1", "--stop-time",
                 "0.2", "--set", "cargo.m_cargo=-5", "--workers", "1", "--quiet", "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and "m_cargo" in err[0] and "-5" in err[0]
    assert not (tmp_path / "o" / "cases.csv").exists()


def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _wait_for_port(port, proc, timeout_s=60.0):
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        assert proc.poll() is None, "dask scheduler exited"
        with socket.socket() as s:
            if s.connect_ex(("127.0.0.1", port)) == 0:
                return
        time.sleep(0.2)
    raise AssertionError(f"dask scheduler did not listen on port {port} within {timeout_s} s")


def test_external_scheduler(system_ssp, tmp_path):
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    dask = [sys.executable, "-m", "dask"]  # the `dask` CLI of this interpreter, whether or not it is on PATH
    env = dict(os.environ)
    procs = [subprocess.Popen(dask + ["scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env)]
    try:
        _wait_for_port(port, procs[0])
        procs.append(subprocess.Popen(dask + ["worker", address, "--nworkers", "1", "--nthreads", "1",
                                              "--no-dashboard"],
                                      stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env))
        code = main(["envelope", str(system_ssp), "--speeds", "60", "--classes", "C,E", "--seeds", "1",
                     "--stop-time", "0.5", "--parameter-set", "ropes-class-E-60kmh", "--scheduler", address,
                     "--quiet", "--out", str(tmp_path)])
        assert code == 0
        rows = _read(tmp_path / "cases.csv")
        assert [r["status"] for r in rows] == ["ok", "ok"]
    finally:
        for p in reversed(procs):
            p.terminate()
        for p in procs:
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                p.kill()
