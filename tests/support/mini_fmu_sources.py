"""pythonfmu sources of a tiny road/vehicle/cargo-shaped system for the master tests (built into tmp paths).

``MiniRoad``: z = amplitude sin(2 pi f t), dz its derivative (exact at the step end).
``MiniMass``: a mass m on a spring k / damper c to a base (z_base, v_base inputs), plus an external force F_ext
input; outputs x, v and the force F_base = k (x - z_base) + c (v - v_base) on the base. Semi-implicit Euler
substeps (a test model: accuracy is not what the master tests check).
``MiniGain``: y = gain * u, Integer n_out = n_in + 1, Boolean b_out = not b_in; raises in do_step once
t >= fail_at (fmi2Error), so the master's failure path can be tested on a real FMU.
"""

ROAD = '''
import math
from pythonfmu import Fmi2Slave, Fmi2Causality, Fmi2Variability, Real


class MiniRoad(Fmi2Slave):
    description = "sine road"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.amplitude = 0.0005
        self.frequency = 0.33
        self.z = 0.0
        self.dz = 0.0
        self.register_variable(Real("amplitude", causality=Fmi2Causality.parameter,
                                    variability=Fmi2Variability.tunable))
        self.register_variable(Real("frequency", causality=Fmi2Causality.parameter,
                                    variability=Fmi2Variability.tunable))
        self.register_variable(Real("z", causality=Fmi2Causality.output))
        self.register_variable(Real("dz", causality=Fmi2Causality.output))

    def exit_initialization_mode(self):
        self.dz = 2 * math.pi * self.frequency * self.amplitude

    def do_step(self, t, dt):
        w = 2 * math.pi * self.frequency
        self.z = self.amplitude * math.sin(w * (t + dt))
        self.dz = self.amplitude * w * math.cos(w * (t + dt))
        return True
'''

MASS = '''
from pythonfmu import Fmi2Slave, Fmi2Causality, Fmi2Variability, Real


class MiniMass(Fmi2Slave):
    description = "mass on a spring-damper to a moving base"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.m = 100.0
        self.k = 1.0e5
        self.c = 1.0e3
        self.z_base = 0.0
        self.v_base = 0.0
        self.F_ext = 0.0
        self.x = 0.0
        self.v = 0.0
        self.F_base = 0.0
        for name in ("m", "k", "c"):
            self.register_variable(Real(name, causality=Fmi2Causality.parameter, variability=Fmi2Variability.fixed))
        for name in ("z_base", "v_base", "F_ext"):
            self.register_variable(Real(name, causality=Fmi2Causality.input))
        for name in ("x", "v", "F_base"):
            self.register_variable(Real(name, causality=Fmi2Causality.output))

    def do_step(self, t, dt):
        n = 10
        h = dt / n
        for _ in range(n):
            f = -self.k * (self.x - self.z_base) - self.c * (self.v - self.v_base) + self.F_ext
            self.v += h * f / self.m
            self.x += h * self.v
        self.F_base = self.k * (self.x - self.z_base) + self.c * (self.v - self.v_base)
        return True
'''

GAIN = '''
from pythonfmu import Fmi2Slave, Fmi2Causality, Fmi2Variability, Real, Integer, Boolean


class MiniGain(Fmi2Slave):
    description = "gain with typed pass-throughs and a failure time"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.gain = 2.0
        self.fail_at = 1.0e9
        self.u = 0.0
        self.y = 0.0
        self.n_in = 0
        self.n_out = 0
        self.b_in = False
        self.b_out = False
        self.register_variable(Real("gain", causality=Fmi2Causality.parameter, variability=Fmi2Variability.fixed))
        self.register_variable(Real("fail_at", causality=Fmi2Causality.parameter, variability=Fmi2Variability.fixed))
        self.register_variable(Real("u", causality=Fmi2Causality.input))
        self.register_variable(Real("y", causality=Fmi2Causality.output))
        self.register_variable(Integer("n_in", causality=Fmi2Causality.input, variability=Fmi2Variability.discrete))
        self.register_variable(Integer("n_out", causality=Fmi2Causality.output, variability=Fmi2Variability.discrete))
        self.register_variable(Boolean("b_in", causality=Fmi2Causality.input, variability=Fmi2Variability.discrete))
        self.register_variable(Boolean("b_out", causality=Fmi2Causality.output, variability=Fmi2Variability.discrete))

    def do_step(self, t, dt):
        if t >= self.fail_at - 1e-12:
            raise RuntimeError("MiniGain: asked to fail")
        self.y = self.gain * self.u
        self.n_out = self.n_in + 1
        self.b_out = not self.b_in
        return True
'''

SOURCES = {"MiniRoad": ROAD, "MiniMass": MASS, "MiniGain": GAIN}
