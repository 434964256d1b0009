"""`cargo-cosim paper-check`: every number the paper states, ours beside it (issue 2)."""

import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

from cargo_cosim.cli import main
from cargo_cosim.report.paper_check import NOT_REPRODUCIBLE, OURS_ONLY, REPRODUCED, paper_rows
from cargo_cosim.report.readme import GENERATORS, read_section

REPO = Path(__file__).resolve().parents[2]

# The stable identifiers the README documents; a rename breaks users' scripts, so it must break this test.
EXPECTED_QUANTITIES = (
    [f"rope_length_{i}" for i in range(1, 7)]
    + ["gamma_1", "gamma_2", "gamma_3", "E_rope", "pretension_elongation", "pretension", "strength_Sp",
       "required_tension_EN12195", "required_tension_EN12195_standard", "k_ropes_vertical",
       "cargo_amplitude_sine", "cargo_amplitude_sine_literal", "cargo_frequency_sine"]
    + [f"natural_frequency_{k}{s}" for s in ("", "_literal") for k in (1, 2, 3)]
)


@pytest.fixture(scope="module")
def rows():
    return {r.quantity: r for r in paper_rows()}


def test_quantity_names_are_stable(rows):
    assert list(rows) == EXPECTED_QUANTITIES


def test_every_row_is_reproduced_or_explained(rows):
    for r in rows.values():
        assert r.status in (REPRODUCED, NOT_REPRODUCIBLE, OURS_ONLY), r
        if r.status == REPRODUCED:
            assert abs(r.rel_diff) <= r.tolerance
        else:
            assert len(r.note) > 30, f"{r.quantity}: a row that does not reproduce the paper must say why"
        assert math.isfinite(r.ours)


@pytest.mark.parametrize(
    "quantity, paper, abs_tol",
    [
        ("rope_length_1", 916.254, 0.001),  # Table 1, mm, issue: within 0.001 mm
        ("rope_length_2", 826.480, 0.001),
        ("gamma_1", 40.5, 0.05),  # Eq. 8, printed to 0.1 deg
        ("E_rope", 14876.4, 1e-6),  # Eq. 9, MPa
        ("strength_Sp", 24.5, 1e-9),  # Eq. 11, kN
        ("required_tension_EN12195", 15.39, 0.005),  # Eq. 12, kN, printed to 0.01 kN
    ],
)
def test_published_numbers(rows, quantity, paper, abs_tol):
    assert rows[quantity].ours == pytest.approx(paper, abs=abs_tol)


def test_numbers_the_paper_does_not_reproduce(rows):
    # Issue 2: 0.7492 mm (reciprocal) and 0.4276 mm (literal) within 0.1 %; EN 12195-1 with f_mu 0.75: 18.65 kN.
    assert rows["cargo_amplitude_sine"].ours == pytest.approx(0.7492, rel=1e-3)
    assert rows["cargo_amplitude_sine_literal"].ours == pytest.approx(0.4276, rel=1e-3)
    assert rows["required_tension_EN12195_standard"].ours == pytest.approx(18.65, abs=0.005)
    assert rows["cargo_amplitude_sine"].status == NOT_REPRODUCIBLE
    # The response of a linear system runs at the excitation frequency, 0.33 Hz (within the 1 ms sampling).
    assert rows["cargo_frequency_sine"].ours == pytest.approx(0.33, rel=1e-3)


@pytest.mark.slow
def test_cli_json(capsys):
    assert main(["paper-check", "--json"]) == 0
    payload = json.loads(capsys.readouterr().out)
    assert [r["quantity"] for r in payload["rows"]] == EXPECTED_QUANTITIES
    assert set(payload["rows"][0]) >= {"quantity", "unit", "paper", "ours", "rel_diff", "note"}


@pytest.mark.slow
def test_console_script_text():
    out = subprocess.run([sys.executable, "-m", "cargo_cosim.cli", "paper-check"], capture_output=True, text=True,
                         check=True).stdout
    assert "required_tension_EN12195" in out and "not reproducible" in out


@pytest.mark.slow
def test_readme_table_is_generated():
    text = (REPO / "README.md").read_text()
    expected = GENERATORS["paper-check"]()
    assert read_section(text, "paper-check") == expected + ("" if expected.endswith("\n") else "\n"), (
        "README.md is out of date: run `python -m cargo_cosim.verification.readme`"
    )
