"""``run_ssp`` on the real system with streamed results: the CSV equals the in-memory result to the last digit,
MDF 4 output, divergence, and what SIGINT/SIGTERM and kill -9 leave behind (fast versions of issue 15's checks:
benchmarks/bench_streaming.py runs the 20-fold ones)."""

from __future__ import annotations

import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from cargo_cosim.cli import run_ssp_main
from cargo_cosim.master.csv_sink import whole_rows
from cargo_cosim.master.mdf4_writer import ID_FINALIZED, ID_UNFINALIZED
from cargo_cosim.master.result import SimulationResult

SRC = Path(__file__).resolve().parents[2] / "src"
RUN_SSP = "import sys; from cargo_cosim.cli import console_run_ssp; sys.argv[0] = 'run_ssp'; console_run_ssp()"


def read_csv(path: Path, partial: bool = False) -> tuple[list[str], np.ndarray]:
    """(header names, rows as float arrays); asserts that the file holds whole rows only (``partial``: the
    ``.partial`` of a killed run, read as its readers do: up to the last newline, master/csv_sink.py)."""
    data = path.read_bytes()
    text = (whole_rows(data) if partial else data).decode()
    assert text.endswith("\n"), "the last row is cut"
    lines = text.split("\n")[:-1]
    names = [n.strip('"') for n in lines[0].split(",")]
    rows = [line.split(",") for line in lines[1:]]
    assert all(len(r) == len(names) for r in rows), "a row with a missing field"
    return names, np.array([[float(x) for x in r] for r in rows]).reshape(len(rows), len(names))


