"""Issue 12: ``run_ssp --variant native`` (road, vehicle and cargo on their native C FMUs) against the default
system (the pythonfmu FMUs): every recorded output within 1e-12 of its range, on the paper's sine road and the
three class E roads (filtered noise with both stiffness models, harmonic)."""

from __future__ import annotations

from pathlib import Path

from cargo_cosim.verification.native import PARAMETER_SETS, VARIANT, native_variant_check, native_variant_text
from cargo_cosim.verification.rows import format_rows

REPO = Path(__file__).resolve().parents[2]


def test_committed_native_variant_changes_only_the_three_sources():
    base = (REPO / "ssp" / "SystemStructure.ssd").read_text(encoding="utf-8")
    assert (REPO / "ssp" / f"{VARIANT}.ssd").read_text(encoding="utf-8") == native_variant_text(base)


def test_native_variant_equals_the_default_system(system_ssp):
    rows = native_variant_check(system_ssp, stop_time_s=3.0)
    print(format_rows(rows))
    failed = [r for r in rows if not r.passed]
    assert not failed, format_rows(failed)
    sets = {r.tool for r in rows}
    assert {f"run_ssp {p}" for p in PARAMETER_SETS} <= sets
    # every output of the three components was compared (the cargo alone records 19)
    assert len([r for r in rows if r.tool == "run_ssp paper-sine"]) >= 25
