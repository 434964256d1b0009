"""BouncingBall: a ball dropped from h = 1 m that bounces with restitution e, after the Modelica Reference FMU
BouncingBall (h, v, g, e, v_min), written for pythonfmu3's co-simulation interface.

Between bounces the fall is integrated in closed form, h(s) = h + v s - g s^2 / 2 and v(s) = v - g s (g > 0
downwards, SI units); the bounce is the event h = 0, located inside the step at s = (v + sqrt(v^2 + 2 g h)) / g,
where v becomes -e v. A rebound slower than v_min leaves the ball at rest on the ground (h = v = 0), as the
Reference FMU does. Written for cargo-cosim's cross-tool tests (tests/master/test_master_pythonfmu3.py).
"""

import math

from pythonfmu3 import Float64, Fmi3Causality, Fmi3Initial, Fmi3Slave, Fmi3Variability, Unit


class BouncingBall(Fmi3Slave):
    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.description = "a ball bouncing on the ground with restitution e, the bounce located inside the step"
        self.time = 0.0
        self.h = 1.0
        self.v = 0.0
        self.g = 9.81
        self.e = 0.7
        self.v_min = 0.1
        self.register_units([Unit("m", m=1), Unit("m/s", m=1, s=-1), Unit("m/s2", m=1, s=-2)])
        self.register_variable(Float64("time", causality=Fmi3Causality.independent,
                                       variability=Fmi3Variability.continuous, description="simulation time"))
        self.register_variable(Float64("h", causality=Fmi3Causality.output, variability=Fmi3Variability.continuous,
                                       initial=Fmi3Initial.exact, unit="m", description="height of the ball"))
        self.register_variable(Float64("v", causality=Fmi3Causality.output, variability=Fmi3Variability.continuous,
                                       initial=Fmi3Initial.exact, unit="m/s", description="velocity, up positive"))
        self.register_variable(Float64("g", causality=Fmi3Causality.parameter, variability=Fmi3Variability.fixed,
                                       unit="m/s2", description="gravity acceleration, downwards"))
        self.register_variable(Float64("e", causality=Fmi3Causality.parameter, variability=Fmi3Variability.fixed,
                                       description="coefficient of restitution"))
        self.register_variable(Float64("v_min", causality=Fmi3Causality.parameter,
                                       variability=Fmi3Variability.fixed, unit="m/s",
                                       description="slowest rebound; a slower one leaves the ball at rest"))

    def do_step(self, current_time, step_size):
        remaining_s = step_size
        while remaining_s > 0.0 and not (self.h == 0.0 and self.v == 0.0):
            to_ground_s = (self.v + math.sqrt(self.v * self.v + 2.0 * self.g * self.h)) / self.g
            if to_ground_s > remaining_s:
                self.h += self.v * remaining_s - 0.5 * self.g * remaining_s * remaining_s
                self.v -= self.g * remaining_s
                break
            remaining_s -= to_ground_s
            self.h = 0.0
            self.v = -self.e * (self.v - self.g * to_ground_s)
            if self.v < self.v_min:
                self.v = 0.0
        self.time = current_time + step_size
        return True
