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

from cargo_cosim.fmi.runtime import CargoSlave, declare, securing
from cargo_cosim.physics.cargo_vertical import CargoVertical, CargoVerticalParams, rope_extremes
from cargo_cosim.physics.securing_rating import SecuringRating

MIDDLE_ROPES = (2, 5)  # anchored straight across (no gap_x offset), physics.securing_geometry
ROPES = "ropes"  # output group: tensions, lengths, tension_max, utilization, slack, overload
TENSIONS, LENGTHS = securing.TENSIONS, securing.LENGTHS


class CargoSecuring(CargoSlave):
    """Cargo mass on the six pretensioned tension-only ropes of the 6-SPS securing system, driven by the platform."""

    description = ("Cargo secured by six pretensioned ropes (6-SPS, Eq. 1-13): vertical cargo motion, rope "
                   "tensions and lengths, utilization against the rope strength, force on the platform.")
    default_experiment = DefaultExperiment(start_time=0.0, stop_time=20.0, step_size=1e-3)
    # the rope's damping is the 6-DOF model's: the vertical model lumps all damping into c_securing
    parameters = declare.parameters(CargoVerticalParams, SecuringRating, exclude=("damping_Ns_per_m",),
                                    error_names=securing.ERROR_NAMES)

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.register_parameters()
        self.z_platform = 0.0
        self.v_platform = 0.0
        self.real_input("z_platform", "m", "Platform displacement under the cargo, positive up.", nominal=1e-3)
        self.real_input("v_platform", "m/s", "Platform vertical velocity, positive up.", nominal=1e-2)
        both, position = ("z_platform", "v_platform"), ("z_platform",)
        # Initial dependencies (ModelStructure/InitialUnknowns): the cargo starts at rest in its place (z_cargo =
        # v_cargo = 0), so the securing outputs at the start depend on the platform inputs and the parameters
        # of the rope law: T_i = T0 + E A (L_i - L0_i) / L0_i with T0 = E A eps0 (Eq. 10) and the rope length
        # L_i from the deck anchor to the cargo's top edge, spanning (gap_x, gap_y, cargo_height) for a corner
        # rope and (0, gap_y, cargo_height) for a middle rope (2 and 5; physics.securing_geometry). Ropes have no
        # damper, so tensions and lengths depend on z_platform only.
        pretension, strength = securing.PRETENSION_INPUTS, securing.STRENGTH_INPUTS

        def rope_span(i: int) -> tuple:
            return ("cargo_height", "gap_y") + (() if i in MIDDLE_ROPES else ("gap_x",))

        ropes = pretension + rope_span(1) + position  # what every rope's tension (hence their extremes) uses
        # F = -(k3 z_rel + c3 v_rel) (stiffness_model 0) or the ropes' vertical pull and c3 v_rel (1); the rope
        # outputs are computed together, and only when one of them is read (6 ropes in Python); a flag depends
        # on what the quantities it compares depend on (the tensions; the strength)
        depends_on = {"z_cargo": (), "v_cargo": (), "F_platform": both, "kinetic_energy": (),
                      **{name: position for name in securing.ROPE_OUTPUTS}}
        initial = {"F_platform": ("stiffness_model", "k_securing", "c_securing") + ropes + ("v_platform",),
                   "tension_max": ropes, "utilization": ropes + strength, "slack": ropes,
                   "overload": ropes + strength}
        for i in range(1, securing.N_ROPES + 1):
            initial[f"tension_{i}"] = pretension + rope_span(i) + position
            initial[f"length_{i}"] = rope_span(i) + position
        securing.register_outputs(self, depends_on=depends_on, initial_depends_on=initial, rope_group=ROPES)
        securing.register_calculated_parameters(self, corner_span=rope_span(1))
        self._cargo = None
        self._z, self._v = 0.0, 0.0  # cargo state [m, m/s] (floats: the step is scalar arithmetic)

    def setup(self):
        rating = self.rebuild(SecuringRating)
        params = self.rebuild(CargoVerticalParams, rope_strength_N=rating.strength_N)
        self._params = params
        self._cargo = CargoVertical(params)
        securing.set_calculated_parameters(self, params.geometry, params.rope, rating, params.m_cargo_kg)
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
