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

from cargo_cosim.fmi.runtime import CargoSlave
from cargo_cosim.physics.errors import ParameterError
from cargo_cosim.physics.road import (
    PAPER_SINE_AMPLITUDE_M,
    PAPER_SINE_FREQUENCY_HZ,
    PAPER_SPEED_M_PER_S,
    FilteredWhiteNoiseRoad,
    HarmonicRoad,
    Iso8608Spectrum,
    SineRoad,
)

PROFILE_SINE, PROFILE_HARMONIC, PROFILE_NOISE = 0, 1, 2


class RoadProfile(CargoSlave):
    """Road elevation z, its rate dz and the travelled distance, for a sine or an ISO 8608 road."""

    description = ("Road profile under the tire: sine (Eq. 15) or ISO 8608 class A-H road by harmonic "
                   "superposition or filtered white noise; outputs elevation, its rate and distance.")
    default_experiment = DefaultExperiment(start_time=0.0, stop_time=20.0, step_size=1e-3)
    physics_names = {"amplitude_m": "amplitude", "wavelength_m": "wavelength", "speed_m_per_s": "speed",
                     "n_min_cycles_per_m": "n_min", "n_max_cycles_per_m": "n_max", "gd_n0_m3": "roughness"}

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.profile = PROFILE_SINE
        self.amplitude = PAPER_SINE_AMPLITUDE_M
        self.speed = PAPER_SPEED_M_PER_S
        self.wavelength = PAPER_SPEED_M_PER_S / PAPER_SINE_FREQUENCY_HZ
        self.road_class = 5
        self.roughness = 0.0
        self.seed = 0
        self.n_min = 0.011
        self.n_max = 2.83
        self.harmonics = 200
        self.fade_in = 20.0
        self.z = 0.0
        self.dz = 0.0
        self.distance = 0.0
        self.integer_parameter("profile", "Road generator: 0 sine (Eq. 15), 1 ISO 8608 harmonic superposition, "
                               "2 ISO 8608 filtered white noise.", min=0, max=2)
        self.real_parameter("amplitude", "m", "Amplitude B0 of the sine road (profile 0).", min=0.0, max=1.0)
        self.real_parameter("wavelength", "m", "Wavelength of the sine road (profile 0); the default gives 0.33 Hz "
                            "at the default speed.", min=1e-3, max=1e5)
        self.real_parameter("speed", "m/s", "Vehicle speed over the road (default 60 km/h).", min=1e-3, max=100.0,
                            nominal=10.0)
        self.integer_parameter("road_class", "ISO 8608 road class 1..8 = A..H (profiles 1 and 2).", min=1, max=8)
        self.real_parameter("roughness", "m3", "Displacement PSD Gd(n0) at n0 = 0.1 cycles/m; 0 selects the "
                            "geometric mean of road_class.", min=0.0, max=1.0, nominal=1e-3)
        self.integer_parameter("seed", "Seed of the random phases (profile 1) or of the white noise (profile 2).",
                               min=0, max=2**31 - 1)
        self.real_parameter("n_min", "1/m", "Lowest spatial frequency of the harmonic band (profile 1); also the "
                            "cut-off n00 of the filtered noise (profile 2).", min=1e-4, max=100.0)
        self.real_parameter("n_max", "1/m", "Highest spatial frequency of the harmonic band (profile 1).",
                            min=1e-4, max=100.0)
        self.integer_parameter("harmonics", "Number of harmonics of the superposition (profile 1).",
                               min=1, max=100000)
        self.real_parameter("fade_in", "m", "Length of the raised-cosine fade-in of the harmonic road (profile 1) "
                            "from x = 0, so that a vehicle at rest on z = 0 does not start with a step; 0 = none.",
                            min=0.0, max=1e5, nominal=10.0)
        # at the start time the road is a function of every parameter (each profile of its own; seed and
        # spectrum of the noise, the sine's amplitude and wavelength, ...); distance = speed * t_start only
        everything = ("profile", "amplitude", "wavelength", "speed", "road_class", "roughness", "seed", "n_min",
                      "n_max", "harmonics", "fade_in")
        self.real_output("z", "m", "Road elevation under the tire, positive up.", depends_on=(),
                         initial_depends_on=everything, nominal=1e-3)
        self.real_output("dz", "m/s", "Rate of change of the road elevation under the tire.", depends_on=(),
                         initial_depends_on=everything, nominal=1e-2)
        self.real_output("distance", "m", "Distance travelled since t = 0, speed times time.", depends_on=(),
                         initial_depends_on=("speed",))
        self._road = None
        self._t_s = 0.0

    def setup(self):
        if self.profile == PROFILE_SINE:
            self._road = SineRoad(amplitude_m=self.amplitude, wavelength_m=self.wavelength, speed_m_per_s=self.speed)
        else:
            spectrum = (Iso8608Spectrum(gd_n0_m3=self.roughness) if self.roughness > 0.0
                        else Iso8608Spectrum.from_class(int(self.road_class)))
            if self.profile == PROFILE_HARMONIC:
                if not self.n_min < self.n_max:
                    raise ParameterError("n_min", self.n_min, f"< n_max = {self.n_max!r} (a band n_min < n_max)",
                                         "1/m")
                self._road = HarmonicRoad(spectrum, n_min_cycles_per_m=self.n_min, n_max_cycles_per_m=self.n_max,
                                          harmonics=int(self.harmonics), seed=int(self.seed),
                                          fade_in_m=self.fade_in)
            else:
                self._road = FilteredWhiteNoiseRoad(spectrum, speed_m_per_s=self.speed,
                                                    n00_cycles_per_m=self.n_min, seed=int(self.seed))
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
