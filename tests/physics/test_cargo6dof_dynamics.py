"""6-DOF cargo (issue 7): dynamic verification.

Natural frequencies vs the eigenvalues of the core's stiffness, energy conservation, EN 12195-1 sliding and tipping
onsets on slow ramps, and the paper-sine road against the 3-DOF ROPES model. Short simulated times (< 1 s each).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from cargo_cosim.physics import cargo6dof_analysis as an
from cargo_cosim.physics.cargo6dof_model import Cargo6Dof
from cargo_cosim.physics.cargo6dof_params import Cargo6DofParams, make_inputs
from cargo_cosim.physics.cargo_vertical import CargoVertical, CargoVerticalParams, StiffnessModel
from cargo_cosim.physics.reference import frequency_response
from cargo_cosim.physics.reference_model import ThreeDofParams
from cargo_cosim.physics.ropes import vertical_stiffness_N_per_m


def _pose_coordinates(cargo: Cargo6Dof, x: np.ndarray, p_ref: np.ndarray, r_ref: np.ndarray) -> np.ndarray:
    """(p - p_ref, phi) with ``R R_ref^T ~ I + [phi]x`` (small rotations)."""
    p, r = an.origin_pose(cargo, x)
    d = r @ r_ref.T
    return np.concatenate([p - p_ref, 0.5 * np.array([d[2, 1] - d[1, 2], d[0, 2] - d[2, 0], d[1, 0] - d[0, 1]])])


@pytest.mark.slow
def test_natural_frequencies_equal_the_eigenvalues_of_the_core_stiffness() -> None:
    """Contact closed, mu = 0, no damping: each linear mode of K v = w^2 M v, excited alone (1 um), oscillates at w.

    K = ropes.spatial_stiffness_matrix (core, elastic + geometric) + analytic contact springs + gravity term, M the
    box's mass matrix about O' (cargo6dof_analysis). Measured by zero crossings of the modal coordinate v^T M dq
    over 1.3 periods (>= 3 crossings), 40 steps per period. Velocity Verlet shifts a frequency by (w h)^2 / 24 (h the
    substep): we compare with the exact discrete frequency 2 arcsin(w h / 2) / h to 2e-4 and with w itself to
    (w h)^2/24 + 2e-4.
    """
    cargo = Cargo6Dof(Cargo6DofParams(friction_coefficient=0.0, contact_damping_ratio=0.0))
    x_eq = cargo.initial_state()
    u = make_inputs()
    k = an.rope_stiffness(cargo, x_eq) + an.contact_and_gravity_stiffness(cargo, x_eq)
    m = an.mass_matrix_about_origin(cargo, x_eq)
    freqs, modes = an.natural_frequencies_hz(k, m)
    # 3 rope-held horizontal modes (x + pitch coupled 3.37 Hz, y + roll 6.06 Hz, yaw 6.47 Hz) and 3 contact modes
    # (bounce 113 Hz, roll 166 Hz, pitch 192 Hz)
    assert freqs == pytest.approx([3.3642, 6.0490, 6.4673, 112.715, 165.846, 192.228], rel=1e-4)
    p_eq, r_eq = an.origin_pose(cargo, x_eq)
    for j in range(6):
        mode = modes[:, j]
        x = an.perturb_origin_pose(cargo, x_eq, 1e-6 * mode / np.max(np.abs(mode[:3]) + 1.7 * np.abs(mode[3:])))
        dt = 1.0 / freqs[j] / 40.0
        h = dt / cargo.substeps(dt)
        eta = [float(_pose_coordinates(cargo, x, p_eq, r_eq) @ m @ mode)]
        for _ in range(52):
            x = cargo.step(x, u, dt)
            eta.append(float(_pose_coordinates(cargo, x, p_eq, r_eq) @ m @ mode))
        eta_a = np.array(eta)
        i = np.flatnonzero(np.sign(eta_a[1:]) != np.sign(eta_a[:-1]))
        crossings = (i - eta_a[i] / (eta_a[i + 1] - eta_a[i])) * dt
        f_measured = 0.5 / float(np.mean(np.diff(crossings)))
        omega_h = 2.0 * math.pi * freqs[j] * h
        f_verlet = 2.0 * math.asin(0.5 * omega_h) / h / (2.0 * math.pi)
        assert len(crossings) >= 3
        assert f_measured == pytest.approx(f_verlet, rel=2e-4), j
        assert abs(f_measured / freqs[j] - 1.0) < omega_h**2 / 24.0 + 2e-4, j
        assert np.min(cargo.outputs(x, u).contact_normal_N) > 0.0  # contact stayed closed


@pytest.mark.slow
def test_energy_is_conserved_without_damping_friction_and_contact_changes() -> None:
    """Ropes only (contact off, g = 0, no damping); the ropes' net pull (-90.09 kN, z) is balanced by a constant
    platform acceleration (inertial force -m a_z), so the nominal pose is an equilibrium. Kick it (mm/s, mrad/s) and
    run 0.3 s: kinetic + rope + load potential energy stays within 1e-4 of the initial kinetic energy (velocity
    Verlet: bounded error ~ (w h)^2 / 8 = 2e-6 for the 6.5 Hz modes at h = 0.1 ms; no drift)."""
    cargo = Cargo6Dof(Cargo6DofParams(contact_enabled=False, g_m_per_s2=0.0))
    x = cargo.nominal_state()
    pull_z = an.wrench_about_origin(cargo, x, ropes=True, others=False)[2]
    assert pull_z == pytest.approx(-90.09e3, rel=1e-3)
    u = make_inputs(a_platform_m_per_s2=pull_z / cargo.params.m_cargo_kg)
    assert np.max(np.abs(an.wrench_about_origin(cargo, x, u))) < 1e-6
    x[7:10] = (2e-3, -1e-3, 1.5e-3)
    x[10:13] = (3e-3, -2e-3, 1e-3)
    e0 = an.mechanical_energy_J(cargo, x, u)
    kinetic0 = cargo.outputs(x, u).kinetic_energy_J
    errors, kinetic = [], []
    for _ in range(300):
        x = cargo.step(x, u, 1e-3)
        errors.append(an.mechanical_energy_J(cargo, x, u) - e0)
        kinetic.append(cargo.outputs(x, u).kinetic_energy_J)
    assert np.max(np.abs(errors)) < 1e-4 * kinetic0
    assert min(kinetic) < 0.5 * kinetic0  # energy really moved into the ropes and back
    assert not cargo.outputs(x, u).slack


def _ramp(t: float, target: float, t_fast: float, t_end: float) -> float:
    """0 -> 0.9 target over [0, t_fast], then 0.9 -> 1.1 target over [t_fast, t_end] (quasi-static near onset)."""
    if t <= t_fast:
        return 0.9 * target * t / t_fast
    return target * (0.9 + 0.2 * (t - t_fast) / (t_end - t_fast))


@pytest.mark.slow
def test_braking_ramp_starts_sliding_at_the_friction_and_lashing_balance() -> None:
    """EN 12195-1 balance with the model's own rope forces and mu: sliding starts when
    m a = mu (m g + sum T_i u_iz) - sum T_i u_ix (the ropes' vertical components press the cargo on the deck; their
    horizontal resultant is zero at the symmetric equilibrium). mu = 0.3: a* = 11.92 m/s^2 (1.21 g; the paper's
    c_x = 0.8 g is held by friction alone thanks to the 90 kN rope pull).

    Tolerance 0.5 % (issue 17): with the stick-spring friction the cargo does not creep below the onset, so the
    ropes take only what the pre-sliding displacement (~4 um) and the pitch hand them (~+0.1 %); the ``sliding``
    flag is the contact state (every loaded corner at its friction cone and slipping). At onset the friction +
    lashing balance evaluated from the simulated rope and contact forces matches m a to 1 % (the rest is the
    cargo's own acceleration as it breaks loose).
    """
    cargo = Cargo6Dof(Cargo6DofParams())
    a_star = an.sliding_onset_acceleration_m_per_s2(cargo, np.array([-1.0, 0.0, 0.0]))
    assert a_star == pytest.approx(11.915, rel=1e-3)
    x, dt, onset = cargo.initial_state(), 1e-3, None
    for k in range(900):
        x = cargo.step(x, make_inputs(a_longitudinal_m_per_s2=-_ramp(k * dt, a_star, 0.3, 0.9)), dt)
        a = _ramp((k + 1) * dt, a_star, 0.3, 0.9)
        out = cargo.outputs(x, make_inputs(a_longitudinal_m_per_s2=-a))
        if out.sliding:
            onset = a
            break
        assert out.sliding_distance_m < 1e-5  # held: elastic pre-sliding displacement only
    assert onset is not None
    assert onset == pytest.approx(a_star, rel=0.005)
    ev = cargo.evaluate(x, make_inputs(a_longitudinal_m_per_s2=-onset))
    friction_capacity = cargo.params.friction_coefficient * float(np.sum(ev.contact_normal_N))
    lashing = -float(np.sum(ev.rope_forces_N[:, 0]))  # ropes pulling the cargo back (-x) while it moves +x
    assert cargo.params.m_cargo_kg * onset == pytest.approx(friction_capacity + lashing, rel=0.01)
    assert not out.tipping


@pytest.mark.slow
def test_lateral_ramp_tips_at_the_moment_balance_when_friction_is_high() -> None:
    """mu = 3 (no sliding: a_slide = 119 m/s^2): a left-turn ramp tips the cargo over its bottom edge y = -d/2 when
    m a (z_c - z_E) equals the restoring moment of weight and rope forces about that edge.

    * Rigid-deck balance with the equilibrium rope forces (EN 12195-1 style): a_tip = 63.41 m/s^2
      (~ (g + sum T u_z / m) d / h: the ropes' 90 kN pull acts like extra weight).
    * The same balance at the pose where the penalty deck really reaches far-edge lift-off (rolled by
      theta = N / (2 k_j d) = 1.67e-4 rad about the near edge, which stretches the far ropes: +2.2 % rope moment):
      64.34 m/s^2.
    Onset = both +y corners unloaded (N = 0). Tolerances: 0.5 % against the compliant balance (the rest is the
    friction creep of the lateral position and the ramp's lag; measured +0.2 %) and 2.5 % above the rigid one
    (measured +1.7 %, the contact-compliance effect; +0.75 % at k = 4e9 N/m). The tipping flag (corner lift > 10 um)
    follows within a further 1 % of a.
    """
    cargo = Cargo6Dof(Cargo6DofParams(friction_coefficient=3.0))
    a_rigid = an.tipping_onset_acceleration_m_per_s2(cargo, +1.0)
    a_tip = an.tipping_onset_acceleration_m_per_s2(cargo, +1.0, compliant=True)
    assert a_rigid == pytest.approx(63.413, rel=1e-3)
    assert a_tip == pytest.approx(64.343, rel=1e-3)
    assert an.tipping_onset_acceleration_m_per_s2(cargo, -1.0, compliant=True) == pytest.approx(a_tip, rel=1e-12)
    assert an.sliding_onset_acceleration_m_per_s2(cargo, np.array([0.0, 1.0, 0.0])) > 1.8 * a_tip
    far_side = cargo.model.contact_points_m[:, 1] > 0.0
    x, dt, unloaded, flagged = cargo.initial_state(), 1e-3, None, None
    for k in range(600):
        x = cargo.step(x, make_inputs(a_lateral_m_per_s2=_ramp(k * dt, a_tip, 0.2, 0.6)), dt)
        a = _ramp((k + 1) * dt, a_tip, 0.2, 0.6)
        out = cargo.outputs(x, make_inputs(a_lateral_m_per_s2=a))
        if unloaded is None and np.all(out.contact_normal_N[far_side] == 0.0):
            unloaded = a
        if out.tipping:
            flagged = a
            break
        assert not out.sliding
    assert unloaded is not None and flagged is not None
    assert unloaded == pytest.approx(a_tip, rel=0.005)
    assert 0.0 < unloaded / a_rigid - 1.0 < 0.025
    assert unloaded <= flagged < 1.01 * unloaded
    assert out.roll_rad > 0.0 and out.max_corner_lift_m > cargo.params.lift_threshold_m


@pytest.mark.slow
def test_default_friction_slides_before_it_tips() -> None:
    """mu = 0.3: a_slide = 11.9 m/s^2 << a_tip = 63.4 m/s^2 (rigid balance), so a lateral ramp makes it slide,
    never tip."""
    cargo = Cargo6Dof(Cargo6DofParams())
    a_slide = an.sliding_onset_acceleration_m_per_s2(cargo, np.array([0.0, 1.0, 0.0]))
    assert a_slide < 0.2 * an.tipping_onset_acceleration_m_per_s2(cargo, +1.0)
    x, slid = cargo.initial_state(), False
    for k in range(150):
        a = 1.3 * a_slide * min(1.0, (k + 1) / 100.0)
        x = cargo.step(x, make_inputs(a_lateral_m_per_s2=1.3 * a_slide * min(1.0, k / 100.0)), 2e-3)
        out = cargo.outputs(x, make_inputs(a_lateral_m_per_s2=a))
        slid = slid or out.sliding
        assert not out.tipping
    assert slid
    # the ropes arrest it: the 30 % excess over the friction limit, 0.3 mu N = 10.7 kN, on K_yy = 4.37e6 N/m of the
    # ropes is ~2.5 mm, plus the dynamic overshoot of breaking loose; at rest again, displaced towards -y
    assert -10e-3 < out.displacement_m[1] < -2e-3 and not out.sliding
    assert out.slip_path_m >= out.sliding_distance_m * 0.99


@pytest.mark.slow
def test_paper_sine_vertical_motion_agrees_with_the_3dof_ropes_model() -> None:
    """Paper-sine road (Eq. 15, B0 = 0.5 mm, 0.33 Hz), vertical excitation only, platform motion = the 3-DOF steady
    state (reference.frequency_response with k3 = K_zz of the ropes, 4.687e6 N/m): |z_platform| = 0.6167 mm.

    * 3-DOF CargoVertical ROPES (no deck; cargo hangs on its ropes) reproduces the analytic |z3| = 0.6184 mm to
      1e-7 of the amplitude (check of the driver).
    * The 6-DOF cargo rests on the deck: it follows the platform to 5.3e-9 m, the analytic relative motion of a cargo
      on the deck spring (k = 1.5e9 N/m + K_zz, c = contact damping): m w^2 z_p / (k - m w^2 + i w c), within 5 %.
    * So 6-DOF and 3-DOF ROPES agree to 0.28 % of the amplitude, and the difference is exactly the 3-DOF's bounce on
      its rope stiffness m w^2 / K_zz = 0.28 % (matched within 5 %), which the deck contact suppresses. The paper's
      0.0545 mm (and its 8.34 % ADAMS-MATLAB gap) is not reproduced: at 0.33 Hz, far below every securing
      resonance, the cargo moves with the platform.
    """
    params = Cargo6DofParams()
    k_zz = vertical_stiffness_N_per_m(params.geometry, params.rope)
    b0, f = 0.5e-3, 0.33
    w = 2.0 * math.pi * f
    h = frequency_response(ThreeDofParams(k3=k_zz), f)
    z_p = lambda t: b0 * (h[1] * np.exp(1j * w * t)).imag  # noqa: E731
    v_p = lambda t: b0 * (1j * w * h[1] * np.exp(1j * w * t)).imag  # noqa: E731
    a_p = lambda t: b0 * (-w * w * h[1] * np.exp(1j * w * t)).imag  # noqa: E731
    z3_analytic = lambda t: b0 * (h[2] * np.exp(1j * w * t)).imag  # noqa: E731
    assert abs(h[1]) * b0 == pytest.approx(0.6167e-3, rel=1e-3)
    assert abs(h[2]) * b0 == pytest.approx(0.6184e-3, rel=1e-3)

    cargo6 = Cargo6Dof(params)
    cargo3 = CargoVertical(CargoVerticalParams(stiffness_model=StiffnessModel.ROPES))
    m, k_deck, c_deck = params.m_cargo_kg, params.contact_stiffness_N_per_m + k_zz, params.contact_damping_Ns_per_m
    rel_deck = m * w * w * b0 * h[1] / (k_deck - m * w * w + 1j * w * c_deck)
    x6, x3 = cargo6.initial_state(), np.array([z3_analytic(0.0), b0 * w * h[2].real])
    dt, dt3 = 1e-3, 1e-4
    z6, z3, zp, rel6_err, t_out = [], [], [], [], []
    for k in range(1000):
        t = k * dt
        x6 = cargo6.step(x6, make_inputs(z_p(t), v_p(t), a_p(t)), dt)
        for j in range(10):  # 3-DOF: platform held at the substep midpoint
            x3 = cargo3.step(x3, z_p(t + (j + 0.5) * dt3), v_p(t + (j + 0.5) * dt3), dt3)
        t1 = t + dt
        out = cargo6.outputs(x6, make_inputs(z_p(t1), v_p(t1), a_p(t1)))
        assert not (out.sliding or out.tipping or out.lift_off or out.slack)
        z6.append(out.z_cargo_m)
        z3.append(x3[0])
        zp.append(z_p(t1))
        t_out.append(t1)
        if t1 > 0.1:  # after the 113 Hz contact transient of the start (zeta = 0.1: 1e-3 left)
            rel6_err.append(out.z_cargo_m - z_p(t1) - (rel_deck * np.exp(1j * w * t1)).imag)
    z6_a, z3_a, zp_a = np.array(z6), np.array(z3), np.array(zp)
    amplitude = abs(h[2]) * b0
    assert np.max(np.abs(z3_a - np.array([z3_analytic(t) for t in t_out]))) < 1e-7 * amplitude
    assert np.max(np.abs(z6_a - zp_a)) < 1e-8  # m w^2 |z_p| / k_deck = 5.3e-9 m
    assert np.max(np.abs(rel6_err)) < 0.05 * abs(rel_deck)
    bounce_3dof = abs(h[2] - h[1]) * b0
    assert bounce_3dof == pytest.approx(m * w * w / k_zz * abs(h[1]) * b0, rel=0.02)
    assert np.max(np.abs(z6_a - z3_a)) < 0.003 * amplitude
    assert np.max(np.abs(z6_a - z3_a)) == pytest.approx(bounce_3dof, rel=0.05)


@pytest.mark.slow
def test_two_way_coupling_with_the_quarter_vehicle_at_1ms_is_stable_and_matches_the_3dof_steady_state() -> None:
    """Quarter vehicle (physics.suspension, Table 3) and the 6-DOF cargo exchanging values every 1 ms like the
    co-simulation (Jacobi: the vehicle gets the cargo's force on the platform of t_k, the cargo the platform's
    acceleration of t_k, ACCELERATION mode), started at the analytic 3-DOF steady state of the paper-sine road
    (k3 = K_zz of the ropes). Over 1 s the platform follows the analytic B0 Im(H2 e^{iwt}) within 0.5 % of its
    amplitude (measured 0.18 %: the held force lags by half a step, and the 6-DOF cargo rests on the deck instead of
    bouncing 0.28 % on its ropes), and the cargo stays on the platform to 1e-8 m.

    The default deck stiffness is chosen for this: with 4e9 N/m the same loop diverges within 0.6 s (cargo-platform
    contact mode sqrt(k (1/m3 + 1/m2)) = 1527 rad/s, i.e. 1.5 per 1 ms step); with 1.5e9 N/m (935 rad/s) it does not.
    """
    from cargo_cosim.physics.suspension import QuarterVehicle, QuarterVehicleParams

    vehicle = QuarterVehicle(QuarterVehicleParams())
    cargo = Cargo6Dof(Cargo6DofParams())
    b0, f, step = 0.5e-3, 0.33, 1e-3
    w = 2.0 * math.pi * f
    h = frequency_response(ThreeDofParams(k3=vertical_stiffness_N_per_m(cargo.params.geometry, cargo.params.rope)), f)
    xv = np.array([b0 * h[0].imag, b0 * w * h[0].real, b0 * h[1].imag, b0 * w * h[1].real])
    x = cargo.initial_state()
    force = cargo.outputs(x, make_inputs(xv[2], xv[3])).force_on_platform_dynamic_N
    platform_err, rel = [], []
    for k in range(1000):
        t = k * step
        road = [b0 * math.sin(w * t), b0 * w * math.cos(w * t)]
        u = make_inputs(xv[2], xv[3], vehicle.accelerations(xv, road + [force])[1])
        xv = vehicle.step(xv, road + [force], step)
        x = cargo.step(x, u, step)
        u1 = make_inputs(xv[2], xv[3], vehicle.accelerations(xv, road + [force])[1])
        out = cargo.outputs(x, u1)
        force = out.force_on_platform_dynamic_N
        platform_err.append(xv[2] - b0 * (h[1] * np.exp(1j * w * (t + step))).imag)
        rel.append(out.z_cargo_m - xv[2])
    assert np.max(np.abs(platform_err)) < 0.005 * abs(h[1]) * b0
    assert np.max(np.abs(rel)) < 1e-8
