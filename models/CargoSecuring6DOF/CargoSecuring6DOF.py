"""CargoSecuring6DOF FMU (SSP component ``cargo``): the rigid cargo with six degrees of freedom on six ropes and the
deck, the paper's ADAMS 6-SPS model (Sect. 4) as a drop-in for the 3-DOF CargoSecuring.

In the platform frame (X forward, Y left, Z up; moves with the vehicle), pose c (centre of mass), R (unit
quaternion), velocities v_c, omega::

    m dv_c/dt   = sum_i -T_i u_i + sum_j F_j + m (g_P - a_P)                  a_P = (a_longitudinal, a_lateral,
    I domega/dt = sum_i s_i x R^T(-T_i u_i) + sum_j s_j x R^T F_j - omega x I omega        a_platform)
    T_i = max(0, T0 + EA/L_i0 (L_i - L_i0) + c_rope dL_i/dt)       (Eq. 5-7, 10; tension-only, L_i from the pose)
    N_j = max(0, k_j delta_j - c_j dz_j/dt)                                       (deck, 4 corners)
    f*_j = -(kt_j (p_j - a_j) + ct_j v_j),  f_j = f*_j if |f*_j| <= mu N_j else mu N_j f*_j / |f*_j|
                                       (stick spring to the anchor a_j, dragged along when it slips: true stiction)

g_P is gravity tilted by pitch_platform/roll_platform. Integration: velocity Verlet with implicit damping kicks
on fixed internal substeps <= max_substep (0.1 ms), independent of the communication step. Physics:
``cargo_cosim.physics.cargo6dof_model`` (Cargo6Dof), ``cargo6dof_forces``, ``cargo6dof_contact``. The FMU state
(get/set/serialize) is the model's whole flat state, the friction anchors and contact states included.

Same interface as the 3-DOF FMU where the meaning is the same: inputs z_platform, v_platform; outputs z_cargo,
v_cargo (vertical, about the static equilibrium, + up), F_platform (dynamic vertical force on the platform, + up),
tension_1..6, length_1..6, tension_max, utilization (= tension_max / S_p, Eq. 11), kinetic_energy (m v_cargo^2 / 2,
the cargo's vertical term of Eq. 27), slack, overload; calculated parameters pretension (Eq. 10), strength
(Eq. 11), required_tension (Eq. 12) and k_ropes_vertical. Added: inputs a_platform, a_longitudinal, a_lateral,
pitch_platform, roll_platform; the pose x, y, z, roll, pitch, yaw of the cargo frame O' (upper-face centre)
relative to its nominal place on the platform; corner normal forces, lifts, sliding distance and slip path; the
Booleans sliding, tipping, lift_off; and the calculated onsets of sliding and tipping (EN 12195-1 balances with the
model's own rope forces, ``cargo6dof_analysis``).

In place of the 3-DOF FMU, connect ``a_platform`` too (the vehicle's output of that name): the cargo rests on the
deck, so its dynamics are driven by the platform's acceleration (platform_vertical 0, the default; an unconnected
a_platform = 0 would leave the cargo still while the platform moves). ``ssp/*-6dof.ssd`` do that.
"""

import numpy as np
from pythonfmu import DefaultExperiment

from cargo_cosim.fmi.runtime import CargoSlave
from cargo_cosim.physics.cargo6dof_analysis import (
    sliding_onset_acceleration_m_per_s2,
    tipping_onset_acceleration_m_per_s2,
)
from cargo_cosim.physics.cargo6dof_model import Cargo6Dof
from cargo_cosim.physics.cargo6dof_params import Cargo6DofParams, PlatformVertical, make_inputs, state_size
from cargo_cosim.physics.en12195 import en12195_required_tension_N
from cargo_cosim.physics.ropes import RopeParams, strength_N, vertical_stiffness_N_per_m
from cargo_cosim.physics.securing_geometry import SecuringGeometry, default_geometry, rope_angles_to_platform_rad

N_ROPES = 6
N_CORNERS = 4
CORNERS = "(+x,+y) front left, (-x,+y) rear left, (-x,-y) rear right, (+x,-y) front right"
_CORNER_NAMES = ("front left", "rear left", "rear right", "front right")


