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

from cargo_cosim.fmi.runtime import CargoSlave, declare
from cargo_cosim.physics.errors import ParameterError
from cargo_cosim.physics.manoeuvre import ManoeuvreParams, sample


class DrivingManoeuvre(CargoSlave):
    """Longitudinal and lateral acceleration, speed and distance of a driving manoeuvre (braking, cornering, ...)."""

    description = ("Driving manoeuvre: longitudinal and lateral vehicle acceleration, speed and distance for "
                   "constant speed, braking to standstill, steady cornering and (double) lane changes.")
    default_experiment = DefaultExperiment(start_time=0.0, stop_time=5.0, step_size=1e-3)
    parameters = declare.parameters(ManoeuvreParams)

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.register_parameters()
        self.a_longitudinal = 0.0
        self.a_lateral = 0.0
        self.speed = 0.0
        self.distance = 0.0
        self.lateral_offset = 0.0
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
        self._params = self.rebuild(ManoeuvreParams)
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
