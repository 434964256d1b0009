"""RoadProfile FMU (SSP component ``road``): road elevation under the tire, three generators.

    profile 0, sine (Eq. 15):           z(t) = B0 sin(2 pi v t / lambda)
    profile 1, ISO 8608 harmonics:      z(t) = sum_k A_k cos(2 pi n_k x + phi_k),  x = v t
    profile 2, ISO 8608 filtered noise: dz/dt = -2 pi n00 v z + 2 pi n0 sqrt(Gd(n0) v) w(t)  (own 1 ms grid)

with Gd(n0) = ``roughness`` or, if 0, the geometric mean of ``road_class`` (1..8 = A..H). Time is the absolute
simulation time; all three are functions of time alone (the noise road on its internal grid, linear in between),
so the outputs do not depend on the communication step. The harmonic road's z(0) is not 0 (about 5 cm for class E):
``fade_in`` (default 20 m, 1.2 s at 60 km/h) ramps it in with a raised cosine so the vehicle, at rest on z = 0 at
t = 0, is not hit by a step; the filtered noise starts at z = 0 by itself. Physics: ``cargo_cosim.physics.road``.
"""

import math

from pythonfmu import DefaultExperiment

from cargo_cosim.fmi.runtime import CargoSlave, declare
from cargo_cosim.physics.errors import ParameterError
from cargo_cosim.physics.road import FilteredWhiteNoiseRoad
from cargo_cosim.physics.road_profile import RoadGenerator, RoadProfileParams, make_road

# plain ints for the per-output branch: looking an IntEnum member up costs more than the comparison itself
PROFILE_SINE, PROFILE_HARMONIC = int(RoadGenerator.SINE), int(RoadGenerator.HARMONIC)


class RoadProfile(CargoSlave):
    """Road elevation z, its rate dz and the travelled distance, for a sine or an ISO 8608 road."""

    description = ("Road profile under the tire: sine (Eq. 15) or ISO 8608 class A-H road by harmonic "
                   "superposition or filtered white noise; outputs elevation, its rate and distance.")
    default_experiment = DefaultExperiment(start_time=0.0, stop_time=20.0, step_size=1e-3)
    parameters = declare.parameters(RoadProfileParams)

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.register_parameters()
        self.z = 0.0
        self.dz = 0.0
        self.distance = 0.0
        # at the start time the road is a function of every parameter (each profile of its own; seed and
        # spectrum of the noise, the sine's amplitude and wavelength, ...); distance = speed * t_start only
        everything = self.parameters.names()
        self.real_output("z", "m", "Road elevation under the tire, positive up.", depends_on=(),
                         initial_depends_on=everything, nominal=1e-3)
        self.real_output("dz", "m/s", "Rate of change of the road elevation under the tire.", depends_on=(),
                         initial_depends_on=everything, nominal=1e-2)
        self.real_output("distance", "m", "Distance travelled since t = 0, speed times time.", depends_on=(),
                         initial_depends_on=("speed",))
        self._road = None
        self._t_s = 0.0

    def setup(self):
        params = self.rebuild(RoadProfileParams)
        if params.profile == RoadGenerator.HARMONIC and not self.n_min < self.n_max:
            raise ParameterError("n_min", self.n_min, f"< n_max = {self.n_max!r} (a band n_min < n_max)", "1/m")
        self._road = make_road(params)
        if self.start_time_s < 0.0:
            raise ParameterError("startTime", self.start_time_s, ">= 0 (the road starts at t = 0)", "s")
        self._t_s = self.start_time_s

    def step(self, t_s, dt_s):
        self._t_s = t_s + dt_s

    def update_outputs(self, group=""):
        t = self._t_s
        if self.profile == PROFILE_SINE:
            # Eq. 15 with the physics' B0 and omega, in scalar math (SineRoad.z_m works on arrays: 4x slower)
            road = self._road
            phase = road.omega_rad_per_s * t
            self.z = road.amplitude_m * math.sin(phase)
            self.dz = road.amplitude_m * road.omega_rad_per_s * math.cos(phase)
        elif self.profile == PROFILE_HARMONIC:
            z, slope = self._road.evaluate(self.speed * t)
            self.z, self.dz = float(z), float(slope) * self.speed
        else:
            self.z, self.dz = self._road.value_at(t)
        self.distance = self.speed * t

    def model_state(self):
        noise = self._road.get_state() if isinstance(self._road, FilteredWhiteNoiseRoad) else None
        return {"t_s": self._t_s, "noise": noise}

    def restore_model_state(self, state):
        self._t_s = state["t_s"]
        if state["noise"] is not None and isinstance(self._road, FilteredWhiteNoiseRoad):
            self._road.set_state(state["noise"])
