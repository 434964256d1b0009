"""The end summary: statistics, flag episodes and the securing verdict on hand-made series."""

from __future__ import annotations

import numpy as np
import pytest

from cargo_cosim.cargo.verdict import format_verdict, is_securing_component, securing_verdict
from cargo_cosim.report.streaming import flag_episodes, output_statistics


def test_statistics_min_max_rms():
    t = np.linspace(0.0, 1.0, 5)
    values = np.column_stack([[1.0, -2.0, 3.0, 0.0, 2.0], [np.nan, 1.0, 1.0, 1.0, 1.0]])
    a, b = output_statistics(t, ("a", "b"), values, ("m", None))
    assert (a.min, a.max) == (-2.0, 3.0)
    assert a.rms == pytest.approx(np.sqrt((1 + 4 + 9 + 0 + 4) / 5))  # sqrt(mean(x^2))
    assert (b.min, b.max, b.rms) == (1.0, 1.0, 1.0)  # the NaN row (not recorded yet) is left out


def test_flag_episodes_sample_and_hold():
    t = np.arange(10) * 0.1
    flag = np.array([0, 1, 1, 0, 0, 1, 0, 0, 1, 1])
    e = flag_episodes(t, flag)
    # runs at rows 1-2 (0.1 .. 0.3: 0.2 s), row 5 (0.5 .. 0.6: 0.1 s), rows 8-9 (0.8 .. 0.9, end: 0.1 s)
    assert e.count == 3 and e.first_time_s == pytest.approx(0.1) and e.total_duration_s == pytest.approx(0.4)
    assert flag_episodes(t, np.zeros(10)).count == 0


def test_securing_component_detection():
    names = [f"tension_{i}" for i in range(1, 7)] + ["utilization", "slack", "overload", "z_cargo", "F_platform"]
    assert is_securing_component(names)
    assert not is_securing_component(names[1:])


def _columns(t, tensions, slack=None, overload=None):
    cols = {f"cargo.tension_{i + 1}": tensions[:, i] for i in range(6)}
    cols["cargo.slack"] = np.zeros_like(t) if slack is None else slack
    cols["cargo.overload"] = np.zeros_like(t) if overload is None else overload
    cols["cargo.z_cargo"] = 1e-3 * np.sin(t)
    cols["cargo.z_platform"] = np.zeros_like(t)
    return cols


def test_verdict_numbers_and_secure():
    t = np.linspace(0.0, 2.0, 201)
    tensions = 22_340.0 + 500.0 * np.outer(np.sin(np.pi * t), np.arange(1, 7) / 6)
    snap = {"cargo.strength": 24_500.0, "cargo.required_tension": 15_390.0}  # paper Eq. 11 and Eq. 12
    v = securing_verdict("cargo", t, _columns(t, tensions), snap)
    assert v.max_tension_rope == 6 and v.max_tension_time_s == pytest.approx(0.5)
    assert v.max_tension_N == pytest.approx(22_840.0)
    assert v.max_to_strength == pytest.approx(22_840.0 / 24_500.0)
    assert v.max_to_required == pytest.approx(22_840.0 / 15_390.0)
    assert v.max_relative_displacement_m == pytest.approx(1e-3, rel=1e-4)
    assert v.problems() == []
    assert "verdict: SECURE" in format_verdict(v)


def test_verdict_slack_and_overload():
    t = np.linspace(0.0, 1.0, 11)
    tensions = np.full((11, 6), 20_000.0)
    tensions[3:5, 0] = 0.0
    tensions[7, 2] = 30_000.0
    slack = (tensions.min(axis=1) <= 0).astype(float)
    overload = (tensions.max(axis=1) > 24_500.0).astype(float)
    v = securing_verdict("cargo", t, _columns(t, tensions, slack, overload),
                         {"cargo.strength": 24_500.0, "cargo.required_tension": 15_390.0})
    assert v.slack.count == 1 and v.slack.first_time_s == pytest.approx(0.3)
    assert v.slack.total_duration_s == pytest.approx(0.2)
    assert v.overload.count == 1 and v.overload.first_time_s == pytest.approx(0.7)
    text = format_verdict(v)
    assert "NOT SECURE" in text and "slack rope" in text and "above the strength" in text
