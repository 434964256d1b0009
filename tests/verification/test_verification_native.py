"""Issue 12: ``run_ssp --variant native`` (road, vehicle and cargo on their native C FMUs) against the default
system (the pythonfmu FMUs): every recorded output within 1e-12 of its range, on the paper's sine road and the
three class E roads (filtered noise with both stiffness models, harmonic)."""

from __future__ import annotations

from pathlib import Path

import pytest

from cargo_cosim.cargo.variants_6dof import NATIVE_PREFIX, VARIANTS
from cargo_cosim.verification.native import (
    PARAMETER_SETS,
    SIX_DOF_VARIANT,
    VARIANT,
    native_6dof_check,
    native_6dof_text,
    native_variant_check,
    native_variant_text,
)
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


def test_committed_native_6dof_twins_change_only_the_four_sources():
    for name in VARIANTS:
        base = (REPO / "ssp" / f"{name}.ssd").read_text(encoding="utf-8")
        assert (REPO / "ssp" / f"{NATIVE_PREFIX}{name}.ssd").read_text(encoding="utf-8") == native_6dof_text(base)


def test_native_6dof_braking_equals_the_pythonfmu_system(system_ssp):
    """``run_ssp --variant native-braking-0p8g-6dof`` vs ``--variant braking-0p8g-6dof``: the braking brought
    forward to t = 0 with a step build-up and mu = 0.1, so that the cargo slides within the short run."""
    overrides = ("manoeuvre.manoeuvre_start=0", "manoeuvre.ramp_time=0", "cargo.mu=0.1")
    rows = native_6dof_check(system_ssp, stop_time_s=0.3, overrides=overrides)
    print(format_rows(rows))
    failed = [r for r in rows if not r.passed]
    assert not failed, format_rows(failed)
    tool = f"run_ssp {NATIVE_PREFIX}{SIX_DOF_VARIANT} vs {SIX_DOF_VARIANT}"
    compared = {r.quantity: r for r in rows if r.tool == tool}
    assert len(compared) >= 50 and compared["cargo.slip_path"].reference > 1e-4  # every output; it slides


@pytest.mark.slow  # 44 pairs of 1 s runs (about 2 min on a loaded 2-CPU machine)
def test_ssp2_system_equals_the_ssp1_system(system_ssp, built_fmus, built_native_fmus, tmp_path):
    """Issue 13: ``system-ssp2.ssp`` (packed beside ``system.ssp`` as `cargo-cosim build` packs it) and each of
    its variants against ``system.ssp``'s variant of the same name (``mixed``: its default), both algorithms, both
    stepping loops, every recorded output within 1e-12 of its range."""
    import shutil

    from cargo_cosim.cargo.system import SSP2_DIR, pack_ssp2_system
    from cargo_cosim.verification.ssp2 import LOOPS, PAIRS, ssp2_archive, ssp2_check

    archive = shutil.copy(system_ssp, tmp_path / "system.ssp")
    assert [r.passed for r in ssp2_check(archive, stop_time_s=0.1)] == [False]  # no system-ssp2.ssp yet: one row
    fmus = {p.name: p for p in list(built_fmus.values()) + list(built_native_fmus.values())}
    pack_ssp2_system(REPO / "ssp" / SSP2_DIR, fmus, ssp2_archive(archive))
    rows = ssp2_check(archive, stop_time_s=1.0)  # (shorter runs have ranges where one ulp is above 1e-12)
    failed = [r for r in rows if not r.passed]
    assert not failed, format_rows(failed)
    assert len(PAIRS) == 11 and len(LOOPS) == 2  # default, mixed, literal-eq13, c-vehicle, native, 2 x 3 6-DOF
    assert len({r.tool for r in rows}) == 2 * len(LOOPS) * len(PAIRS)
    assert len(rows) >= 2 * len(LOOPS) * len(PAIRS) * 25  # every output of every component
