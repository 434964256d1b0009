"""Test model of the FMU authoring layer: a first-order lag with optional seeded noise.

    tau dy/dt = k u - y   =>   y(t + h) = k u + (y(t) - k u) exp(-h / tau)   (exact for u held over the step)

plus, if ``noise`` > 0, a seeded Gaussian term ``noise * w_k`` added to the output ``y_noisy`` every step. The
RNG state and the step counter live outside the registered variables, so a state round trip must save them.
"""

import math

import numpy as np
from pythonfmu import DefaultExperiment

from cargo_cosim.fmi.runtime import CargoSlave
from cargo_cosim.physics.errors import ParameterError


class FirstOrderLag(CargoSlave):
    """First-order lag tau dy/dt = k u - y (exact step) with seeded output noise, for the authoring-layer tests."""

    description = "First-order lag tau dy/dt = k u - y with seeded output noise (authoring-layer test model)."
    default_experiment = DefaultExperiment(start_time=0.0, stop_time=1.0, step_size=0.01)

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.tau = 0.1
        self.k = 2.0
        self.noise = 0.0
        self.seed = 0
        self.u = 0.0
        self.y = 0.0
        self.y_noisy = 0.0
        self.steps = 0.0
        self.real_parameter("tau", "s", "Time constant of the lag.", min=1e-6, max=1e6)
        self.real_parameter("k", "1", "Static gain from the input to the output.", min=-1e3, max=1e3, tunable=True)
        self.real_parameter("noise", "m", "Standard deviation of the noise added to y_noisy.", min=0.0, max=1.0)
        self.integer_parameter("seed", "Seed of the noise generator.", min=0, max=2**31 - 1)
        self.real_input("u", "m", "Input of the lag, held constant over each communication step.")
        self.real_output("y", "m", "Output of the lag.", depends_on=())
        self.real_output("y_noisy", "m", "Output of the lag plus seeded Gaussian noise.", depends_on=())
        self.real_output("steps", "1", "Number of steps taken since initialization.", depends_on=())
        self._rng = None

    def setup(self):
        if self.seed < 0:
            raise ParameterError("seed", self.seed, ">= 0")
        self._rng = np.random.default_rng(self.seed)
        self.y_noisy = self.y

    def step(self, t_s, dt_s):
        target = self.k * self.u
        self.y = target + (self.y - target) * math.exp(-dt_s / self.tau)
        self.y_noisy = self.y + (self.noise * float(self._rng.standard_normal()) if self.noise > 0.0 else 0.0)
        self.steps += 1.0

    def model_state(self):
        return self._rng.bit_generator.state if self._rng is not None else None

    def restore_model_state(self, state):
        if state is None:
            self._rng = None
        else:
            self._rng = np.random.default_rng()
            self._rng.bit_generator.state = state
