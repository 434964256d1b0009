"""Driving manoeuvres (physics/manoeuvre.py): closed-form profiles against kinematics and their own integrals."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cargo_cosim.physics.errors import ParameterError
from cargo_cosim.physics.manoeuvre import (
    EN12195_C_X,
    EN12195_C_Y,
    G_STANDARD_M_PER_S2,
    ManoeuvreKind,
    ManoeuvreParams,
    sample,
)

V60 = 60.0 / 3.6
G = G_STANDARD_M_PER_S2


def _series(params: ManoeuvreParams, t_end: float, dt: float = 1e-3):
    t = np.arange(0.0, t_end + 0.5 * dt, dt)
    rows = [sample(params, float(ti)) for ti in t]
    cols = {name: np.array([getattr(r, name) for r in rows]) for name in
            ("a_longitudinal_m_per_s2", "a_lateral_m_per_s2", "speed_m_per_s", "distance_m", "lateral_offset_m")}
    return t, cols


def _cumtrapz(y: np.ndarray, dt: float) -> np.ndarray:
    return np.concatenate([[0.0], np.cumsum(0.5 * (y[1:] + y[:-1]) * dt)])


def test_constant_speed():
    p = ManoeuvreParams(ManoeuvreKind.CONSTANT_SPEED, initial_speed_m_per_s=V60)
    s = sample(p, 3.0)
    assert (s.a_longitudinal_m_per_s2, s.a_lateral_m_per_s2, s.lateral_offset_m) == (0.0, 0.0, 0.0)
    assert s.speed_m_per_s == V60 and s.distance_m == pytest.approx(3.0 * V60, rel=1e-15)


@pytest.mark.parametrize("ramp", [0.0, 0.3], ids=["step", "ramp-0.3s"])
def test_braking_en12195_cx_from_60kmh(ramp):
    """EN 12195-1 c_x = 0.8: D = 7.848 m/s^2. Without ramp: t_stop = v0 / D = 2.124 s and the stopping distance
    v0^2 / (2 D) = 17.70 m (uniform deceleration); the ramp adds t_r / 2 to t_stop and
    v0 t_r / 2 - D t_r^2 / 24 to the distance (integral of the ramp's speed deficit)."""
    d = EN12195_C_X * G
    p = ManoeuvreParams(ManoeuvreKind.BRAKING, initial_speed_m_per_s=V60, start_time_s=0.5,
                        deceleration_m_per_s2=d, ramp_time_s=ramp)
    assert p.braking_stop_time_s == pytest.approx(V60 / d + ramp / 2, rel=1e-12)
    t, c = _series(p, 4.0)
    dt = t[1] - t[0]
    # speed is the integral of a_x, distance the integral of speed (trapezoid: error O(dt^2), the jumps of a_x
    # at the ramp's end and at standstill cost at most D dt / 2 once)
    assert np.max(np.abs(V60 + _cumtrapz(c["a_longitudinal_m_per_s2"], dt) - c["speed_m_per_s"])) < d * dt
    assert np.max(np.abs(_cumtrapz(c["speed_m_per_s"], dt) - c["distance_m"])) < 1e-5
    assert np.min(c["a_longitudinal_m_per_s2"]) == pytest.approx(-d, rel=1e-12)
    assert np.all(c["speed_m_per_s"] >= 0.0) and np.all(np.diff(c["speed_m_per_s"]) <= 0.0)
    end = sample(p, 4.0)
    assert end.speed_m_per_s == 0.0 and end.a_longitudinal_m_per_s2 == 0.0
    stop_distance = V60**2 / (2 * d) + V60 * ramp / 2 - d * ramp**2 / 24
    assert end.distance_m - 0.5 * V60 == pytest.approx(stop_distance, rel=1e-12)
    if ramp == 0.0:
        assert stop_distance == pytest.approx(17.69, abs=0.01)
    assert sample(p, 0.4999).a_longitudinal_m_per_s2 == 0.0  # before start_time: driving on


def test_braking_that_stops_during_the_ramp():
    """v0 < D t_r / 2: standstill at t = sqrt(2 v0 t_r / D), before full deceleration is reached."""
    p = ManoeuvreParams(ManoeuvreKind.BRAKING, initial_speed_m_per_s=0.5, start_time_s=0.0,
                        deceleration_m_per_s2=5.0, ramp_time_s=1.0)
    t_stop = math.sqrt(2 * 0.5 * 1.0 / 5.0)
    assert p.braking_stop_time_s == pytest.approx(t_stop, rel=1e-12)
    assert sample(p, t_stop * 0.999).speed_m_per_s > 0.0
    assert sample(p, t_stop).speed_m_per_s == 0.0
    # distance at standstill: v0 t - D t^3 / (6 t_r)
    assert sample(p, 2.0).distance_m == pytest.approx(0.5 * t_stop - 5.0 * t_stop**3 / 6.0, rel=1e-12)


def test_steady_cornering_en12195_cy():
    """c_y = 0.5 at 60 km/h: A = 4.905 m/s^2, i.e. a radius v^2 / A = 56.6 m; ramp 0 -> A over t_r."""
    a = EN12195_C_Y * G
    p = ManoeuvreParams(ManoeuvreKind.CORNERING, initial_speed_m_per_s=V60, start_time_s=1.0,
                        lateral_acceleration_m_per_s2=a, ramp_time_s=0.5)
    assert V60**2 / a == pytest.approx(56.6, abs=0.05)
    assert sample(p, 1.0).a_lateral_m_per_s2 == 0.0
    assert sample(p, 1.25).a_lateral_m_per_s2 == pytest.approx(0.5 * a, rel=1e-12)
    assert sample(p, 1.5).a_lateral_m_per_s2 == pytest.approx(a, rel=1e-12)
    s = sample(p, 9.0)
    assert (s.a_lateral_m_per_s2, s.a_longitudinal_m_per_s2, s.speed_m_per_s) == (a, 0.0, V60)
    right = ManoeuvreParams(ManoeuvreKind.CORNERING, lateral_acceleration_m_per_s2=-a, ramp_time_s=0.0)
    assert sample(right, 2.0).a_lateral_m_per_s2 == -a


@pytest.mark.parametrize("kind", [ManoeuvreKind.LANE_CHANGE, ManoeuvreKind.DOUBLE_LANE_CHANGE])
@pytest.mark.parametrize("sign", [1.0, -1.0], ids=["left", "right"])
def test_lane_change_reaches_the_offset_with_zero_lateral_velocity(kind, sign):
    """a_y = A sin(2 pi tau / T) over T = sqrt(2 pi Y / A): the double integral of a_y is y, ending at Y with
    y' = 0 (and, for the double lane change, back at 0); peak |a_y| = A."""
    a, y_off = sign * 0.5 * G, sign * 3.5
    p = ManoeuvreParams(kind, initial_speed_m_per_s=V60, start_time_s=0.5, lateral_acceleration_m_per_s2=a,
                        lane_offset_m=y_off, hold_time_s=1.0)
    assert p.lane_change_duration_s == pytest.approx(2.11741, abs=1e-5)  # sqrt(2 pi 3.5 / 4.905)
    t, c = _series(p, p.end_time_s + 1.0)
    dt = t[1] - t[0]
    v_y = _cumtrapz(c["a_lateral_m_per_s2"], dt)
    y = _cumtrapz(v_y, dt)
    # trapezoid: at each of the (up to 4) slope kinks of a_y the velocity picks up an error ~ A w dt^2 / 8 =
    # 1.8e-6 m/s, which grows linearly in y over the remaining ~5 s: < 4e-5 m in all
    assert np.max(np.abs(y - c["lateral_offset_m"])) < 4e-5
    assert abs(v_y[-1]) < 1e-5
    assert np.max(np.abs(c["a_lateral_m_per_s2"])) == pytest.approx(abs(a), rel=1e-5)
    t_first = 0.5 + p.lane_change_duration_s
    assert sample(p, t_first).lateral_offset_m == pytest.approx(y_off, rel=1e-12)
    expected_end = 0.0 if kind is ManoeuvreKind.DOUBLE_LANE_CHANGE else y_off
    assert c["lateral_offset_m"][-1] == pytest.approx(expected_end, abs=1e-12)
    assert np.all(c["speed_m_per_s"] == V60) and np.all(c["a_longitudinal_m_per_s2"] == 0.0)


BAD = [
    ({"kind": 5}, "kind = 5 is not allowed: must be one of 0 (CONSTANT_SPEED)"),
    ({"initial_speed_m_per_s": -1.0}, "initial_speed_m_per_s = -1.0 m/s is not allowed: must be in [0.0, 100.0]"),
    ({"initial_speed_m_per_s": math.nan}, "initial_speed_m_per_s = nan m/s is not allowed"),
    ({"deceleration_m_per_s2": 0.0}, "deceleration_m_per_s2 = 0.0 m/s^2 is not allowed: must be in (0, 50.0]"),
    ({"ramp_time_s": -0.1}, "ramp_time_s = -0.1 s is not allowed: must be >= 0 and finite"),
    ({"start_time_s": math.inf}, "start_time_s = inf s is not allowed: must be >= 0 and finite"),
    ({"kind": 2, "lateral_acceleration_m_per_s2": 0.0},
     "lateral_acceleration_m_per_s2 = 0.0 m/s^2 is not allowed: must be nonzero for CORNERING"),
    ({"kind": 3, "lateral_acceleration_m_per_s2": 2.0, "lane_offset_m": -3.5},
     "lane_offset_m = -3.5 m is not allowed: must be nonzero, with the sign of the lateral acceleration 2.0 m/s^2"),
    ({"lateral_acceleration_m_per_s2": 60.0}, "lateral_acceleration_m_per_s2 = 60.0 m/s^2 is not allowed"),
]


@pytest.mark.parametrize("kwargs, message", BAD, ids=[next(iter(k)) + str(i) for i, (k, _) in enumerate(BAD)])
def test_bad_parameters_are_named(kwargs, message):
    with pytest.raises(ParameterError) as info:
        ManoeuvreParams(**kwargs)
    assert message in str(info.value)


def test_bad_time():
    with pytest.raises(ParameterError, match=r"t_s = -1.0 s is not allowed"):
        sample(ManoeuvreParams(), -1.0)
