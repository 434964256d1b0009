"""Driving manoeuvres as closed-form acceleration profiles of time (the platform's horizontal loading, issue 7).

Sign convention (the platform frame of ``cargo6dof_params``): X forward, Y left. ``a_longitudinal`` > 0 speeds
up, braking is negative; ``a_lateral`` > 0 accelerates the vehicle to the left (a left turn). Every profile is a
function of the absolute time alone, so a co-simulation result does not depend on the communication step and the
FMU's state is the time only. ``tau = t - start_time``; before ``start_time`` every manoeuvre drives straight at
``initial_speed``.

CONSTANT_SPEED: ``a_x = a_y = 0``, ``v = v0``.

BRAKING from ``v0`` at the deceleration ``D`` down to standstill, with a linear build-up over ``t_r``
(``ramp_time``; brake systems need 0.2..0.5 s to reach full deceleration, 0 = a step)::

    a_x = -D tau / t_r            0 <= tau < t_r
    a_x = -D                      t_r <= tau < t_stop
    a_x = 0, v = 0                tau >= t_stop   (standing still: the deceleration ends at v = 0)
    v = v0 - D tau^2 / (2 t_r)  (ramp),  v = v0 - D t_r / 2 - D (tau - t_r)  (full braking)
    t_stop = v0 / D + t_r / 2   if v0 >= D t_r / 2,  else  sqrt(2 v0 t_r / D)

The EN 12195-1 longitudinal case is ``D = c_x g = 0.8 g`` (forward, road vehicles).

CORNERING (steady, at constant speed): ``a_y`` ramps linearly from 0 to ``A`` (``lateral_acceleration``, sign =
direction) over ``t_r`` and stays there (``A = v^2 / R``: at 60 km/h, 0.5 g is a radius of 56.6 m). The EN
12195-1 lateral case is ``c_y g = 0.5 g``.

LANE_CHANGE (single, at constant speed): one full period of a sine of lateral acceleration, so the lateral velocity
is zero before and after and the vehicle ends displaced by the lane offset ``Y``::

    a_y = A sin(2 pi tau / T),  y' = A T / (2 pi) (1 - cos(2 pi tau / T)),
    y = A T / (2 pi) (tau - T / (2 pi) sin(2 pi tau / T)),   0 <= tau <= T;   y(T) = A T^2 / (2 pi) = Y

with the peak lateral acceleration ``A`` given, the duration ``T = sqrt(2 pi |Y| / |A|)`` follows (Y = 3.5 m at
A = 0.5 g: T = 2.12 s, i.e. 35 m of road at 60 km/h).
``sign(A)`` = the first swerve's direction, ``sign(Y) = sign(A)``.

DOUBLE_LANE_CHANGE (ISO 3888-1-like: out, straight for ``hold_time``, back): a LANE_CHANGE to ``Y``, then a
straight run of ``hold_time`` in the other lane, then a LANE_CHANGE by ``-Y`` back to the original lane.

Units: s, m, m/s, m/s^2 (names carry them).
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field

from .declared import fmu
from .errors import ParameterError, require_in_range, require_non_negative

G_STANDARD_M_PER_S2 = 9.81  # EN 12195-1
EN12195_C_X = 0.8  # longitudinal (forward) acceleration coefficient, road transport
EN12195_C_Y = 0.5  # lateral acceleration coefficient, road transport
MAX_SPEED_M_PER_S = 100.0
MAX_ACCELERATION_M_PER_S2 = 50.0  # ~5 g: beyond any road vehicle


class ManoeuvreKind(enum.IntEnum):
    """The manoeuvre (the FMU parameter ``manoeuvre``'s integer value)."""

    CONSTANT_SPEED = 0
    BRAKING = 1
    CORNERING = 2
    LANE_CHANGE = 3
    DOUBLE_LANE_CHANGE = 4


@dataclass(frozen=True)
class ManoeuvreParams:
    """Parameters of a manoeuvre (SI; see the module docstring for the profiles).

    kind: :class:`ManoeuvreKind`. initial_speed_m_per_s: speed before the manoeuvre, in [0, 100] (60 km/h).
    start_time_s: when the manoeuvre starts, >= 0. deceleration_m_per_s2: braking deceleration D > 0 (0.8 g,
    EN 12195-1 c_x). lateral_acceleration_m_per_s2: cornering acceleration, or the lane change's peak, nonzero for
    those kinds, |A| <= 50 (0.5 g, EN 12195-1 c_y, to the left). ramp_time_s: build-up time of braking and
    cornering, >= 0 (0.2 s). lane_offset_m: lateral offset Y of a lane change, same sign as A (3.5 m).
    hold_time_s: straight run in the other lane of the double lane change, >= 0 (1 s).
    """

    kind: ManoeuvreKind = field(default=ManoeuvreKind.CONSTANT_SPEED, metadata=fmu(
        "manoeuvre", None, "Manoeuvre: " + ", ".join(f"{k.value} {k.name.lower().replace('_', ' ')}"
                                                     for k in ManoeuvreKind) + "."))
    initial_speed_m_per_s: float = field(default=16.6667, metadata=fmu(
        "initial_speed", "m/s", "Vehicle speed before the manoeuvre (default 60 km/h).", min=0.0, max=100.0,
        nominal=10.0))
    start_time_s: float = field(default=1.0, metadata=fmu(
        "manoeuvre_start", "s", "Time at which the manoeuvre starts.", min=0.0, max=1e6))
    deceleration_m_per_s2: float = field(default=EN12195_C_X * G_STANDARD_M_PER_S2, metadata=fmu(
        "deceleration", "m/s2", "Braking deceleration, positive (manoeuvre 1; default 0.8 g, EN 12195-1 c_x).",
        min=1e-6, max=50.0))
    lateral_acceleration_m_per_s2: float = field(default=EN12195_C_Y * G_STANDARD_M_PER_S2, metadata=fmu(
        "lateral_acceleration", "m/s2", "Cornering acceleration or peak lane-change acceleration, positive to the "
        "left (manoeuvres 2-4; default 0.5 g, EN 12195-1 c_y).", min=-50.0, max=50.0))
    ramp_time_s: float = field(default=0.2, metadata=fmu(
        "ramp_time", "s", "Build-up time of the braking deceleration and of the cornering acceleration.", min=0.0,
        max=1e3))
    lane_offset_m: float = field(default=3.5, metadata=fmu(
        "lane_offset", "m", "Lateral offset of a lane change, same sign as lateral_acceleration (manoeuvres 3-4).",
        min=-100.0, max=100.0))
    hold_time_s: float = field(default=1.0, metadata=fmu(
        "hold_time", "s", "Straight run in the other lane between the two lane changes (manoeuvre 4).", min=0.0,
        max=1e3))

    def __post_init__(self) -> None:
        try:
            object.__setattr__(self, "kind", ManoeuvreKind(self.kind))
        except ValueError:
            allowed = ", ".join(f"{k.value} ({k.name})" for k in ManoeuvreKind)
            raise ParameterError("kind", self.kind, f"one of {allowed}") from None
        for name, low, high, unit in (("initial_speed_m_per_s", 0.0, MAX_SPEED_M_PER_S, "m/s"),
                                      ("lateral_acceleration_m_per_s2", -MAX_ACCELERATION_M_PER_S2,
                                       MAX_ACCELERATION_M_PER_S2, "m/s^2"),
                                      ("lane_offset_m", -100.0, 100.0, "m")):
            object.__setattr__(self, name, require_in_range(name, getattr(self, name), low, high, unit))
        for name in ("start_time_s", "ramp_time_s", "hold_time_s"):
            object.__setattr__(self, name, require_non_negative(name, getattr(self, name), "s"))
        decel = float(self.deceleration_m_per_s2)
        if not 0.0 < decel <= MAX_ACCELERATION_M_PER_S2:
            raise ParameterError("deceleration_m_per_s2", self.deceleration_m_per_s2,
                                 f"in (0, {MAX_ACCELERATION_M_PER_S2}]", "m/s^2")
        object.__setattr__(self, "deceleration_m_per_s2", decel)
        lateral = self.kind in (ManoeuvreKind.CORNERING, ManoeuvreKind.LANE_CHANGE, ManoeuvreKind.DOUBLE_LANE_CHANGE)
        if lateral and self.lateral_acceleration_m_per_s2 == 0.0:
            raise ParameterError("lateral_acceleration_m_per_s2", 0.0,
                                 f"nonzero for {self.kind.name} (its sign is the direction, + left)", "m/s^2")
        if self.kind in (ManoeuvreKind.LANE_CHANGE, ManoeuvreKind.DOUBLE_LANE_CHANGE):
            if self.lane_offset_m == 0.0 or (self.lane_offset_m > 0.0) != (self.lateral_acceleration_m_per_s2 > 0.0):
                raise ParameterError("lane_offset_m", self.lane_offset_m,
                                     f"nonzero, with the sign of the lateral acceleration "
                                     f"{self.lateral_acceleration_m_per_s2!r} m/s^2 (the first swerve's direction)",
                                     "m")

    @property
    def braking_stop_time_s(self) -> float:
        """Time from the start of braking to standstill, ``t_stop`` (module docstring), s."""
        v0, d, tr = self.initial_speed_m_per_s, self.deceleration_m_per_s2, self.ramp_time_s
        if v0 >= 0.5 * d * tr:
            return v0 / d + 0.5 * tr
        return math.sqrt(2.0 * v0 * tr / d)

    @property
    def lane_change_duration_s(self) -> float:
        """Duration ``T = sqrt(2 pi |Y| / |A|)`` of one lane change, s."""
        return math.sqrt(2.0 * math.pi * abs(self.lane_offset_m) / abs(self.lateral_acceleration_m_per_s2))

    @property
    def end_time_s(self) -> float:
        """Time after which the accelerations are constant (steady state / standstill / back in lane), s."""
        p = self
        if p.kind is ManoeuvreKind.BRAKING:
            return p.start_time_s + p.braking_stop_time_s
        if p.kind is ManoeuvreKind.CORNERING:
            return p.start_time_s + p.ramp_time_s
        if p.kind is ManoeuvreKind.LANE_CHANGE:
            return p.start_time_s + p.lane_change_duration_s
        if p.kind is ManoeuvreKind.DOUBLE_LANE_CHANGE:
            return p.start_time_s + 2.0 * p.lane_change_duration_s + p.hold_time_s
        return p.start_time_s


@dataclass(frozen=True)
class ManoeuvreSample:
    """The manoeuvre at one instant: accelerations (m/s^2), speed (m/s), travelled distance and lateral offset (m)."""

    a_longitudinal_m_per_s2: float
    a_lateral_m_per_s2: float
    speed_m_per_s: float
    distance_m: float
    lateral_offset_m: float


def _braking(p: ManoeuvreParams, tau: float) -> tuple[float, float, float]:
    """(a_x, v, distance since the start of braking) at ``tau >= 0``."""
    v0, d, tr = p.initial_speed_m_per_s, p.deceleration_m_per_s2, p.ramp_time_s
    t_stop = p.braking_stop_time_s
    t = min(tau, t_stop)
    if tr > 0.0 and t < tr:
        a = -d * t / tr
        v = v0 - d * t * t / (2.0 * tr)
        s = v0 * t - d * t**3 / (6.0 * tr)
    else:
        v_r = v0 - 0.5 * d * tr
        s_r = v0 * tr - d * tr * tr / 6.0
        u = t - tr
        a = -d
        v = v_r - d * u
        s = s_r + v_r * u - 0.5 * d * u * u
    if tau >= t_stop:
        return 0.0, 0.0, s
    return a, max(v, 0.0), s


def _lane_change(a_peak: float, duration: float, tau: float) -> tuple[float, float]:
    """(a_y, y) of one lane change at ``tau`` (clamped to [0, T]: before 0 and after T the lateral velocity is 0)."""
    if tau <= 0.0:
        return 0.0, 0.0
    w = 2.0 * math.pi / duration
    if tau >= duration:
        return 0.0, a_peak * duration / w
    return a_peak * math.sin(w * tau), a_peak / w * (tau - math.sin(w * tau) / w)


def sample(params: ManoeuvreParams, t_s: float) -> ManoeuvreSample:
    """The manoeuvre's accelerations, speed, distance (from t = 0) and lateral offset at time ``t_s`` (>= 0)."""
    t = float(t_s)
    if not (t >= 0.0 and math.isfinite(t)):
        raise ParameterError("t_s", t_s, ">= 0 and finite", "s")
    p = params
    v0, t0 = p.initial_speed_m_per_s, p.start_time_s
    tau = t - t0
    if tau < 0.0 or p.kind is ManoeuvreKind.CONSTANT_SPEED:
        return ManoeuvreSample(0.0, 0.0, v0, v0 * t, 0.0)
    if p.kind is ManoeuvreKind.BRAKING:
        a_x, v, s = _braking(p, tau)
        return ManoeuvreSample(a_x, 0.0, v, v0 * t0 + s, 0.0)
    distance = v0 * t
    if p.kind is ManoeuvreKind.CORNERING:
        a_c, tr = p.lateral_acceleration_m_per_s2, p.ramp_time_s
        a_y = a_c if tr == 0.0 or tau >= tr else a_c * tau / tr
        return ManoeuvreSample(0.0, a_y, v0, distance, 0.0)
    duration = p.lane_change_duration_s
    a_y, y = _lane_change(p.lateral_acceleration_m_per_s2, duration, tau)
    if p.kind is ManoeuvreKind.DOUBLE_LANE_CHANGE:
        a_back, y_back = _lane_change(-p.lateral_acceleration_m_per_s2, duration, tau - duration - p.hold_time_s)
        a_y, y = a_y + a_back, y + y_back
    return ManoeuvreSample(0.0, a_y, v0, distance, y)


__all__ = [
    "G_STANDARD_M_PER_S2",
    "EN12195_C_X",
    "EN12195_C_Y",
    "ManoeuvreKind",
    "ManoeuvreParams",
    "ManoeuvreSample",
    "sample",
]
