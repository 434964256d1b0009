"""Section 8 of `cargo-cosim verify`: the 6-DOF manoeuvre variants against the FMU's own onset balances (issue 7)."""

import pytest

from cargo_cosim.verification.six_dof import MANOEUVRES, manoeuvre_rows

pytestmark = pytest.mark.slow


def test_manoeuvre_flags_agree_with_the_balances(system_ssp):
    # 2.5 s: braking and cornering reach their plateau (0.8 g, 0.5 g) after a 1 s start and a 0.2 s ramp.
    rows = manoeuvre_rows(system_ssp, stop_time_s=2.5)
    assert [r.quantity.split(":")[0] for r in rows] == [v for v, (_, onsets) in MANOEUVRES.items() for _ in onsets]
    for row in rows:
        assert row.passed, row
        assert "predicted onset" in row.note
    # 0.8 g braking must have been reached: the note reports the largest deceleration the run saw
    assert "7.848 m/s2" in rows[0].note
