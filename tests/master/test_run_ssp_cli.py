"""``run_ssp`` end to end: the real system (built FMUs + ssp/), the CSV and figure, exit codes and bad input."""

from __future__ import annotations

import csv
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from cargo_cosim.cli import run_ssp_main

from support.mini_systems import road_gain_ssd

SRC = Path(__file__).resolve().parents[2] / "src"


def run_cli(capsys, *argv):
    code = run_ssp_main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def test_run_writes_csv_plot_and_verdict(cargo_ssp, tmp_path, capsys):
    csv_path, png = tmp_path / "r.csv", tmp_path / "r.png"
    code, out, err = run_cli(capsys, cargo_ssp, "--parameter-set", "paper-sine", "--stop-time", "0.5",
                             "--output", csv_path, "--plot", png, "--output-interval", "0.01")
    assert code == 0, err
    with open(csv_path, newline="") as handle:
        header_line = handle.readline().rstrip("\n")
        rows = list(csv.reader(handle))
    assert header_line.startswith('"time","road.z","road.dz"')  # quoted header, time first, exact names
    assert len(rows) == 51 and float(rows[-1][0]) == 0.5
    assert png.stat().st_size > 10_000
    assert "largest rope tension" in out and "of the strength S_p = 24.5 kN" in out
    assert "EN 12195-1 required tension 15.39 kN" in out and "verdict: SECURE" in out
    assert "cargo.z_cargo" in out  # the statistics table
    assert "step/s" not in err  # no progress bar when stderr is not a terminal (pytest captures it)


def test_record_limits_the_csv_columns(cargo_ssp, tmp_path, capsys):
    csv_path = tmp_path / "r.csv"
    code, out, err = run_cli(capsys, cargo_ssp, "--stop-time", "0.1", "--record", "cargo.z_cargo,vehicle.z_platform",
                             "--output", csv_path, "--quiet")
    assert code == 0, err
    assert csv_path.read_text().splitlines()[0] == '"time","cargo.z_cargo","vehicle.z_platform"'
    assert "verdict" in out and "rms" not in out  # --quiet drops the statistics table, keeps the verdict


def test_existing_output_is_not_overwritten_without_force(cargo_ssp, tmp_path, capsys):
    csv_path = tmp_path / "r.csv"
    csv_path.write_text("keep me\n")
    code, out, err = run_cli(capsys, cargo_ssp, "--stop-time", "0.01", "--output", csv_path)
    assert code == 2 and "--force" in err and len(err.strip().splitlines()) == 1
    assert csv_path.read_text() == "keep me\n"
    code, out, err = run_cli(capsys, cargo_ssp, "--stop-time", "0.01", "--output", csv_path, "--force", "--quiet")
    assert code == 0 and csv_path.read_text().startswith('"time"')


@pytest.mark.parametrize("case", ["missing", "not-a-zip", "variant", "parameter-set", "set-unknown", "set-value",
                                  "record", "interval"])
def test_bad_input_exit_2_one_line(case, cargo_ssp, tmp_path, capsys):
    args = {
        "missing": [tmp_path / "nope.ssp"],
        "not-a-zip": [tmp_path / "junk.ssp"],
        "variant": [cargo_ssp, "--variant", "no-such-variant"],
        "parameter-set": [cargo_ssp, "--parameter-set", "no-such-set"],
        "set-unknown": [cargo_ssp, "--set", "cargo.no_such_variable=1"],
        "set-value": [cargo_ssp, "--set", "cargo.m_cargo=heavy"],
        "record": [cargo_ssp, "--record", "cargo.nope"],
        "interval": [cargo_ssp, "--output-interval", "0.0015"],
    }[case]
    (tmp_path / "junk.ssp").write_bytes(b"this is not a zip")
    code, out, err = run_cli(capsys, *args, "--stop-time", "0.01")
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("run_ssp: error: ") and "Traceback" not in err
    expected = {"missing": "nope.ssp", "not-a-zip": "zip", "variant": "no-such-variant",
                "parameter-set": "no-such-set", "set-unknown": "no_such_variable", "set-value": "heavy",
                "record": "cargo.nope", "interval": "output interval"}[case]
    assert expected in lines[0]


def test_console_entry_point_has_no_traceback(tmp_path):
    # a real process: what a user sees (exit code 2, one line on stderr)
    env = dict(os.environ, PYTHONPATH=str(SRC))
    proc = subprocess.run([sys.executable, "-c", "import sys; from cargo_cosim.cli import run_ssp_main; "
                           "sys.exit(run_ssp_main())", str(tmp_path / "nope.ssp")],
                          capture_output=True, text=True, env=env, timeout=120)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1




def test_failure_midway_exit_1_and_partial_csv(mini_fmus, tmp_path, capsys):
    folder = tmp_path / "failing"
    (folder / "resources").mkdir(parents=True)
    (folder / "SystemStructure.ssd").write_text(road_gain_ssd("failing"))
    for name in ("MiniRoad", "MiniGain"):
        shutil.copy(mini_fmus[name], folder / "resources" / f"{name}.fmu")
    csv_path = tmp_path / "partial.csv"
    code, out, err = run_cli(capsys, folder, "--step-size", "0.1", "--set", "gain.fail_at=0.5", "--output", csv_path)
    assert code == 1
    assert "run_ssp: simulation failed: component 'gain': fmi2DoStep at t = 0.5 s" in err
    lines = csv_path.read_text().splitlines()
    assert lines[0] == '"time","road.z","road.dz","gain.y","gain.n_out","gain.b_out"'  # every FMU output
    assert [float(line.split(",")[0]) for line in lines[1:]] == pytest.approx([0.0, 0.1, 0.2, 0.3, 0.4, 0.5])


def test_extrapolate_input_option(cargo_ssp, capsys):
    code, out, err = run_cli(capsys, cargo_ssp, "--stop-time", "0.05", "--step-size", "0.01", "--extrapolation",
                             "linear", "--extrapolate-input", "cargo.z_platform=start", "--quiet")
    assert code == 0, err
    code, out, err = run_cli(capsys, cargo_ssp, "--stop-time", "0.05", "--extrapolate-input", "cargo.z_platform=fast")
    assert code == 2 and "MODE one of" in err
    code, out, err = run_cli(capsys, cargo_ssp, "--stop-time", "0.05", "--extrapolate-input", "road.z=linear")
    assert code == 2 and "not a Real input" in err
