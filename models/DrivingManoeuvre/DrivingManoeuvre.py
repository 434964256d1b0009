"""DrivingManoeuvre FMU (SSP component ``manoeuvre``): the vehicle's longitudinal and lateral acceleration.

    manoeuvre 0, constant speed:      a_x = a_y = 0
    manoeuvre 1, braking:             a_x ramps 0 -> -deceleration over ramp_time, held until standstill (v = 0)
    manoeuvre 2, steady cornering:    a_y ramps 0 -> lateral_acceleration over ramp_time, held
    manoeuvre 3, lane change:         a_y = A sin(2 pi tau / T), T = sqrt(2 pi lane_offset / A), one period
    manoeuvre 4, double lane change:  a lane change out, hold_time straight, a lane change back

X forward, Y left (a_longitudinal < 0 is braking, a_lateral > 0 a left turn), tau = t - manoeuvre_start; EN 12195-1
road-transport coefficients: braking c_x = 0.8 g, cornering c_y = 0.5 g. Every output is a closed-form function of
the absolute time, so it does not depend on the communication step. Physics: ``cargo_cosim.physics.manoeuvre``.
"""

from pythonfmu import DefaultExperiment

from cargo_cosim.fmi.runtime import CargoSlave
from cargo_cosim.physics.errors import ParameterError
from cargo_cosim.physics.manoeuvre import ManoeuvreKind, ManoeuvreParams, sample


class DrivingManoeuvre(CargoSlave):
    """Longitudinal and lateral acceleration, speed and distance of a driving manoeuvre (braking, cornering, ...)."""

    description = ("Driving manoeuvre: longitudinal and lateral vehicle acceleration, speed and distance for "
                   "constant speed, braking to standstill, steady cornering and (double) lane changes.")
    default_experiment = DefaultExperiment(start_time=0.0, stop_time=5.0, step_size=1e-3)
    physics_names = {"kind": "manoeuvre", "initial_speed_m_per_s": "initial_speed",
                     "start_time_s": "manoeuvre_start", "deceleration_m_per_s2": "deceleration",
                     "lateral_acceleration_m_per_s2": "lateral_acceleration", "ramp_time_s": "ramp_time",
                     "lane_offset_m": "lane_offset", "hold_time_s": "hold_time"}

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        defaults = ManoeuvreParams()
        self.manoeuvre = int(defaults.kind)
        self.initial_speed = defaults.initial_speed_m_per_s
        self.manoeuvre_start = defaults.start_time_s
        self.deceleration = defaults.deceleration_m_per_s2
        self.lateral_acceleration = defaults.lateral_acceleration_m_per_s2
        self.ramp_time = defaults.ramp_time_s
        self.lane_offset = defaults.lane_offset_m
        self.hold_time = defaults.hold_time_s
        self.a_longitudinal = 0.0
        self.a_lateral = 0.0
        self.speed = 0.0
        self.distance = 0.0
        self.lateral_offset = 0.0
        kinds = ", ".join(f"{k.value} {k.name.lower().replace('_', ' ')}" for k in ManoeuvreKind)
        self.integer_parameter("manoeuvre", f"Manoeuvre: {kinds}.", min=0, max=len(ManoeuvreKind) - 1)
        p = self.real_parameter
        p("initial_speed", "m/s", "Vehicle speed before the manoeuvre (default 60 km/h).", min=0.0, max=100.0,
          nominal=10.0)
        p("manoeuvre_start", "s", "Time at which the manoeuvre starts.", min=0.0, max=1e6)
        p("deceleration", "m/s2", "Braking deceleration, positive (manoeuvre 1; default 0.8 g, EN 12195-1 c_x).",
          min=1e-6, max=50.0)
        p("lateral_acceleration", "m/s2", "Cornering acceleration or peak lane-change acceleration, positive to "
          "the left (manoeuvres 2-4; default 0.5 g, EN 12195-1 c_y).", min=-50.0, max=50.0)
        p("ramp_time", "s", "Build-up time of the braking deceleration and of the cornering acceleration.",
          min=0.0, max=1e3)
        p("lane_offset", "m", "Lateral offset of a lane change, same sign as lateral_acceleration (manoeuvres 3-4).",
          min=-100.0, max=100.0)
        p("hold_time", "s", "Straight run in the other lane between the two lane changes (manoeuvre 4).",
          min=0.0, max=1e3)
        o = self.real_output
        # the outputs are closed-form functions of the start time (module doc): braking (manoeuvre 1) shapes the
        # longitudinal ones, cornering and the lane changes (2-4) the lateral ones; tau = t - manoeuvre_start
        along = ("manoeuvre", "manoeuvre_start", "initial_speed", "deceleration", "ramp_time")
        across = ("manoeuvre", "manoeuvre_start", "lateral_acceleration", "lane_offset", "hold_time")
        o("a_longitudinal", "m/s2", "Vehicle acceleration along its heading, negative while braking.",
          depends_on=(), initial_depends_on=along, nominal=1.0)
        o("a_lateral", "m/s2", "Vehicle acceleration to its left, positive in a left turn.", depends_on=(),
          initial_depends_on=across + ("ramp_time",), nominal=1.0)  # the cornering ramp
        o("speed", "m/s", "Vehicle speed along its path.", depends_on=(), initial_depends_on=along, nominal=10.0,
          min=0.0)
        o("distance", "m", "Distance travelled along the path since t = 0.", depends_on=(), initial_depends_on=along,
          nominal=10.0)
        o("lateral_offset", "m", "Lateral displacement of a lane change from the original lane, positive left.",
          depends_on=(), initial_depends_on=across)  # lane changes only
        self._params = None
        self._t_s = 0.0

    def setup(self):
        self._params = ManoeuvreParams(
            ManoeuvreKind(int(self.manoeuvre)), self.initial_speed, self.manoeuvre_start, self.deceleration,
            self.lateral_acceleration, self.ramp_time, self.lane_offset, self.hold_time)
        if self.start_time_s < 0.0:
            raise ParameterError("startTime", self.start_time_s, ">= 0 (the manoeuvre's time starts at t = 0)", "s")
        self._t_s = self.start_time_s

    def step(self, t_s, dt_s):
        self._t_s = t_s + dt_s

    def update_outputs(self, group=""):
        s = sample(self._params, self._t_s)
        self.a_longitudinal, self.a_lateral = s.a_longitudinal_m_per_s2, s.a_lateral_m_per_s2
        self.speed, self.distance, self.lateral_offset = s.speed_m_per_s, s.distance_m, s.lateral_offset_m

    def model_state(self):
        return {"t_s": self._t_s}

    def restore_model_state(self, state):
        self._t_s = state["t_s"]
