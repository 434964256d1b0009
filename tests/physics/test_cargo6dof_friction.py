"""6-DOF cargo (issue 17): the stick-spring friction law with true stiction.

The law alone (return map, cap, velocity derivative) on hand-made cases, then the cargo: held without creep under
braking and on a grade, sliding onsets on ramps of three slopes at the friction + lashing balance, Coulomb
magnitude while sliding, and the way back to stick.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from cargo_cosim.physics import cargo6dof_analysis as an
from cargo_cosim.physics.cargo6dof_contact import OPEN, SLIP, STICK, ContactLaw, friction_forces, return_map
from cargo_cosim.physics.cargo6dof_model import Cargo6Dof
from cargo_cosim.physics.cargo6dof_params import Cargo6DofParams, make_inputs

LAW = ContactLaw(k_point_N_per_m=1e9, c_point_Ns_per_m=1e4, mu=0.5, k_stick_point_N_per_m=2e9,
                 c_stick_point_Ns_per_m=1e5)


def test_return_map_sticks_inside_the_cone_drags_the_anchor_at_it_and_resets_open_points() -> None:
    """mu N / kt = 0.5 * 4000 / 2e9 = 1 um of elastic reach: a point 0.6 um from its anchor sticks (anchor kept), one
    (3, 4) um away slips (anchor dragged to 1 um behind it along d, slip 4 um), an unloaded point is OPEN with its
    anchor reset onto it and no slip."""
    normal = np.array([4000.0, 4000.0, 0.0])
    p = np.array([[0.6e-6, 0.0], [3e-6, 4e-6], [7.0, 8.0]])
    anchors = np.zeros((3, 2))
    new, states, slip = return_map(LAW, normal, p, anchors)
    assert list(states) == [STICK, SLIP, OPEN]
    assert new[0] == pytest.approx([0.0, 0.0], abs=0)
    assert new[1] == pytest.approx([3e-6 - 0.6e-6, 4e-6 - 0.8e-6], rel=1e-12)
    assert new[2] == pytest.approx([7.0, 8.0], abs=0)
    assert slip == pytest.approx([0.0, 4e-6, 0.0], rel=1e-12, abs=1e-18)
    # nothing slips: the anchors come back untouched
    same, states, slip = return_map(LAW, normal[:1], p[:1], anchors[:1])
    assert same is anchors[:1] or np.array_equal(same, anchors[:1])
    assert list(states) == [STICK] and slip[0] == 0.0


def test_friction_is_the_spring_damper_in_stick_and_mu_n_at_the_cone() -> None:
    """f* = -(kt d + ct v); stick: f = f*; at the cone |f| = mu N along f*. The velocity derivative (two principal
    directions and weights) equals central differences of the force."""
    normal = np.array([4000.0, 4000.0, 0.0])
    d = np.array([[0.5e-6, -0.2e-6], [3e-6, 1e-6], [1e-6, 0.0]])
    v = np.array([[1e-4, 2e-4], [-1e-3, 5e-3], [1.0, 0.0]])
    f, e1, w1, w2, at_cone = friction_forces(LAW, normal, d, v)
    trial = -(2e9 * d + 1e5 * v)
    assert list(at_cone) == [False, True, True]
    assert f[0] == pytest.approx(trial[0], rel=1e-14)
    assert np.linalg.norm(f[1]) == pytest.approx(0.5 * 4000.0, rel=1e-14)
    assert f[1] / np.linalg.norm(f[1]) == pytest.approx(trial[1] / np.linalg.norm(trial[1]), rel=1e-14)
    assert f[2] == pytest.approx([0.0, 0.0], abs=0) and w1[2] == w2[2] == 0.0  # open: no friction, no damping
    for j in range(2):
        e2 = np.array([-e1[j, 1], e1[j, 0]])
        jac = w1[j] * np.outer(e1[j], e1[j]) + w2[j] * np.outer(e2, e2)
        fd = np.empty((2, 2))
        for k in range(2):
            dv = np.zeros((3, 2))
            dv[j, k] = 1e-9
            plus, minus = friction_forces(LAW, normal, d, v + dv)[0][j], friction_forces(LAW, normal, d, v - dv)[0][j]
            fd[:, k] = (plus - minus) / 2e-9
        assert jac == pytest.approx(fd, rel=1e-6, abs=1e-6 * 1e5)


def _settle(cargo: Cargo6Dof, u: np.ndarray, ramp_s: float = 0.1, settle_s: float = 0.2, dt: float = 1e-3):
    """From the static equilibrium, ramp the inputs ``u`` in linearly over ``ramp_s`` and hold them ``settle_s``."""
    x = cargo.initial_state()
    n_ramp = round(ramp_s / dt)
    for k in range(n_ramp + round(settle_s / dt)):
        x = cargo.step(x, u * min(1.0, (k + 1) / n_ramp), dt)
    return x


@pytest.mark.slow
def test_braking_at_0_8_g_holds_without_creep() -> None:
    """EN 12195-1 c_x = 0.8 g braking, mu = 0.3: below the friction limit (utilisation 7.85 / 11.92 = 0.66). Once
    the start transient has died (0.3 s), over the next 0.5 s: no slip at all (anchors untouched, slip path constant
    to the bit), position and tensions constant to 1e-12 m / 1e-6 N (the regularised Coulomb law of before crept at
    8.75e-5 m/s here, and its tensions drifted 60 N/s).

    The cargo sits at the elastic pre-sliding displacement of the stick springs: the friction resultant is
    ``-k_t`` times the mean anchor deflection of the corners (exact at rest), 2.35 um for the 23.5 kN that the
    friction carries (k_t = 1e10 N/m)."""
    cargo = Cargo6Dof(Cargo6DofParams())
    u = make_inputs(a_longitudinal_m_per_s2=-0.8 * 9.81)
    x = _settle(cargo, u)
    out0 = cargo.outputs(x, u)
    anchors0 = cargo.anchors_m(x).copy()
    for _ in range(25):
        x = cargo.step(x, u, 0.02)
    out = cargo.outputs(x, u)
    assert np.array_equal(cargo.anchors_m(x), anchors0)
    assert out.slip_path_m == out0.slip_path_m
    assert list(cargo.contact_states(x)) == [STICK] * 4
    assert np.max(np.abs(out.displacement_m - out0.displacement_m)) < 1e-12
    assert np.max(np.abs(out.rope_tensions_N - out0.rope_tensions_N)) < 1e-6
    assert not out.sliding and not out.tipping
    ev = cargo.evaluate(x, u)
    deflection = ev.contact_positions_m[:, :2] - cargo.anchors_m(x)
    friction = ev.contact_forces_N[:, :2].sum(axis=0)
    assert friction == pytest.approx(-cargo.params.stick_stiffness_N_per_m * deflection.mean(axis=0), rel=1e-6,
                                     abs=1e-3)
    assert friction[0] == pytest.approx(-3000.0 * 0.8 * 9.81, rel=2e-3)  # the ropes carry ~ 0.1 %
    assert deflection.mean(axis=0)[0] == pytest.approx(2.35e-6, rel=5e-3)


def _grade_run(cargo: Cargo6Dof, duration_s: float, dt: float) -> tuple[float, float, float]:
    """At rest on a 5 % grade (gravity tilted, pitch = atan 0.05): (slip path, displacement change, largest tension
    change) over ``duration_s`` after a 0.3 s settle."""
    u = make_inputs(pitch_platform_rad=math.atan(0.05))
    x = _settle(cargo, u)
    out0 = cargo.outputs(x, u)
    for _ in range(round(duration_s / dt)):
        x = cargo.step(x, u, dt)
    out = cargo.outputs(x, u)
    return (out.slip_path_m - out0.slip_path_m, float(np.max(np.abs(out.displacement_m - out0.displacement_m))),
            float(np.max(np.abs(out.rope_tensions_N - out0.rope_tensions_N))))


@pytest.mark.slow
def test_at_rest_on_a_5_percent_grade_nothing_moves() -> None:
    """Issue 17 check, short form (0.5 s; the 60 s form is the slow test below): slip 0, no displacement or tension
    drift (1e-12 m, 1e-6 N)."""
    slip, moved, tension_drift = _grade_run(Cargo6Dof(Cargo6DofParams()), 0.5, 0.05)
    assert slip == 0.0 and moved < 1e-12 and tension_drift < 1e-6


@pytest.mark.slow
def test_at_rest_on_a_5_percent_grade_for_60_s_slip_is_below_1_um() -> None:
    """Issue 17 check: 60 s at rest on a 5 % grade: slip < 1 um (measured: 0) and no tension drift. Run with a
    0.5 ms substep (yaw stick mode omega h = 1.6 < 2, stable; a quarter of the default's cost): a held cargo is a
    fixed point of the integrator whatever the substep, and the default substep gives the same zeros (report of
    issue 17)."""
    slip, moved, tension_drift = _grade_run(Cargo6Dof(Cargo6DofParams(max_substep_s=5e-4)), 60.0, 0.5)
    assert slip < 1e-6 and slip == 0.0
    assert moved < 1e-12 and tension_drift < 1e-6


def _ramp_onset(cargo: Cargo6Dof, jerk_m_per_s3: float, start_fraction: float) -> tuple[float, float]:
    """Braking ramp ``a(t) = a0 + jerk t`` (a0 = start_fraction a*, reached in 0.1 s and held 0.1 s before):
    (a at the first output with ``sliding``, a*). Inputs held at the step's midpoint value."""
    a_star = an.sliding_onset_acceleration_m_per_s2(cargo, np.array([-1.0, 0.0, 0.0]))
    a0 = start_fraction * a_star
    x = _settle(cargo, make_inputs(a_longitudinal_m_per_s2=-a0), 0.1, 0.1) if a0 > 0.0 else cargo.initial_state()
    dt = 1e-3
    for k in range(round(1.5 * (1.0 - start_fraction) * a_star / jerk_m_per_s3 / dt) + 200):
        x = cargo.step(x, make_inputs(a_longitudinal_m_per_s2=-(a0 + jerk_m_per_s3 * (k + 0.5) * dt)), dt)
        a = a0 + jerk_m_per_s3 * (k + 1) * dt
        if cargo.outputs(x, make_inputs(a_longitudinal_m_per_s2=-a)).sliding:
            return a, a_star
    raise AssertionError(f"no sliding up to {a:.3f} m/s2 (a* = {a_star:.3f})")


@pytest.mark.slow
@pytest.mark.parametrize(
    ("jerk", "start_fraction"),
    [pytest.param(15.0, 0.0, id="15 m/s3 from rest"), pytest.param(1.5, 0.95, id="1.5 m/s3 from 0.95 a*"),
     pytest.param(0.15, 0.97, id="0.15 m/s3 from 0.97 a*", marks=pytest.mark.slow)],
)
def test_ramps_of_any_slope_start_sliding_within_half_a_percent_of_the_friction_limit(
    jerk: float, start_fraction: float
) -> None:
    """Issue 17 check: onset of the ``sliding`` flag within 0.5 % of a* = mu N / m - H / m (the FMU's
    ``a_sliding_longitudinal``) for 15, 1.5 and 0.15 m/s^3 (measured +0.21 %, +0.05 %, +0.04 %: the steeper the ramp,
    the more of the cargo's own inertia lags). The slow ramps start from a held 0.95 / 0.97 a* (nothing below the
    onset depends on the way there: no creep, see the 0.8 g test), which saves 60 s of simulated ramp."""
    onset, a_star = _ramp_onset(Cargo6Dof(Cargo6DofParams()), jerk, start_fraction)
    assert onset == pytest.approx(a_star, rel=0.005)
    assert onset >= a_star * (1.0 - 1e-4)  # never before the friction limit


@pytest.mark.slow
def test_sliding_is_coulomb_and_the_cargo_sticks_again_when_the_load_drops() -> None:
    """Step to 1.3 a* and hold: every corner slips, the friction resultant is mu sum N_j (Coulomb, 1e-9) against the
    motion; back to 0.5 a*: the corners stick again (no slip over the next 0.5 s, anchors fixed), the cargo held
    off-centre by the friction (the ropes' pull below mu N)."""
    cargo = Cargo6Dof(Cargo6DofParams())
    a_star = an.sliding_onset_acceleration_m_per_s2(cargo, np.array([-1.0, 0.0, 0.0]))
    u = make_inputs(a_longitudinal_m_per_s2=-1.3 * a_star)
    x = cargo.initial_state()
    for _ in range(30):
        x = cargo.step(x, u, 1e-3)
    out = cargo.outputs(x, u)
    assert out.sliding and list(cargo.contact_states(x)) == [SLIP] * 4
    ev = cargo.evaluate(x, u)
    friction = ev.contact_forces_N[:, :2].sum(axis=0)
    assert np.linalg.norm(friction) == pytest.approx(cargo.params.friction_coefficient * ev.contact_normal_N.sum(),
                                                     rel=1e-9)
    assert friction[0] < 0.0 < x[7]  # sliding forward, friction backward
    back = make_inputs(a_longitudinal_m_per_s2=-0.5 * a_star)
    for _ in range(300):
        x = cargo.step(x, back, 1e-3)
    out = cargo.outputs(x, back)
    assert not out.sliding and list(cargo.contact_states(x)) == [STICK] * 4
    anchors, path = cargo.anchors_m(x).copy(), out.slip_path_m
    for _ in range(50):
        x = cargo.step(x, back, 1e-2)
    assert np.array_equal(cargo.anchors_m(x), anchors) and cargo.outputs(x, back).slip_path_m == path
    assert out.sliding_distance_m > 1e-3  # it slid a millimetre or more and stays there


def test_per_point_and_vectorised_law_agree_bit_for_bit() -> None:
    """The float functions (reference for a port, fast path for <= 8 points) and the numpy ones (fine grids) do the
    same operations: random stick, slip and open points give identical numbers."""
    from cargo_cosim.physics.cargo6dof_contact import friction_point, return_map_point

    rng = np.random.default_rng(17)
    n = 400
    normal = np.where(rng.random(n) < 0.2, 0.0, rng.uniform(1e3, 1e4, n))
    p = rng.normal(0.0, 1.0, (n, 2))
    anchors = p + rng.normal(0.0, 3e-6, (n, 2))
    v = rng.normal(0.0, 1e-3, (n, 2)) * (rng.random((n, 1)) < 0.5)
    new, states, slip = return_map(LAW, normal, p, anchors)
    f, e1, w1, w2, at_cone = friction_forces(LAW, normal, p - new, v)
    assert {OPEN, STICK, SLIP} <= set(states.tolist()) and 0 < at_cone.sum() < n
    for j in range(n):
        ax, ay, state, s = return_map_point(LAW, normal[j], p[j, 0], p[j, 1], anchors[j, 0], anchors[j, 1])
        assert (ax, ay, state, s) == (new[j, 0], new[j, 1], states[j], slip[j])
        fx, fy, ex, ey, u1, u2, cone = friction_point(LAW, normal[j], p[j, 0] - ax, p[j, 1] - ay, v[j, 0], v[j, 1])
        assert (fx, fy, ex, ey, u1, u2, cone) == (f[j, 0], f[j, 1], e1[j, 0], e1[j, 1], w1[j], w2[j], at_cone[j])
