"""Rows, the report writer and the figures: cheap tests with no simulation."""

from __future__ import annotations

import math
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from cargo_cosim.report import figures
from cargo_cosim.report.verify_report import rows_table, write_report
from cargo_cosim.verification.rows import (
    abs_row,
    all_passed,
    failure_row,
    order_row,
    range_row,
    rel_row,
    status_row,
)


def test_rel_row_passes_within_and_fails_outside_tolerance():
    assert rel_row("c", "t", "q", 1.001, 1.0, 2e-3).passed
    row = rel_row("c", "t", "q", 1.003, 1.0, 2e-3)
    assert not row.passed
    assert row.error == pytest.approx(3e-3)


def test_rel_row_with_zero_reference_is_exact_or_infinite():
    assert rel_row("c", "t", "q", 0.0, 0.0, 1e-9).passed
    assert rel_row("c", "t", "q", 1e-30, 0.0, 1e-9).error == math.inf


def test_nan_values_never_pass():
    # a NaN from a broken run must fail, not slip through `error <= tolerance` comparisons
    assert not abs_row("c", "t", "q", math.nan, 1.0, 1.0).passed
    assert not range_row("c", "t", "q", math.nan, 1.0, 1.0).passed
    assert not order_row("c", "t", "q", math.nan, 1.0, 0.25).passed


def test_range_row_is_relative_to_the_range():
    row = range_row("c", "t", "q", 2e-12, 1e-3, 1e-9)
    assert row.error == pytest.approx(2e-9) and not row.passed


def test_status_and_failure_rows_and_all_passed():
    ok, bad = status_row("c", "t", "q", True), failure_row("c", "t", "q", "tool missing")
    assert ok.passed and not bad.passed
    assert all_passed([ok]) and not all_passed([ok, bad]) and not all_passed([])


@pytest.mark.slow
def test_report_has_a_table_per_section_and_links_figures(tmp_path):
    fig = figures.displacement_figure(tmp_path / "figures" / "f.png", np.linspace(0, 1, 50),
                                      {"a": np.sin(np.linspace(0, 6, 50)) * 1e-3}, "title")
    sections = [SimpleNamespace(key="k", title="1. First", description="desc",
                                rows=[rel_row("k", "tool", "amp", 1.0, 1.0, 1e-3, "m"),
                                      failure_row("k", "tool2", "ran", "boom | pipe")],
                                figures={"f": fig}, details=["a detail"], wall_time_s=1.0)]
    report = write_report(tmp_path, sections, Path("sys.ssp"), "cargo-cosim verify")
    text = report.read_text()
    assert "## 1. First" in text and "**FAIL**" in text and "1 of 2 rows FAIL" in text
    assert "](figures/f.png)" in text
    assert "boom \\| pipe" in text  # a pipe in a note must not break the table
    # the header says how each host records feedthrough outputs (what the third-party rows compare with)
    assert "ecos records them the same way" in text and "rebuilt as stale" in text
    header = rows_table([])[0]
    for column in ("tool", "quantity", "value", "reference", "error", "tolerance", "pass"):
        assert f" {column} " in header


@pytest.mark.slow
def test_figures_write_pngs_with_axes(tmp_path):
    t = np.linspace(0.0, 5.0, 501)
    z = 1e-3 * np.sin(2 * np.pi * 0.33 * t)
    paths = figures.sine_response_figures(tmp_path, t, 0.5 * z, z, z, z, "test")
    assert sorted(paths) == ["fig07", "fig08", "fig09", "fig10", "fig12"]
    paths2 = figures.class_e_figures(tmp_path, t, z, z, 2e4 + z, 2e4 + z, z**2, 24.5e3, 15.39e3, 22.3e3,
                                     "equivalent", "test")
    n = np.linspace(0.01, 10, 100)
    psd = figures.road_psd_figure(tmp_path / "psd.png", n, 1e-3 * (n / 0.1) ** -2, "E")
    conv = figures.convergence_figure(tmp_path / "conv.png", [1e-3, 2e-3], {"Jacobi": [1e-6, 2e-6]},
                                      {"Jacobi": 1.0}, "z")
    for path in list(paths.values()) + list(paths2.values()) + [psd, conv]:
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_figures_refuse_mismatched_arrays(tmp_path):
    with pytest.raises(ValueError, match="shape"):
        figures.displacement_figure(tmp_path / "x.png", np.arange(10.0), {"a": np.arange(9.0)}, "t")


def test_verify_command_refuses_a_missing_system(tmp_path, capsys):
    from cargo_cosim.cli import main

    assert main(["verify", "--ssp", str(tmp_path / "nope.ssp"), "--out", str(tmp_path / "out")]) == 2
    assert "nope.ssp" in capsys.readouterr().err
