"""Tests of the rope model (paper Eq. 9-11) and the rope stiffness matrices."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg

from cargo_cosim.physics.errors import ParameterError
from cargo_cosim.physics.ropes import (
    RopeParams,
    nominal_rest_lengths_m,
    polyester_modulus_Pa,
    rope_stiffness_matrices_N_per_m,
    rope_stiffness_matrix_N_per_m,
    rope_tensions_N,
    rope_wrench_on_cargo,
    spatial_stiffness_matrix,
    strength_N,
    vertical_stiffness_N_per_m,
    vertical_stiffness_paper_angles_N_per_m,
)
from cargo_cosim.physics.securing_geometry import (
    default_geometry,
    homogeneous_transform,
    rope_lengths_m,
    rope_unit_vectors,
)


def test_modulus_eq9_exact():
    # Eq. 9: E = 110 * 98 * 1.38 MPa = 14876.4 MPa.
    assert polyester_modulus_Pa() == pytest.approx(14876.4e6, rel=1e-14)
    assert RopeParams().E_Pa == polyester_modulus_Pa()


def test_pretension_eq10():
    # Eq. 10 with the exact E: 14876.4e6 * 1e-4 * 0.015 = 22314.6 N.
    assert RopeParams().pretension_N == pytest.approx(22314.6, rel=1e-12)
    # The paper's 22.34 kN uses E = 14.9 GPa (22350 N): equal to the printed rounding (0.05 %).
    assert RopeParams(E_Pa=14.9e9).pretension_N == pytest.approx(22.34e3, rel=5e-4)


def test_strength_eq11():
    # Eq. 11: S_p = 5000 kg * 9.8 / (2 * 1) = 24.5 kN.
    assert strength_N() == pytest.approx(24500.0, rel=1e-12)
    assert strength_N(5000.0, k_p=2.0, k_r=1.5) == pytest.approx(24500.0 / 1.5, rel=1e-12)


def test_tension_law_is_linear_and_tension_only():
    rope = RopeParams(damping_Ns_per_m=100.0)
    rest = np.array([1.0, 2.0, 1.0])
    # at the rest length: the pretension; stretched by 1 mm on a 1 m rope: + EA * 1e-3
    lengths = np.array([1.0, 2.0, 1.001])
    expected = rope.pretension_N + np.array([0.0, 0.0, rope.EA_N * 1e-3])
    np.testing.assert_allclose(rope_tensions_N(lengths, rest, rope), expected, rtol=1e-12)
    # shortened by more than the pretension strain (1.5 %): slack, tension exactly 0
    assert rope_tensions_N(np.array([0.98]), np.array([1.0]), rope)[0] == 0.0
    # damping along the rope adds c dL/dt
    t = rope_tensions_N(np.array([1.0]), np.array([1.0]), rope, rate_m_per_s=np.array([0.5]))
    assert t[0] == pytest.approx(rope.pretension_N + 50.0, rel=1e-12)


def _central_jacobian(fun, n, step):
    cols = []
    for j in range(n):
        e = np.zeros(n)
        e[j] = step
        cols.append((fun(e) - fun(-e)) / (2.0 * step))
    return np.column_stack(cols)


def _perturbed(transform, delta):
    """Pose perturbed by dp = delta[:3] and a platform-frame rotation vector delta[3:] (R -> exp([dphi]x) R)."""
    t = np.array(transform, dtype=float)
    dphi = delta[3:]
    skew = np.array([[0, -dphi[2], dphi[1]], [dphi[2], 0, -dphi[0]], [-dphi[1], dphi[0], 0]])
    t[:3, :3] = scipy.linalg.expm(skew) @ t[:3, :3]
    t[:3, 3] += delta[:3]
    return t


POSES = {
    "nominal": (0.0, 0.0, 0.595, 0.0, 0.0, 0.0),
    "general": (0.004, -0.003, 0.597, 0.004, -0.003, 0.005),
}


@pytest.mark.parametrize("pose", POSES.values(), ids=POSES.keys())
def test_translational_stiffness_matches_finite_differences(pose):
    # K = -d(sum f_i)/dp with f_i = -T_i u_i (derivation in ropes' docstring); central differences, rel 1e-5.
    g, rope = default_geometry(), RopeParams()
    t = homogeneous_transform(*pose)
    rest = nominal_rest_lengths_m(g)
    lengths = rope_lengths_m(g, t)
    tensions = rope_tensions_N(lengths, rest, rope)
    k = rope_stiffness_matrix_N_per_m(rope_unit_vectors(g, t), lengths, tensions, rope, rest)

    def force(dp):
        return rope_wrench_on_cargo(g, _perturbed(t, np.concatenate([dp, np.zeros(3)])), rope)[:3]

    k_fd = -_central_jacobian(force, 3, 1e-6)
    np.testing.assert_allclose(k, k_fd, rtol=0, atol=1e-5 * np.abs(k).max())


@pytest.mark.parametrize("pose", POSES.values(), ids=POSES.keys())
def test_spatial_stiffness_matches_finite_differences_of_the_wrench(pose):
    # 6x6 K = -dW/d(p, phi), including the geometric and moment-arm terms; central differences, rel 1e-5.
    g, rope = default_geometry(), RopeParams()
    t = homogeneous_transform(*pose)
    k = spatial_stiffness_matrix(g, t, rope)
    k_fd = -_central_jacobian(lambda d: rope_wrench_on_cargo(g, _perturbed(t, d), rope), 6, 1e-6)
    np.testing.assert_allclose(k, k_fd, rtol=0, atol=1e-5 * np.abs(k).max())
    if pose == POSES["nominal"]:
        # at the nominal pose the wrench is a pure vertical force (static): K is symmetric there
        np.testing.assert_allclose(k, k.T, rtol=0, atol=1e-9 * np.abs(k).max())


def test_geometric_term_matters_in_the_spatial_stiffness():
    # Without pretension the 6x6 loses the T/L and T [u]x[r]x terms; the difference is of the size T_0 / L ~ 2.4e4 N/m
    # per rope, much more than the FD tolerance, so the FD test above would catch a missing geometric term.
    g = default_geometry()
    t = g.nominal_transform
    with_t0 = spatial_stiffness_matrix(g, t, RopeParams())
    without = spatial_stiffness_matrix(g, t, RopeParams(pretension_strain=1e-12))
    assert np.abs(with_t0 - without).max() > 1e4


def test_slack_rope_has_no_stiffness():
    u = np.array([[0.0, 0.0, 1.0]])
    k = rope_stiffness_matrices_N_per_m(u, np.array([1.0]), np.array([0.0]), RopeParams())
    assert np.all(k == 0.0)


def test_vertical_stiffness_of_the_default_ropes():
    # K_zz = sum EA/L_i0 sin^2 gamma_i + T_0/L_i0 cos^2 gamma_i with gamma = 40.495 deg (x4), 46.048 deg (x2).
    g, rope = default_geometry(), RopeParams()
    k_zz = vertical_stiffness_N_per_m(g, rope)
    sin2 = np.array([0.595 / 0.916254, 0.595 / 0.826480]) ** 2
    length = np.array([0.916254, 0.826480])
    count = np.array([4, 2])
    elastic = np.sum(count * rope.EA_N / length * sin2)
    geometric = np.sum(count * rope.pretension_N / length * (1.0 - sin2))
    assert vertical_stiffness_N_per_m(g, rope, include_geometric=False) == pytest.approx(elastic, rel=1e-5)
    assert k_zz == pytest.approx(elastic + geometric, rel=1e-5)
    assert k_zz == pytest.approx(4.687e6, rel=1e-3)
    assert k_zz == pytest.approx(spatial_stiffness_matrix(g, g.nominal_transform, rope)[2, 2], rel=1e-12)


def test_vertical_stiffness_with_the_papers_angles_is_the_issues_4_34e6():
    # Issue 2: 4.34e6 N/m = 4 EA/l' sin^2(40.5) + 2 EA/l'' sin^2(41.7), E = 14.9 GPa; 54x the paper's k3 = 8e4 N/m.
    k = vertical_stiffness_paper_angles_N_per_m()
    assert k == pytest.approx(4.34e6, rel=5e-4)
    assert k / 8e4 == pytest.approx(54.2, abs=0.05)


@pytest.mark.parametrize(
    "kwargs, name",
    [
        (dict(A_m2=0.0), "A_m2"),
        (dict(A_m2=-1e-4), "A_m2"),
        (dict(E_Pa=0.0), "E_Pa"),
        (dict(E_Pa=float("nan")), "E_Pa"),
        (dict(pretension_strain=-0.01), "pretension_strain"),
        (dict(damping_Ns_per_m=-1.0), "damping_Ns_per_m"),
    ],
    ids=["zero area", "negative area", "zero E", "nan E", "negative strain", "negative damping"],
)
def test_bad_rope_parameters_are_rejected(kwargs, name):
    with pytest.raises(ParameterError, match=name):
        RopeParams(**kwargs)


def test_bad_tension_inputs_are_rejected():
    rope = RopeParams()
    with pytest.raises(ParameterError, match="lengths_m"):
        rope_tensions_N(np.array([0.0]), np.array([1.0]), rope)
    with pytest.raises(ParameterError, match="rest_lengths_m"):
        rope_tensions_N(np.array([1.0, 1.0]), np.array([1.0]), rope)
    with pytest.raises(ParameterError, match="nominal_load_kg"):
        strength_N(nominal_load_kg=-5000.0)
    with pytest.raises(ParameterError, match="modulus_cN_per_dtex"):
        polyester_modulus_Pa(0.0)
