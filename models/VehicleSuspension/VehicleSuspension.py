"""VehicleSuspension FMU (SSP component ``vehicle``): quarter vehicle, paper Eq. 13 rows 1-2.

    m1 z1'' = k1 (z_road - z1) + c1 (dz_road - z1') - k2 (z1 - z2) - c2 (z1' - z2')
    m2 z2'' = k2 (z1 - z2) + c2 (z1' - z2') - k_g z2 - c_g z2' + F_cargo

state x = [z1, z1', z2, z2'] (tire, platform; perturbations about static equilibrium, + up). Linear: each step is
the exact zero-order-hold solution x(t+h) = Ad x(t) + Bd u (Ad, Bd = expm of the augmented state space, computed
once per step size by ``physics.suspension.QuarterVehicle``), so the result does not depend on the
communication step beyond the input hold. ``a_platform = C_a x + D_a u`` (direct feedthrough of F_cargo only:
D_a = [0, 0, 1/m2], the road acts on the tire mass).
"""

import math

import numpy as np
from pythonfmu import DefaultExperiment

from cargo_cosim.fmi.runtime import CargoSlave
from cargo_cosim.physics.suspension import QuarterVehicle, QuarterVehicleParams


class VehicleSuspension(CargoSlave):
    """Quarter vehicle (tire m1 on k1/c1, platform m2 on k2/c2) driven by the road and by the cargo's force."""

    description = ("Quarter vehicle of Eq. 13 rows 1-2: tire and platform masses on tire and suspension springs, "
                   "driven by the road and the securing force; exact zero-order-hold step.")
    default_experiment = DefaultExperiment(start_time=0.0, stop_time=20.0, step_size=1e-3)
    physics_names = {"m_tire_kg": "m_tire", "k_tire_N_per_m": "k_tire", "c_tire_Ns_per_m": "c_tire",
                     "m_platform_kg": "m_platform", "k_suspension_N_per_m": "k_suspension",
                     "c_suspension_Ns_per_m": "c_suspension", "k_ground_N_per_m": "k_ground",
                     "c_ground_Ns_per_m": "c_ground", "u": "z_road, dz_road, F_cargo"}

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        defaults = QuarterVehicleParams()
        self.m_tire = defaults.m_tire_kg
        self.k_tire = defaults.k_tire_N_per_m
        self.c_tire = defaults.c_tire_Ns_per_m
        self.m_platform = defaults.m_platform_kg
        self.k_suspension = defaults.k_suspension_N_per_m
        self.c_suspension = defaults.c_suspension_Ns_per_m
        self.k_ground = defaults.k_ground_N_per_m
        self.c_ground = defaults.c_ground_Ns_per_m
        self.z_road = 0.0
        self.dz_road = 0.0
        self.F_cargo = 0.0
        self.z_tire = 0.0
        self.z_platform = 0.0
        self.v_platform = 0.0
        self.a_platform = 0.0
        self.real_parameter("m_tire", "kg", "Unsprung (tire and axle) mass m1.", min=1e-3, max=1e5, nominal=30.0)
        self.real_parameter("k_tire", "N/m", "Vertical tire stiffness k1.", min=1e-3, max=1e10, nominal=4e5)
        self.real_parameter("c_tire", "N.s/m", "Vertical tire damping c1 (the paper gives none).", min=0.0, max=1e8)
        self.real_parameter("m_platform", "kg", "Sprung (platform) mass m2.", min=1e-3, max=1e6, nominal=4e3)
        self.real_parameter("k_suspension", "N/m", "Suspension stiffness k2.", min=1e-3, max=1e10, nominal=2.65e5)
        self.real_parameter("c_suspension", "N.s/m", "Suspension damping c2.", min=0.0, max=1e8, nominal=4.2e3)
        self.real_parameter("k_ground", "N/m", "Platform-to-ground stiffness: 0 for a real vehicle, k3 for the "
                            "paper's literal Eq. 13.", min=0.0, max=1e10)
        self.real_parameter("c_ground", "N.s/m", "Platform-to-ground damping: 0 for a real vehicle, c3 for the "
                            "paper's literal Eq. 13.", min=0.0, max=1e8)
        self.real_input("z_road", "m", "Road elevation under the tire, positive up.", nominal=1e-3)
        self.real_input("dz_road", "m/s", "Rate of change of the road elevation under the tire.", nominal=1e-2)
        self.real_input("F_cargo", "N", "Force of the securing system on the platform, positive up.", nominal=1e3)
        # dependencies as the C vehicle declares them: the state starts at the static equilibrium (x = 0), and
        # a_platform = C_a x + F_cargo / m_platform (the road acts on the tire mass only: D_a has no road terms)
        self.real_output("z_tire", "m", "Tire (unsprung mass) displacement, positive up.", depends_on=(),
                         initial_depends_on=(), nominal=1e-3)
        self.real_output("z_platform", "m", "Platform (sprung mass) displacement, positive up.", depends_on=(),
                         initial_depends_on=(), nominal=1e-3)
        self.real_output("v_platform", "m/s", "Platform vertical velocity, positive up.", depends_on=(),
                         initial_depends_on=(), nominal=1e-2)
        self.real_output("a_platform", "m/s2", "Platform vertical acceleration, positive up.",
                         depends_on=("F_cargo",), initial_depends_on=("m_platform", "F_cargo"), nominal=1e-1)
        self._vehicle = None
        self._x = (0.0, 0.0, 0.0, 0.0)  # [z1, z1', z2, z2'] (floats: the step is scalar arithmetic)
        self._phi = None  # [Ad Bd] row by row, 28 floats
        self._dt = None

    def setup(self):
        params = QuarterVehicleParams(
            m_tire_kg=self.m_tire, k_tire_N_per_m=self.k_tire, c_tire_Ns_per_m=self.c_tire,
            m_platform_kg=self.m_platform, k_suspension_N_per_m=self.k_suspension,
            c_suspension_Ns_per_m=self.c_suspension, k_ground_N_per_m=self.k_ground, c_ground_Ns_per_m=self.c_ground)
        self._vehicle = QuarterVehicle(params)
        _, _, c, d = self._vehicle.state_space()
        self._c_accel = [float(v) for v in c[5]]  # output row 5: a_platform
        self._d_accel = [float(v) for v in d[5]]
        self._x = (0.0, 0.0, 0.0, 0.0)  # static equilibrium (perturbation variables)
        self._dt = None

    def step(self, t_s, dt_s):
        if dt_s != self._dt:
            # physics caches (Ad, Bd) per step size, so a master whose t_(k+1) - t_k jitters by an ulp costs no
            # new matrix exponential
            ad, bd = self._vehicle.discrete_matrices(dt_s)
            self._phi, self._dt = tuple(float(v) for v in np.hstack([ad, bd]).ravel()), dt_s
        # x(t+h) = [Ad Bd] [x; u] written out: 28 products in floats cost half of numpy's 4x7 dot and its copies
        p = self._phi
        a, b, c, d = self._x
        e, f, g = self.z_road, self.dz_road, self.F_cargo
        self._x = (p[0] * a + p[1] * b + p[2] * c + p[3] * d + p[4] * e + p[5] * f + p[6] * g,
                   p[7] * a + p[8] * b + p[9] * c + p[10] * d + p[11] * e + p[12] * f + p[13] * g,
                   p[14] * a + p[15] * b + p[16] * c + p[17] * d + p[18] * e + p[19] * f + p[20] * g,
                   p[21] * a + p[22] * b + p[23] * c + p[24] * d + p[25] * e + p[26] * f + p[27] * g)
        if not math.isfinite(sum(self._x)):
            raise FloatingPointError(f"the vehicle state diverged to {self._x!r}")

    def update_outputs(self, group=""):
        x1, v1, x2, v2 = self._x
        self.z_tire, self.z_platform, self.v_platform = x1, x2, v2
        c, d = self._c_accel, self._d_accel
        self.a_platform = (c[0] * x1 + c[1] * v1 + c[2] * x2 + c[3] * v2
                           + d[0] * self.z_road + d[1] * self.dz_road + d[2] * self.F_cargo)

    def model_state(self):
        return self._x

    def restore_model_state(self, state):
        self._x = tuple(float(value) for value in state)
