"""Section 9 of `cargo-cosim verify` without MuJoCo: skipped with the reason, no rows (MuJoCo is an optional extra)."""

from __future__ import annotations

from cargo_cosim.verification import mujoco_cargo, suite


def test_section_is_skipped_with_the_reason_when_mujoco_is_missing(monkeypatch, tmp_path):
    monkeypatch.setattr(mujoco_cargo, "mujoco_available",
                        lambda: "MuJoCo is not installed (No module named 'mujoco'); pip install 'cargo-cosim[mujoco]'")
    settings = suite.SuiteSettings(ssp_path=tmp_path / "missing.ssp", out_dir=tmp_path)
    section = suite.Section(key="six-dof-mujoco", title="9", description="")
    suite._six_dof_mujoco(settings, section)  # noqa: SLF001 - the section alone, without the suite's runs
    assert section.rows == []
    assert section.details == ["Skipped: MuJoCo is not installed (No module named 'mujoco'); pip install "
                               "'cargo-cosim[mujoco]'."]
    assert "six-dof-mujoco" in [key for key, *_ in suite.SECTIONS]
