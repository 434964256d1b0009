"""CargoSecuring FMU (SSP component ``cargo``): the cargo's vertical motion on six ropes, paper Eq. 13 row 3.

    m3 z3'' = F_securing(z3 - z_platform, z3' - v_platform)                                   [N]
    EQUIVALENT (stiffness_model 0): F = -(k3 z_rel + c3 v_rel)               (Table 3 k3, c3)
    ROPES      (stiffness_model 1): F = -(sum T_i u_iz - sum T0 u_iz0) - c3 v_rel,
                                    T_i = max(0, T0 + EA/L_i0 (L_i - L_i0))   (Eq. 5-7, 10)

Outputs: F_platform = -F (reaction on the platform, + up), the six rope tensions and lengths at the displaced
pose, tension_max, utilization = tension_max / S_p (Eq. 11), kinetic energy m3 v^2 / 2 (Eq. 27), slack (some
T_i = 0) and overload (some T_i > S_p). Calculated parameters: pretension T0 = E A eps0 (Eq. 10), strength S_p
(Eq. 11), EN 12195-1 required tension (Eq. 12 at the corner-rope angle gamma_1) and the ropes' vertical
stiffness K_zz. Physics: ``cargo_cosim.physics.cargo_vertical`` (EQUIVALENT exact, ROPES on fixed RK4
substeps <= 0.5 ms, both independent of the communication step beyond the input hold).
"""

import math

from pythonfmu import DefaultExperiment

from cargo_cosim.fmi.runtime import CargoSlave
from cargo_cosim.physics.cargo_vertical import (
    CargoVertical,
    CargoVerticalParams,
    PlatformMotion,
    StiffnessModel,
    rope_extremes,
)
from cargo_cosim.physics.en12195 import en12195_required_tension_N
from cargo_cosim.physics.ropes import RopeParams, strength_N, vertical_stiffness_N_per_m
from cargo_cosim.physics.securing_geometry import SecuringGeometry, default_geometry, rope_angles_to_platform_rad

N_ROPES = 6
MIDDLE_ROPES = (2, 5)  # anchored straight across (no gap_x offset), physics.securing_geometry
ROPES = "ropes"  # output group: tensions, lengths, tension_max, utilization, slack, overload
TENSIONS = tuple(f"tension_{i}" for i in range(1, N_ROPES + 1))
LENGTHS = tuple(f"length_{i}" for i in range(1, N_ROPES + 1))