def start(cargo_ssp: Path, *args: object) -> subprocess.Popen[str]:
    env = dict(os.environ, PYTHONPATH=str(SRC))
    return subprocess.Popen([sys.executable, "-c", RUN_SSP, str(cargo_ssp), *map(str, args)], env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def in_memory(cargo_ssp: Path, stop_time_s: float) -> SimulationResult:
    from cargo_cosim.master import SimulationSettings, simulate
    from cargo_cosim.ssp import load_system

    return simulate(load_system(cargo_ssp), SimulationSettings(stop_time_s=stop_time_s)).raise_if_failed()


def test_csv_equals_the_in_memory_result_to_the_last_digit(cargo_ssp: Path, tmp_path: Path,
        capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "r.csv"
    assert run_ssp_main([str(cargo_ssp), "--stop-time", "2.5", "--output", str(out), "--quiet"]) == 0
    names, rows = read_csv(out)
    ref = in_memory(cargo_ssp, 2.5)
    assert rows.shape[0] == ref.n_rows == 2501 and np.array_equal(rows[:, 0], ref.time_s)
    for j, name in enumerate(names[1:], start=1):
        assert np.array_equal(rows[:, j], ref.column(name)), name  # bit for bit, through the text
    assert out.read_text().splitlines()[1].endswith(",0,0")  # the Boolean slack/overload columns as integers
    assert not (tmp_path / "r.csv.partial").exists()


def test_mf4_output_has_the_rows_units_and_descriptions(cargo_ssp: Path, tmp_path: Path,
        capsys: pytest.CaptureFixture[str]) -> None:
    from asammdf import MDF

    out = tmp_path / "r.mf4"
    assert run_ssp_main([str(cargo_ssp), "--stop-time", "0.3", "--output", str(out), "--quiet"]) == 0
    ref = in_memory(cargo_ssp, 0.3)
    with MDF(out) as mdf:
        tension = mdf.get("cargo.tension_1")
        slack = mdf.get("cargo.slack")
        z = mdf.get("vehicle.z_platform")
    assert tension.unit == "N" and tension.comment == "Tension of rope 1."
    assert np.array_equal(tension.timestamps, ref.time_s)
    assert np.array_equal(tension.samples, ref.column("cargo.tension_1"))
    assert np.array_equal(z.samples, ref.column("vehicle.z_platform")) and z.unit == "m"
    assert slack.samples.dtype == np.uint8 and not slack.samples.any()
    assert "wrote" in capsys.readouterr().out


def test_a_diverging_run_exits_1_naming_the_first_diverging_variable(cargo_ssp: Path, tmp_path: Path,
        capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "r.csv"
    code = run_ssp_main([str(cargo_ssp), "--parameter-set", "ropes-class-E-60kmh", "--step-size", "0.05",
                         "--output", str(out), "--quiet"])
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert code == 1 and len(lines) == 1 and "Traceback" not in captured.err
    assert lines[0].startswith("run_ssp: simulation failed: diverged: vehicle.a_platform = ")
    assert f"kept in {out}" in lines[0] and "SECURE (" not in captured.out
    names, rows = read_csv(out)
    t_bad = float(lines[0].split(" at t = ")[1].split(" s ")[0])
    assert rows[-1, 0] == t_bad and abs(rows[-1, names.index("vehicle.a_platform")]) > 1e5  # the bad row is kept


def test_an_existing_target_is_replaced_only_at_the_end_and_only_with_force(cargo_ssp: Path, tmp_path: Path,
        capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "r.csv"
    out.write_text("keep me\n")
    (tmp_path / "r.csv.partial").write_text("rows of a killed run\n")
    assert run_ssp_main([str(cargo_ssp), "--stop-time", "0.01", "--output", str(out)]) == 2
    assert out.read_text() == "keep me\n"
    assert run_ssp_main([str(cargo_ssp), "--stop-time", "0.01", "--output", str(out), "--force", "--quiet"]) == 0
    assert out.read_text().startswith('"time"') and not (tmp_path / "r.csv.partial").exists()


@pytest.mark.parametrize("sig, moment_s", [(signal.SIGINT, None), (signal.SIGINT, 0.0), (signal.SIGTERM, 0.0)],
                         ids=["SIGINT at a random moment", "SIGINT while stepping", "SIGTERM while stepping"])
def test_an_interrupt_exits_130_or_143_keeping_whole_rows(cargo_ssp: Path, tmp_path: Path, sig: signal.Signals,
                                                          moment_s: float | None) -> None:
    out = tmp_path / "r.csv"
    proc = start(cargo_ssp, "--stop-time", "300", "--output", out, "--quiet")
    if moment_s is None:
        time.sleep(random.Random(15).uniform(0.1, 1.5))  # maybe still importing or instantiating
    else:
        _wait_for_rows(tmp_path / "r.csv.partial", proc)
    proc.send_signal(sig)
    stdout, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 128 + sig, stderr
    assert "Traceback" not in stderr and "[fatal]" not in stderr and "[error]" not in stderr
    lines = stderr.strip().splitlines()
    assert len(lines) == 1 and "interrupted" in lines[0]
    if out.exists():
        _, rows = read_csv(out)
        assert not len(rows) or f"rows up to t = {rows[-1, 0]:g} s kept in {out}" in lines[0]
        assert "verdict: SECURE" not in stdout
    assert not (tmp_path / "r.csv.partial").exists()


def _wait_for_rows(partial: Path, proc: subprocess.Popen[str], min_bytes: int = 200_000) -> None:
    deadline = time.monotonic() + 60
    while not (partial.exists() and partial.stat().st_size >= min_bytes):
        assert proc.poll() is None and time.monotonic() < deadline, "no rows written"
        time.sleep(0.02)


def test_kill_9_leaves_whole_rows_equal_to_an_uninterrupted_run_and_the_target_intact(cargo_ssp: Path,
                                                                                      tmp_path: Path) -> None:
    out = tmp_path / "r.csv"
    out.write_text("keep me\n")
    proc = start(cargo_ssp, "--stop-time", "300", "--output", out, "--force", "--quiet")
    _wait_for_rows(tmp_path / "r.csv.partial", proc)
    time.sleep(random.Random(9).uniform(0.0, 0.3))
    proc.kill()
    proc.communicate(timeout=60)
    assert out.read_text() == "keep me\n"  # the target is never lost
    names, rows = read_csv(tmp_path / "r.csv.partial", partial=True)
    assert len(rows) > 100
    # (a run that stops at the last row's time would take a last step shortened by round-off: go a bit further)
    ref = in_memory(cargo_ssp, float(rows[-1, 0]) + 0.01)
    assert np.array_equal(rows[:, 0], ref.time_s[:len(rows)])
    for j, name in enumerate(names[1:], start=1):
        assert np.array_equal(rows[:, j], ref.column(name)[:len(rows)]), name


def read_mf4(path: Path) -> tuple[bytes, np.ndarray, dict[str, np.ndarray]]:
    """(the IDBLOCK's id_file as on disk, time, {channel: samples}) through asammdf (which finalizes a copy of an
    unfinalized file)."""
    from asammdf import MDF

    ident = path.read_bytes()[:8]
    with MDF(path) as mdf:
        names = [ch.name for ch in mdf.groups[0].channels if ch.name != "time"]
        signals = {n: mdf.get(n) for n in names}
    time_s = next(iter(signals.values())).timestamps
    assert all(np.array_equal(s.timestamps, time_s) for s in signals.values())
    return ident, time_s, {n: s.samples for n, s in signals.items()}


def _assert_equal_to_an_uninterrupted_run(cargo_ssp: Path, time_s: np.ndarray, samples: dict[str, np.ndarray]) -> None:
    ref = in_memory(cargo_ssp, float(time_s[-1]) + 0.01)  # (a bit further: see the CSV test above)
    n = len(time_s)
    assert np.array_equal(time_s, ref.time_s[:n])
    assert len(samples) == 27
    for name, values in samples.items():
        assert np.array_equal(values.astype(float), ref.column(name)[:n]), name  # to the last bit


@pytest.mark.slow
def test_kill_9_leaves_an_unfinalized_mf4_that_asammdf_opens_with_the_rows_of_an_uninterrupted_run(
        cargo_ssp: Path, tmp_path: Path) -> None:
    out = tmp_path / "r.mf4"
    out.write_text("keep me\n")
    proc = start(cargo_ssp, "--stop-time", "300", "--output", out, "--force", "--quiet")
    _wait_for_rows(tmp_path / "r.mf4.partial", proc)
    time.sleep(random.Random(11).uniform(0.0, 0.3))
    proc.kill()
    proc.communicate(timeout=60)
    assert out.read_text() == "keep me\n"
    ident, time_s, samples = read_mf4(tmp_path / "r.mf4.partial")
    assert ident == ID_UNFINALIZED and len(time_s) > 500
    _assert_equal_to_an_uninterrupted_run(cargo_ssp, time_s, samples)


@pytest.mark.slow
def test_sigint_gives_a_finalized_mf4_with_the_rows_so_far(cargo_ssp: Path, tmp_path: Path) -> None:
    out = tmp_path / "r.mf4"
    proc = start(cargo_ssp, "--stop-time", "300", "--output", out, "--quiet")
    _wait_for_rows(tmp_path / "r.mf4.partial", proc)
    proc.send_signal(signal.SIGINT)
    _, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 130 and "Traceback" not in stderr, stderr
    ident, time_s, samples = read_mf4(out)
    assert ident == ID_FINALIZED and not (tmp_path / "r.mf4.partial").exists()
    assert f"rows up to t = {time_s[-1]:g} s kept in {out}" in stderr
    _assert_equal_to_an_uninterrupted_run(cargo_ssp, time_s, samples)