def corner_indices(n_x, n_y):
    """Indices of the four bottom corners (order of ``cargo6dof_contact.bottom_corners_m``) in the contact grid."""
    return [(n_x - 1) * n_y + n_y - 1, n_y - 1, 0, (n_x - 1) * n_y]


class CargoSecuring6DOF(CargoSlave):
    """Rigid cargo (6 DOF) on six pretensioned tension-only ropes and the deck with friction, moved by the platform."""

    description = ("Cargo secured by six pretensioned ropes (6-SPS) as a rigid body with six degrees of freedom "
                   "on the deck (unilateral contact, Coulomb friction): pose, rope tensions, contact forces, "
                   "sliding, tipping and lift-off under platform motion and driving manoeuvres.")
    default_experiment = DefaultExperiment(start_time=0.0, stop_time=5.0, step_size=1e-3)
    physics_names = {"m_cargo_kg": "m_cargo", "cargo_length_m": "cargo_length", "cargo_width_m": "cargo_width",
                     "cargo_height_m": "cargo_height", "gap_x_m": "gap_x", "gap_y_m": "gap_y", "E_Pa": "E_rope",
                     "A_m2": "A_rope", "damping_Ns_per_m": "c_rope", "nominal_load_kg": "nominal_load",
                     "g_m_per_s2": "g", "friction_coefficient": "mu",
                     "contact_stiffness_N_per_m": "contact_stiffness", "contact_damping_ratio": "contact_damping",
                     "stick_stiffness_N_per_m": "stick_stiffness", "stick_damping_ratio": "stick_damping",
                     "lift_threshold_m": "lift_threshold",
                     "max_substep_s": "max_substep", "gamma_rad": "gamma_1 (from the geometry)"}

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        defaults, geometry, rope = Cargo6DofParams(), default_geometry(), RopeParams()
        self.m_cargo = defaults.m_cargo_kg
        self.cargo_length = geometry.cargo_length_m
        self.cargo_width = geometry.cargo_width_m
        self.cargo_height = geometry.cargo_height_m
        self.gap_x = geometry.gap_x_m
        self.gap_y = geometry.gap_y_m
        self.E_rope = rope.E_Pa
        self.A_rope = rope.A_m2
        self.pretension_strain = rope.pretension_strain
        self.c_rope = rope.damping_Ns_per_m
        self.nominal_load = 5000.0
        self.k_p = 2.0
        self.k_r = 1.0
        self.mu = defaults.friction_coefficient
        self.f_mu = 1.0
        self.c_x = 0.8
        self.c_z = 1.0
        self.g = 9.8  # the paper's (Eq. 11: S_p = 24.5 kN), as the 3-DOF FMU
        self.contact_stiffness = defaults.contact_stiffness_N_per_m
        self.contact_damping = defaults.contact_damping_ratio
        self.contact_points_x = defaults.contact_points_x
        self.contact_points_y = defaults.contact_points_y
        self.stick_stiffness = defaults.stick_stiffness_N_per_m
        self.stick_damping = defaults.stick_damping_ratio
        self.lift_threshold = defaults.lift_threshold_m
        self.max_substep = defaults.max_substep_s
        self.platform_vertical = int(defaults.platform_vertical)
        p = self.real_parameter
        p("m_cargo", "kg", "Cargo mass m3 (homogeneous box).", min=1e-3, max=1e6, nominal=3e3)
        p("cargo_length", "m", "Cargo length l along the truck.", min=1e-3, max=100.0)
        p("cargo_width", "m", "Cargo width d across the truck.", min=1e-3, max=100.0)
        p("cargo_height", "m", "Cargo height h (rise of every rope).", min=1e-3, max=100.0)
        p("gap_x", "m", "Gap d1 between cargo and platform anchors along the truck.", min=0.0, max=100.0)
        p("gap_y", "m", "Gap d2 between cargo and platform anchors across the truck.", min=0.0, max=100.0)
        p("E_rope", "Pa", "Elastic modulus E of the rope (Eq. 9).", min=1e3, max=1e13, nominal=1.5e10)
        p("A_rope", "m2", "Cross-section A of one rope.", min=1e-10, max=1.0, nominal=1e-4)
        p("pretension_strain", "1", "Rope strain eps0 at the nominal pose (Eq. 10).", min=0.0, max=1.0)
        p("c_rope", "N.s/m", "Viscous damping of each rope along its length (0 in the paper).", min=0.0, max=1e8,
          nominal=1e3)
        p("nominal_load", "kg", "Nominal load S of the rope for the strength (Eq. 11).", min=1e-3, max=1e7)
        p("k_p", "1", "Safety factor k_p of the strength (Eq. 11).", min=1e-3, max=1e3)
        p("k_r", "1", "Safety factor k_r of the strength (Eq. 11).", min=1e-3, max=1e3)
        p("mu", "1", "Friction coefficient between cargo and platform (deck contact and Eq. 12).", min=0.0,
          max=10.0)
        p("f_mu", "1", "EN 12195-1 friction conversion factor of Eq. 12 (1 in the paper, 0.75 in the standard).",
          min=1e-3, max=10.0)
        p("c_x", "1", "EN 12195-1 horizontal acceleration coefficient (Eq. 12).", min=0.0, max=10.0)
        p("c_z", "1", "EN 12195-1 vertical acceleration coefficient (Eq. 12).", min=0.0, max=10.0)
        p("g", "m/s2", "Gravitational acceleration (the cargo's weight and Eq. 11 and 12).", min=1e-3, max=100.0)
        p("contact_stiffness", "N/m", "Total normal penalty stiffness of the bottom face on the deck.", min=1.0,
          max=1e13, nominal=4e9)
        p("contact_damping", "1", "Damping ratio of the cargo's bounce mode on the deck contact.", min=0.0,
          max=10.0)
        self.integer_parameter("contact_points_x", "Contact points along the bottom face's length (2 = corners).",
                               min=2, max=50)
        self.integer_parameter("contact_points_y", "Contact points across the bottom face's width (2 = corners).",
                               min=2, max=50)
        p("stick_stiffness", "N/m", "Total tangential stiffness of the friction's stick springs (shared by the "
          "contact points).", min=1.0, max=1e13, nominal=1e10)
        p("stick_damping", "1", "Damping ratio of the cargo's translational mode on the stick springs.", min=0.0,
          max=10.0)
        p("lift_threshold", "m", "Clearance above the deck above which an unloaded corner counts as lifted (0: "
          "its contact is open).", min=0.0, max=1.0, nominal=1e-5)
        p("max_substep", "s", "Largest internal integration step (the result does not depend on the "
          "communication step).", min=1e-7, max=1e-2, nominal=1e-4)
        self.integer_parameter("platform_vertical", "Platform vertical acceleration from: 0 the a_platform input "
                               "(connect it), 1 the change of v_platform over each step (prescribed platform "
                               "motion only: unstable in an explicit two-way coupling).", min=0, max=1)
        self.z_platform = 0.0
        self.v_platform = 0.0
        self.a_platform = 0.0
        self.a_longitudinal = 0.0
        self.a_lateral = 0.0
        self.pitch_platform = 0.0
        self.roll_platform = 0.0
        i = self.real_input
        i("z_platform", "m", "Platform displacement under the cargo, positive up.", nominal=1e-3)
        i("v_platform", "m/s", "Platform vertical velocity, positive up.", nominal=1e-2)
        i("a_platform", "m/s2", "Platform vertical acceleration, positive up (platform_vertical 0).", nominal=1.0)
        i("a_longitudinal", "m/s2", "Vehicle acceleration forward, negative while braking.", nominal=1.0)
        i("a_lateral", "m/s2", "Vehicle acceleration to the left, positive in a left turn.", nominal=1.0)
        i("pitch_platform", "rad", "Platform pitch about its lateral axis, positive nose down (tilts gravity).",
          nominal=1e-2)
        i("roll_platform", "rad", "Platform roll about its longitudinal axis, positive right side down.",
          nominal=1e-2)
        self._register_outputs()
        self._cargo = None
        self._x = np.zeros(state_size(Cargo6DofParams().n_contact_points))
        self._corners = [0, 1, 2, 3]

    def _register_outputs(self):
        self.z_cargo = self.v_cargo = self.F_platform = 0.0
        self.tension_max = self.utilization = self.kinetic_energy = 0.0
        self.slack = self.overload = False
        # Initial dependencies (ModelStructure/InitialUnknowns): the cargo starts at rest in its static
        # equilibrium on the deck, solved from its weight, the contact stiffness and the pretensioned ropes
        # (``pose``); the securing is symmetric, so the horizontal pose, the rotations, the horizontal forces,
        # lifts, slips and flags start at 0 whatever the parameters. The corner normal forces share the weight
        # over the contact grid; z_cargo and v_cargo are absolute (platform plus relative motion).
        pretension = ("A_rope", "E_rope", "pretension_strain")
        strength = ("g", "k_p", "k_r", "nominal_load")
        pose = pretension + ("m_cargo", "g", "contact_stiffness", "cargo_height", "gap_x", "gap_y")
        initial = {"z_cargo": ("z_platform",), "v_cargo": ("v_platform",), "kinetic_energy": ("m_cargo", "v_platform"),
                   "tension_max": pose, "utilization": pose + strength, "z": pose, "normal_force_total": pose,
                   "slack": pose, "overload": pose + strength}  # a flag: what the quantities it compares use
        for n in range(1, N_ROPES + 1):
            initial[f"tension_{n}"] = initial[f"length_{n}"] = pose
        for n in range(1, len(_CORNER_NAMES) + 1):
            initial[f"normal_force_{n}"] = pose + ("contact_points_x", "contact_points_y")

        def o(name, *args, **kwargs):
            self.real_output(name, *args, initial_depends_on=initial.get(name, ()), **kwargs)

        def flag(name, *args, **kwargs):
            self.boolean_output(name, *args, initial_depends_on=initial.get(name, ()), **kwargs)

        o("z_cargo", "m", "Cargo centre-of-mass vertical displacement about the static equilibrium, positive up.",
          depends_on=("z_platform",), nominal=1e-3)
        o("v_cargo", "m/s", "Cargo vertical velocity, positive up.", depends_on=("v_platform",), nominal=1e-2)
        o("F_platform", "N", "Dynamic vertical force of cargo and ropes on the platform (static part removed), "
          "positive up.", depends_on=(), nominal=1e3)
        for n in range(1, N_ROPES + 1):
            setattr(self, f"tension_{n}", 0.0)
            o(f"tension_{n}", "N", f"Tension of rope {n}.", depends_on=(), nominal=2e4, min=0.0)
        for n in range(1, N_ROPES + 1):
            setattr(self, f"length_{n}", 0.0)
            o(f"length_{n}", "m", f"Length of rope {n}.", depends_on=(), nominal=1.0, min=0.0)
        o("tension_max", "N", "Largest of the six rope tensions.", depends_on=(), nominal=2e4, min=0.0)
        o("utilization", "1", "Largest rope tension divided by the rope strength.", depends_on=(), min=0.0)
        o("kinetic_energy", "J", "Kinetic energy of the cargo's vertical motion, m v_cargo^2 / 2 (Eq. 27).",
          depends_on=("v_platform",), min=0.0)
        flag("slack", "True while at least one rope carries no tension.", depends_on=())
        flag("overload", "True while at least one rope tension exceeds the strength.", depends_on=())
        for name, text in (("x", "forward"), ("y", "to the left"), ("z", "upward")):
            setattr(self, name, 0.0)
            o(name, "m", f"Displacement of the cargo's upper-face centre {text} from its nominal place on the "
              f"platform.", depends_on=(), nominal=1e-3)
        for name, axis in (("roll", "longitudinal X"), ("pitch", "lateral Y"), ("yaw", "vertical Z")):
            setattr(self, name, 0.0)
            o(name, "rad", f"Cargo {name} about the platform's {axis} axis (R = Rz(yaw) Ry(pitch) Rx(roll)).",
              depends_on=(), nominal=1e-3)
        for n, corner in enumerate(_CORNER_NAMES, start=1):
            setattr(self, f"normal_force_{n}", 0.0)
            o(f"normal_force_{n}", "N", f"Deck normal force at the {corner} bottom corner.", depends_on=(),
              nominal=1e4, min=0.0)
        self.normal_force_total = 0.0
        o("normal_force_total", "N", "Total normal force of the deck on the cargo.", depends_on=(), nominal=1e5,
          min=0.0)
        for n, corner in enumerate(_CORNER_NAMES, start=1):
            setattr(self, f"lift_{n}", 0.0)
            o(f"lift_{n}", "m", f"Clearance of the {corner} bottom corner above the deck.", depends_on=(),
              nominal=1e-3, min=0.0)
        self.lift_max = self.sliding_distance = self.slip_path = self.kinetic_energy_relative = 0.0
        self.F_platform_x = self.F_platform_y = 0.0
        o("lift_max", "m", "Largest clearance of a bottom corner above the deck.", depends_on=(), nominal=1e-3,
          min=0.0)
        o("sliding_distance", "m", "Horizontal displacement of the bottom-face centre from its nominal place.",
          depends_on=(), nominal=1e-3, min=0.0)
        o("slip_path", "m", "Path slipped on the deck (mean over the loaded contact points).",
          depends_on=(), nominal=1e-3, min=0.0)
        o("kinetic_energy_relative", "J", "Kinetic energy of the cargo's motion relative to the platform "
          "(translation and rotation).", depends_on=(), min=0.0)
        o("F_platform_x", "N", "Forward force of cargo and ropes on the platform.", depends_on=(), nominal=1e3)
        o("F_platform_y", "N", "Leftward force of cargo and ropes on the platform.", depends_on=(), nominal=1e3)
        self.sliding = self.tipping = self.lift_off = False
        flag("sliding", "True while every loaded contact point slips (friction at its cone).", depends_on=())
        flag("tipping", "True while a corner has left the deck and another point still bears load.", depends_on=())
        flag("lift_off", "True while a bottom corner has left the deck.", depends_on=())
        self.pretension = self.strength = self.required_tension = self.k_ropes_vertical = 0.0
        self.a_sliding_longitudinal = self.a_sliding_lateral = self.a_tipping_lateral = 0.0
        c = self.real_calculated_parameter
        span = ("cargo_height", "gap_x", "gap_y")  # the corner rope's span (physics.securing_geometry)
        c("pretension", "N", "Rope pretension T0 = E A eps0 (Eq. 10).", initial_depends_on=pretension)
        c("strength", "N", "Rope strength S_p = S g / (k_p k_r) (Eq. 11).", initial_depends_on=strength)
        c("required_tension", "N", "EN 12195-1 required lashing tension at the corner-rope angle (Eq. 12).",
          initial_depends_on=("m_cargo", "g", "mu", "f_mu", "c_x", "c_z") + span)
        c("k_ropes_vertical", "N/m", "Vertical stiffness of the six ropes at the nominal pose (elastic plus "
          "geometric).", initial_depends_on=pretension + span)
        # the onsets balance the inertia against friction (mu) and the rope pull at the equilibrium pose, and for
        # tipping the righting moment over the bottom edge (cargo_width)
        c("a_sliding_longitudinal", "m/s2", "Braking deceleration at which the cargo starts to slide forward "
          "(friction with the ropes' downward pull).", initial_depends_on=pose + ("mu",))
        c("a_sliding_lateral", "m/s2", "Lateral acceleration at which the cargo starts to slide sideways.",
          initial_depends_on=pose + ("mu",))
        c("a_tipping_lateral", "m/s2", "Lateral acceleration at which the cargo starts to tip over a bottom edge.",
          initial_depends_on=pose + ("cargo_width",))

    def setup(self):
        geometry = SecuringGeometry(self.cargo_length, self.cargo_width, self.cargo_height, self.gap_x, self.gap_y)
        rope = RopeParams(self.E_rope, self.A_rope, self.pretension_strain, self.c_rope)
        strength = strength_N(self.nominal_load, self.k_p, self.k_r, self.g)
        params = Cargo6DofParams(
            m_cargo_kg=self.m_cargo, geometry=geometry, rope=rope, g_m_per_s2=self.g,
            contact_stiffness_N_per_m=self.contact_stiffness, contact_damping_ratio=self.contact_damping,
            contact_points_x=int(self.contact_points_x), contact_points_y=int(self.contact_points_y),
            friction_coefficient=self.mu, stick_stiffness_N_per_m=self.stick_stiffness,
            stick_damping_ratio=self.stick_damping, lift_threshold_m=self.lift_threshold,
            rope_strength_N=strength, max_substep_s=self.max_substep,
            platform_vertical=PlatformVertical(int(self.platform_vertical)))
        self._cargo = Cargo6Dof(params)
        self._corners = corner_indices(params.contact_points_x, params.contact_points_y)
        gamma_1 = float(rope_angles_to_platform_rad(geometry, geometry.nominal_transform)[0])
        self.pretension = rope.pretension_N
        self.strength = strength
        self.required_tension = en12195_required_tension_N(self.m_cargo, gamma_1, self.mu, self.f_mu, self.c_x,
                                                           self.c_z, self.g)
        self.k_ropes_vertical = vertical_stiffness_N_per_m(geometry, rope)
        self._x = self._cargo.initial_state()  # static equilibrium under gravity and pretension
        self.a_sliding_longitudinal = sliding_onset_acceleration_m_per_s2(self._cargo, np.array([-1.0, 0.0, 0.0]),
                                                                          self._x)
        self.a_sliding_lateral = sliding_onset_acceleration_m_per_s2(self._cargo, np.array([0.0, 1.0, 0.0]),
                                                                     self._x)
        self.a_tipping_lateral = tipping_onset_acceleration_m_per_s2(self._cargo, 1.0, x=self._x)

    def _inputs(self):
        return make_inputs(self.z_platform, self.v_platform, self.a_platform, self.a_longitudinal, self.a_lateral,
                           self.pitch_platform, self.roll_platform)

    def step(self, t_s, dt_s):
        self._x = self._cargo.step(self._x, self._inputs(), dt_s)

    def update_outputs(self, group=""):
        out = self._cargo.outputs(self._x, self._inputs())
        self.z_cargo, self.v_cargo = out.z_cargo_m, out.v_cargo_m_per_s
        self.F_platform = out.force_on_platform_dynamic_N
        self.F_platform_x, self.F_platform_y = float(out.force_on_platform_N[0]), float(out.force_on_platform_N[1])
        for n, (tension, length) in enumerate(zip(out.rope_tensions_N.tolist(), out.rope_lengths_m.tolist()), 1):
            setattr(self, f"tension_{n}", tension)
            setattr(self, f"length_{n}", length)
        self.tension_max = out.max_tension_N
        self.utilization = out.max_tension_ratio
        self.kinetic_energy = 0.5 * self.m_cargo * out.v_cargo_m_per_s ** 2
        self.kinetic_energy_relative = out.kinetic_energy_J
        self.slack, self.overload = out.slack, out.overload
        self.x, self.y, self.z = out.displacement_m.tolist()
        self.roll, self.pitch, self.yaw = out.roll_rad, out.pitch_rad, out.yaw_rad
        normal = out.contact_normal_N
        for n, j in enumerate(self._corners, start=1):
            setattr(self, f"normal_force_{n}", float(normal[j]))
            setattr(self, f"lift_{n}", float(out.corner_lift_m[n - 1]))
        self.normal_force_total = out.normal_force_total_N
        self.lift_max = out.max_corner_lift_m
        self.sliding_distance, self.slip_path = out.sliding_distance_m, out.slip_path_m
        self.sliding, self.tipping, self.lift_off = out.sliding, out.tipping, out.lift_off

    def model_state(self):
        return self._x

    def restore_model_state(self, state):
        self._x = np.array(state, dtype=float)