class CargoSecuring(CargoSlave):
    """Cargo mass on the six pretensioned tension-only ropes of the 6-SPS securing system, driven by the platform."""

    description = ("Cargo secured by six pretensioned ropes (6-SPS, Eq. 1-13): vertical cargo motion, rope "
                   "tensions and lengths, utilization against the rope strength, force on the platform.")
    default_experiment = DefaultExperiment(start_time=0.0, stop_time=20.0, step_size=1e-3)
    physics_names = {"m_cargo_kg": "m_cargo", "k_securing_N_per_m": "k_securing",
                     "c_securing_Ns_per_m": "c_securing", "cargo_length_m": "cargo_length",
                     "cargo_width_m": "cargo_width", "cargo_height_m": "cargo_height", "gap_x_m": "gap_x",
                     "gap_y_m": "gap_y", "E_Pa": "E_rope", "A_m2": "A_rope", "nominal_load_kg": "nominal_load",
                     "gamma_rad": "gamma_1 (from the geometry)"}

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        defaults, geometry, rope = CargoVerticalParams(), default_geometry(), RopeParams()
        self.m_cargo = defaults.m_cargo_kg
        self.stiffness_model = int(defaults.stiffness_model)
        self.platform_motion = int(defaults.platform_motion)
        self.k_securing = defaults.k_securing_N_per_m
        self.c_securing = defaults.c_securing_Ns_per_m
        self.cargo_length = geometry.cargo_length_m
        self.cargo_width = geometry.cargo_width_m
        self.cargo_height = geometry.cargo_height_m
        self.gap_x = geometry.gap_x_m
        self.gap_y = geometry.gap_y_m
        self.E_rope = rope.E_Pa
        self.A_rope = rope.A_m2
        self.pretension_strain = rope.pretension_strain
        self.nominal_load = 5000.0
        self.k_p = 2.0
        self.k_r = 1.0
        self.mu = 0.3
        self.f_mu = 1.0
        self.c_x = 0.8
        self.c_z = 1.0
        self.g = 9.8
        self.z_platform = 0.0
        self.v_platform = 0.0
        self.pretension = self.strength = self.required_tension = self.k_ropes_vertical = 0.0
        self.z_cargo = self.v_cargo = self.F_platform = 0.0
        self.tension_max = self.utilization = self.kinetic_energy = 0.0
        self.slack = self.overload = False
        p = self.real_parameter
        p("m_cargo", "kg", "Cargo mass m3.", min=1e-3, max=1e6, nominal=3e3)
        self.integer_parameter("stiffness_model", "Securing stiffness: 0 the equivalent k3/c3 of Table 3, 1 the six "
                               "tension-only ropes of the geometry (with c3 as damping).", min=0, max=1)
        self.integer_parameter("platform_motion", "Platform motion inside a communication step: 0 held at the "
                               "step-start inputs (FMI input semantics; use with a master that extrapolates), 1 "
                               "z_platform + v_platform * tau (for a master that does not).", min=0, max=1)
        p("k_securing", "N/m", "Equivalent securing stiffness k3 (stiffness_model 0).", min=1e-3, max=1e10,
          nominal=8e4)
        p("c_securing", "N.s/m", "Securing damping c3 (both stiffness models).", min=0.0, max=1e8, nominal=1.2e3)
        p("cargo_length", "m", "Cargo length l along the truck.", min=1e-3, max=100.0)
        p("cargo_width", "m", "Cargo width d across the truck.", min=1e-3, max=100.0)
        p("cargo_height", "m", "Cargo height h (rise of every rope).", min=1e-3, max=100.0)
        p("gap_x", "m", "Gap d1 between cargo and platform anchors along the truck.", min=0.0, max=100.0)
        p("gap_y", "m", "Gap d2 between cargo and platform anchors across the truck.", min=0.0, max=100.0)
        p("E_rope", "Pa", "Elastic modulus E of the rope (Eq. 9).", min=1e3, max=1e13, nominal=1.5e10)
        p("A_rope", "m2", "Cross-section A of one rope.", min=1e-10, max=1.0, nominal=1e-4)
        p("pretension_strain", "1", "Rope strain eps0 at the nominal pose (Eq. 10).", min=0.0, max=1.0)
        p("nominal_load", "kg", "Nominal load S of the rope for the strength (Eq. 11).", min=1e-3, max=1e7)
        p("k_p", "1", "Safety factor k_p of the strength (Eq. 11).", min=1e-3, max=1e3)
        p("k_r", "1", "Safety factor k_r of the strength (Eq. 11).", min=1e-3, max=1e3)
        p("mu", "1", "Friction coefficient between cargo and platform (Eq. 12).", min=0.0, max=10.0)
        p("f_mu", "1", "EN 12195-1 friction conversion factor (1 in the paper, 0.75 in the standard).",
          min=1e-3, max=10.0)
        p("c_x", "1", "EN 12195-1 horizontal acceleration coefficient (Eq. 12).", min=0.0, max=10.0)
        p("c_z", "1", "EN 12195-1 vertical acceleration coefficient (Eq. 12).", min=0.0, max=10.0)
        p("g", "m/s2", "Gravitational acceleration used by Eq. 11 and 12.", min=1e-3, max=100.0)
        self.real_input("z_platform", "m", "Platform displacement under the cargo, positive up.", nominal=1e-3)
        self.real_input("v_platform", "m/s", "Platform vertical velocity, positive up.", nominal=1e-2)
        both, position = ("z_platform", "v_platform"), ("z_platform",)
        # Initial dependencies (ModelStructure/InitialUnknowns): the cargo starts at rest in its place (z_cargo =
        # v_cargo = 0), so the securing outputs at the start depend on the platform inputs and the parameters
        # of the rope law: T_i = T0 + E A (L_i - L0_i) / L0_i with T0 = E A eps0 (Eq. 10) and the rope length
        # L_i from the deck anchor to the cargo's top edge, spanning (gap_x, gap_y, cargo_height) for a corner
        # rope and (0, gap_y, cargo_height) for a middle rope (2 and 5; physics.securing_geometry). Ropes have no
        # damper, so tensions and lengths depend on z_platform only.
        pretension = ("A_rope", "E_rope", "pretension_strain")
        strength = ("g", "k_p", "k_r", "nominal_load")

        def rope_span(i: int) -> tuple:
            return ("cargo_height", "gap_y") + (() if i in MIDDLE_ROPES else ("gap_x",))

        ropes = pretension + rope_span(1) + position  # what every rope's tension (hence their extremes) uses
        o = self.real_output
        o("z_cargo", "m", "Cargo displacement, positive up.", depends_on=(), initial_depends_on=(), nominal=1e-3)
        o("v_cargo", "m/s", "Cargo vertical velocity, positive up.", depends_on=(), initial_depends_on=(),
          nominal=1e-2)
        # F = -(k3 z_rel + c3 v_rel) (stiffness_model 0) or the ropes' vertical pull and c3 v_rel (1)
        o("F_platform", "N", "Force of the securing system on the platform, positive up.", depends_on=both,
          initial_depends_on=("stiffness_model", "k_securing", "c_securing") + ropes + ("v_platform",),
          nominal=1e3)
        # the rope outputs are computed together, and only when one of them is read (6 ropes in Python)
        for i in range(1, N_ROPES + 1):
            setattr(self, f"tension_{i}", 0.0)
            o(f"tension_{i}", "N", f"Tension of rope {i}.", depends_on=position,
              initial_depends_on=pretension + rope_span(i) + position, nominal=2e4, min=0.0, group=ROPES)
        for i in range(1, N_ROPES + 1):
            setattr(self, f"length_{i}", 0.0)
            o(f"length_{i}", "m", f"Length of rope {i}.", depends_on=position,
              initial_depends_on=rope_span(i) + position, nominal=1.0, min=0.0, group=ROPES)
        o("tension_max", "N", "Largest of the six rope tensions.", depends_on=position, initial_depends_on=ropes,
          nominal=2e4, min=0.0, group=ROPES)
        o("utilization", "1", "Largest rope tension divided by the rope strength.", depends_on=position,
          initial_depends_on=ropes + strength, min=0.0, group=ROPES)
        o("kinetic_energy", "J", "Kinetic energy of the cargo's vertical motion (Eq. 27).", depends_on=(),
          initial_depends_on=(), min=0.0)
        # a flag depends on what the quantities it compares depend on (the tensions; the strength)
        self.boolean_output("slack", "True while at least one rope carries no tension.", depends_on=position,
                            initial_depends_on=ropes, group=ROPES)
        self.boolean_output("overload", "True while at least one rope tension exceeds the strength.",
                            depends_on=position, initial_depends_on=ropes + strength, group=ROPES)
        c = self.real_calculated_parameter
        c("pretension", "N", "Rope pretension T0 = E A eps0 (Eq. 10).", initial_depends_on=pretension)
        c("strength", "N", "Rope strength S_p = S g / (k_p k_r) (Eq. 11).", initial_depends_on=strength)
        c("required_tension", "N", "EN 12195-1 required lashing tension at the corner-rope angle (Eq. 12).",
          initial_depends_on=("m_cargo", "g", "mu", "f_mu", "c_x", "c_z") + rope_span(1))
        c("k_ropes_vertical", "N/m", "Vertical stiffness of the six ropes at the nominal pose (elastic plus "
          "geometric).", initial_depends_on=pretension + rope_span(1))
        self._cargo = None
        self._z, self._v = 0.0, 0.0  # cargo state [m, m/s] (floats: the step is scalar arithmetic)

    def setup(self):
        geometry = SecuringGeometry(cargo_length_m=self.cargo_length, cargo_width_m=self.cargo_width,
                                    cargo_height_m=self.cargo_height, gap_x_m=self.gap_x, gap_y_m=self.gap_y)
        rope = RopeParams(E_Pa=self.E_rope, A_m2=self.A_rope, pretension_strain=self.pretension_strain)
        strength = strength_N(nominal_load_kg=self.nominal_load, k_p=self.k_p, k_r=self.k_r, g=self.g)
        params = CargoVerticalParams(m_cargo_kg=self.m_cargo, stiffness_model=StiffnessModel(int(self.stiffness_model)),
                                     k_securing_N_per_m=self.k_securing, c_securing_Ns_per_m=self.c_securing,
                                     geometry=geometry, rope=rope, rope_strength_N=strength,
                                     platform_motion=PlatformMotion(int(self.platform_motion)))
        self._params = params
        self._cargo = CargoVertical(params)
        gamma_1 = float(rope_angles_to_platform_rad(geometry, geometry.nominal_transform)[0])
        self.pretension = rope.pretension_N
        self.strength = strength
        self.required_tension = en12195_required_tension_N(self.m_cargo, gamma_1, self.mu, self.f_mu, self.c_x,
                                                           self.c_z, self.g)
        self.k_ropes_vertical = vertical_stiffness_N_per_m(geometry, rope)
        self._z, self._v = 0.0, 0.0  # static equilibrium

    def step(self, t_s, dt_s):
        # the inputs and dt_s were checked finite by do_step: the physics' unchecked float path
        z, v = self._cargo.advance(self._z, self._v, self.z_platform, self.v_platform, dt_s)
        if not math.isfinite(z + v):
            raise FloatingPointError(f"the cargo state diverged to z_cargo = {z!r} m, v_cargo = {v!r} m/s")
        self._z, self._v = z, v

    def update_outputs(self, group=""):
        z, v = self._z, self._v
        z_rel, v_rel = z - self.z_platform, v - self.v_platform
        if group != ROPES:
            self.z_cargo, self.v_cargo = z, v
            # reaction of the securing force on the platform (+ up), Eq. 13 row 3
            self.F_platform = -self._cargo.force_on_cargo_N(z_rel, v_rel)
            self.kinetic_energy = 0.5 * self.m_cargo * v * v  # Eq. 27, cargo term
            return
        # CargoVertical.outputs without its arrays and checks (the same rope kinematics and flags)
        lengths, tensions = self._cargo.ropes_at(z_rel, v_rel)
        attributes = self.__dict__
        attributes.update(zip(TENSIONS, tensions))
        attributes.update(zip(LENGTHS, lengths))
        self.tension_max, self.utilization, self.slack, self.overload = rope_extremes(
            tensions, self._params.rope_strength_N)

    def model_state(self):
        return (self._z, self._v)

    def restore_model_state(self, state):
        self._z, self._v = (float(value) for value in state)
