"""Issue 12: the native FMUs' win64 binaries run in a Windows process (a MinGW-built FMI host under Wine) and the
system's three paper-sine FMUs stepped together there give the linux64 numbers (<= 1e-12 of each range)."""

from __future__ import annotations

import pytest

from cargo_cosim.verification.hosts import HostUnavailable
from cargo_cosim.verification.rows import format_rows
from cargo_cosim.verification.windows import windows_check, wine_executable


def test_paper_sine_on_win64_under_wine_equals_linux64(system_ssp, tmp_path):
    try:
        wine_executable()
    except HostUnavailable as exc:
        pytest.skip(str(exc))
    try:
        rows = windows_check(system_ssp, tmp_path, variant="native", stop_time_s=3.0)
    except HostUnavailable as exc:  # no MinGW: the win64 binaries and the host cannot be built
        pytest.skip(str(exc))
    print(format_rows(rows))
    failed = [r for r in rows if not r.passed]
    assert not failed, format_rows(failed)
    quantities = {r.quantity for r in rows}
    assert {"road.z", "vehicle.z_platform", "cargo.z_cargo", "cargo.tension_max"} <= quantities


def test_6dof_braking_on_win64_under_wine_equals_linux64(system_ssp, tmp_path):
    """The native twin of the 6-DOF braking variant (road, vehicle, manoeuvre, 6-DOF cargo) on win64: the same
    numbers as linux64, sliding included (the cargo's own correctly rounded fma, not MinGW's)."""
    try:
        wine_executable()
    except HostUnavailable as exc:
        pytest.skip(str(exc))
    overrides = ("manoeuvre.manoeuvre_start=0", "manoeuvre.ramp_time=0", "cargo.mu=0.1")
    try:
        rows = windows_check(system_ssp, tmp_path, variant="native-braking-0p8g-6dof", stop_time_s=0.3,
                             overrides=overrides)
    except HostUnavailable as exc:
        pytest.skip(str(exc))
    failed = [r for r in rows if not r.passed]
    assert not failed, format_rows(failed)
    slip = next(r for r in rows if r.quantity == "cargo.slip_path")
    assert slip.reference > 1e-4  # it slides within the run
