"""The summary on the fly (report/streaming.py): identical numbers whatever the blocks, equal to the whole-array
formulas (min/max/argmax exact, RMS and durations to round-off), and never SECURE with non-finite values."""

from __future__ import annotations

import numpy as np
import pytest

from cargo_cosim.cargo.verdict import SecuringVerdictSink, format_verdict, securing_verdict
from cargo_cosim.master.sinks import Column
from cargo_cosim.report.streaming import StatisticsSink, output_statistics

NAMES = [f"cargo.tension_{i}" for i in range(1, 7)] + ["cargo.slack", "cargo.overload", "cargo.z_cargo",
                                                        "vehicle.z_platform"]


def _series(n=20_000, seed=3):
    rng = np.random.default_rng(seed)
    t = np.arange(n) * 1e-3
    tensions = 22_000.0 + 3_000.0 * np.sin(t[:, None] * np.arange(1, 7) * 0.7) + 500 * rng.standard_normal((n, 6))
    tensions = np.maximum(tensions, 0.0)
    tensions[1234, 3] = tensions.max()  # a tie with an earlier maximum: the first one in row order wins
    slack = (tensions.min(axis=1) <= 17_500).astype(float)
    overload = (tensions.max(axis=1) > 27_000).astype(float)
    z_cargo = 1e-3 * np.sin(t * 3.0)
    z_platform = 1e-3 * np.sin(t * 3.1)
    values = np.column_stack([tensions, slack, overload, z_cargo, z_platform])
    return t, values


def _feed(sink, t, values, cuts):
    sink.open([Column(n) for n in NAMES])
    edges = [0] + sorted(cuts) + [len(t)]
    for a, b in zip(edges[:-1], edges[1:]):
        sink.write(t[a:b], values[a:b])
    return sink


@pytest.mark.parametrize("cuts", [[], [1], [1023, 1024, 5000], list(range(7, 20_000, 997)), [19_999]],
                         ids=["one block", "first row alone", "uneven", "many", "last row alone"])
def test_streamed_summary_equals_the_whole_array_summary_exactly(cuts):
    t, values = _series()
    stats = _feed(StatisticsSink(), t, values, cuts).statistics()
    whole = output_statistics(t, NAMES, values, [None] * len(NAMES))
    assert stats == whole  # every number identical, RMS included
    snapshot = {"cargo.strength": 24_500.0, "cargo.required_tension": 15_390.0}
    streamed = _feed(SecuringVerdictSink("cargo", "vehicle.z_platform"), t, values, cuts).verdict(snapshot)
    columns = {n: values[:, j] for j, n in enumerate(NAMES)}
    assert streamed == securing_verdict("cargo", t, columns, snapshot, "vehicle.z_platform")


def test_summary_agrees_with_the_textbook_formulas():
    t, values = _series()
    stats = output_statistics(t, NAMES, values, [None] * len(NAMES))
    for j, s in enumerate(stats):
        assert (s.min, s.max) == (values[:, j].min(), values[:, j].max())
        assert s.rms == pytest.approx(np.sqrt(np.mean(values[:, j] ** 2)), rel=1e-13)
    columns = {n: values[:, j] for j, n in enumerate(NAMES)}
    v = securing_verdict("cargo", t, columns, {}, "vehicle.z_platform")
    tensions = values[:, :6]
    i, rope = np.unravel_index(np.argmax(tensions), tensions.shape)  # first occurrence in row order
    assert (v.max_tension_N, v.max_tension_rope, v.max_tension_time_s) == (tensions[i, rope], rope + 1, t[i])
    i, rope = np.unravel_index(np.argmin(tensions), tensions.shape)
    assert (v.min_tension_N, v.min_tension_rope, v.min_tension_time_s) == (tensions[i, rope], rope + 1, t[i])
    d = np.abs(values[:, 8] - values[:, 9])
    assert v.max_relative_displacement_m == d.max() and v.max_relative_displacement_time_s == t[np.argmax(d)]
    on = values[:, 6] > 0.5
    dt = np.diff(t)
    starts = np.flatnonzero(on & ~np.concatenate(([False], on[:-1])))
    assert v.slack.count == len(starts) and v.slack.first_time_s == t[starts[0]]
    assert v.slack.total_duration_s == pytest.approx(np.sum(dt[on[:-1]]), rel=1e-12)  # sample and hold


def test_non_finite_values_are_never_secure_and_a_partial_run_has_no_verdict():
    t = np.linspace(0.0, 1.0, 11)
    tensions = np.full((11, 6), 20_000.0)
    values = np.column_stack([tensions, np.zeros(11), np.zeros(11), np.zeros(11), np.zeros(11)])
    snapshot = {"cargo.strength": 24_500.0, "cargo.required_tension": 15_390.0}
    cols = {n: values[:, j] for j, n in enumerate(NAMES)}
    assert "verdict: SECURE" in format_verdict(securing_verdict("cargo", t, cols, snapshot))
    partial = securing_verdict("cargo", t, cols, snapshot, stop_time_s=60.0)
    text = format_verdict(partial)
    assert partial.partial and "SECURE" not in text and "partial: 1 of 60 s simulated" in text
    values[5, 2] = np.nan
    cols = {n: values[:, j] for j, n in enumerate(NAMES)}
    v = securing_verdict("cargo", t, cols, snapshot)
    assert v.non_finite_values == 1 and "NOT SECURE: 1 non-finite values" in format_verdict(v)
