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

from cargo_cosim.fmi.runtime import CargoSlave, declare, securing
from cargo_cosim.physics.cargo6dof_analysis import (
    sliding_onset_acceleration_m_per_s2,
    tipping_onset_acceleration_m_per_s2,
)
from cargo_cosim.physics.cargo6dof_model import Cargo6Dof
from cargo_cosim.physics.cargo6dof_params import Cargo6DofParams, make_inputs, state_size
from cargo_cosim.physics.securing_rating import SecuringRating

N_ROPES = securing.N_ROPES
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
    # the rating's mu is also the deck's friction coefficient and its g the cargo's weight (setup): the paper's
    # g = 9.8 of Eq. 11 (S_p = 24.5 kN), as the 3-DOF FMU, not the physics default 9.81
    parameters = declare.parameters(
        Cargo6DofParams, insert={"rope": SecuringRating}, error_names=securing.ERROR_NAMES, describe={
            "mu": "Friction coefficient between cargo and platform (deck contact and Eq. 12).",
            "f_mu": "EN 12195-1 friction conversion factor of Eq. 12 (1 in the paper, 0.75 in the standard).",
            "g": "Gravitational acceleration (the cargo's weight and Eq. 11 and 12)."})

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.register_parameters()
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
        # Initial dependencies (ModelStructure/InitialUnknowns): the cargo starts at rest in its static
        # equilibrium on the deck, solved from its weight, the contact stiffness and the pretensioned ropes
        # (``pose``); the securing is symmetric, so the horizontal pose, the rotations, the horizontal forces,
        # lifts, slips and flags start at 0 whatever the parameters. The corner normal forces share the weight
        # over the contact grid; z_cargo and v_cargo are absolute (platform plus relative motion).
        pretension, strength = securing.PRETENSION_INPUTS, securing.STRENGTH_INPUTS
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

        securing.register_outputs(self, depends_on={
            "z_cargo": ("z_platform",), "v_cargo": ("v_platform",), "kinetic_energy": ("v_platform",)},
            initial_depends_on=initial, describe={
                "z_cargo": "Cargo centre-of-mass vertical displacement about the static equilibrium, positive up.",
                "F_platform": "Dynamic vertical force of cargo and ropes on the platform (static part removed), "
                              "positive up.",
                "kinetic_energy": "Kinetic energy of the cargo's vertical motion, m v_cargo^2 / 2 (Eq. 27)."})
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
        securing.register_calculated_parameters(self, corner_span=("cargo_height", "gap_x", "gap_y"))
        self.a_sliding_longitudinal = self.a_sliding_lateral = self.a_tipping_lateral = 0.0
        c = self.real_calculated_parameter
        # the onsets balance the inertia against friction (mu) and the rope pull at the equilibrium pose, and for
        # tipping the righting moment over the bottom edge (cargo_width)
        c("a_sliding_longitudinal", "m/s2", "Braking deceleration at which the cargo starts to slide forward "
          "(friction with the ropes' downward pull).", initial_depends_on=pose + ("mu",))
        c("a_sliding_lateral", "m/s2", "Lateral acceleration at which the cargo starts to slide sideways.",
          initial_depends_on=pose + ("mu",))
        c("a_tipping_lateral", "m/s2", "Lateral acceleration at which the cargo starts to tip over a bottom edge.",
          initial_depends_on=pose + ("cargo_width",))

    def setup(self):
        rating = self.rebuild(SecuringRating)
        params = self.rebuild(Cargo6DofParams, g_m_per_s2=rating.g_m_per_s2,
                              friction_coefficient=rating.friction_coefficient, rope_strength_N=rating.strength_N)
        self._cargo = Cargo6Dof(params)
        self._corners = corner_indices(params.contact_points_x, params.contact_points_y)
        securing.set_calculated_parameters(self, params.geometry, params.rope, rating, params.m_cargo_kg)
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
