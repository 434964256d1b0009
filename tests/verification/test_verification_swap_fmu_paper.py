"""Checks 5-7: each FMU alone in FMPy, the C vehicle swapped in through c-vehicle.ssd, the paper's rows."""

from __future__ import annotations

from pathlib import Path

import pytest

from cargo_cosim.verification.fmu_alone import fmu_alone_check
from cargo_cosim.verification.paper import paper_check_rows
from cargo_cosim.verification.rows import format_rows
from cargo_cosim.verification.swap import VARIANT, c_vehicle_variant_text, no_preload_rows, swap_check

REPO = Path(__file__).resolve().parents[2]


def test_committed_variant_changes_only_the_vehicle_source():
    base = (REPO / "ssp" / "SystemStructure.ssd").read_text(encoding="utf-8")
    variant = (REPO / "ssp" / f"{VARIANT}.ssd").read_text(encoding="utf-8")
    assert variant == c_vehicle_variant_text(base)


def test_c_vehicle_run_equals_python_vehicle_run(system_ssp):
    outcome = swap_check(system_ssp, stop_time_s=2.0)
    print(format_rows(outcome.rows))
    # 1e-9 of the range everywhere; libcosim's feedthrough outputs vs our rows made stale (note says so)
    failed = [r for r in outcome.rows if not r.passed]
    assert not failed, format_rows(failed)
    tools = {r.tool for r in outcome.rows}
    assert {"run_ssp Jacobi", "run_ssp Gauss-Seidel", "libcosim"} <= tools
    stale = [r for r in outcome.rows if r.tool == "libcosim vs ours Jacobi (C vehicle)" and "stale" in r.note]
    assert {r.quantity for r in stale} == {"vehicle.a_platform", "cargo.F_platform", "cargo.tension_2",
                                           "cargo.tension_max"}


def test_c_vehicle_runs_in_native_ecos_without_python(built_fmus, built_c_vehicle, ecos_executable, tmp_path):
    # the C FMU alone in the native ecos with no libpython preloaded (skipped where ecos cannot run here)
    rows, details = no_preload_rows(built_c_vehicle, built_fmus["VehicleSuspension"], tmp_path)
    print(format_rows(rows))
    assert [r.tool for r in rows] == ["ecos (native CLI), no LD_PRELOAD"]
    assert all(r.passed for r in rows), format_rows(rows)
    print("\n".join(details))


def test_each_fmu_alone_matches_its_physics(system_ssp):
    rows = fmu_alone_check(system_ssp)
    print(format_rows(rows))
    assert len(rows) == 7 and all(r.passed for r in rows), format_rows(rows)


@pytest.mark.slow
def test_every_paper_row_is_reproduced_or_documented():
    rows = paper_check_rows()
    print(format_rows(rows))
    assert rows and all(r.passed for r in rows), format_rows([r for r in rows if not r.passed])
