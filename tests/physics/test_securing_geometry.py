"""Tests of the 6-SPS securing geometry (paper Eq. 1-8, Table 1)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cargo_cosim.physics.errors import ParameterError
from cargo_cosim.physics.securing_geometry import (
    DegenerateRopeError,
    SecuringGeometry,
    default_geometry,
    homogeneous_transform,
    paper_eq8_angles_rad,
    pose_from_transform,
    rope_angles_to_platform_rad,
    rope_lengths_m,
    rope_unit_vectors,
    rope_vectors_m,
    rotation_matrix,
)

# Table 1 of the paper, mm.
TABLE1_MM = np.array([916.254, 826.480, 916.254, 916.254, 826.480, 916.254])


def test_default_geometry_reproduces_table1_within_0_001_mm():
    # Paper Table 1: 916.254 mm (ropes 1, 3, 4, 6), 826.480 mm (ropes 2, 5); the issue asks for 0.001 mm.
    g = default_geometry()
    lengths_mm = rope_lengths_m(g, g.nominal_transform) * 1e3
    np.testing.assert_allclose(lengths_mm, TABLE1_MM, rtol=0.0, atol=1e-3)


def test_gamma_1_is_40_5_deg_to_the_papers_rounding():
    # Eq. 8: gamma_1 = arcsin(h / l_6) ~ 40.5 deg, printed to 0.1 deg.
    g = default_geometry()
    gamma_1, _, _ = paper_eq8_angles_rad(g)
    assert abs(math.degrees(gamma_1) - 40.5) <= 0.05
    # the rope's own angle to the deck is the same quantity for the corner ropes
    angles = rope_angles_to_platform_rad(g, g.nominal_transform)
    np.testing.assert_allclose(angles[[0, 2, 3, 5]], gamma_1, rtol=0, atol=1e-12)


def test_gamma_2_and_gamma_3_of_the_consistent_geometry():
    # Derivation (module docstring): rope 2 rises h over l_2, so its angle to the deck is arcsin(h / l_2) = 46.05 deg;
    # the paper's arcsin(d_2 / l_2) is the complement (43.95 deg); gamma_3 = arccos(d_1 / (l_1 cos gamma_1)) = 55.41.
    g = default_geometry()
    _, gamma_2_paper_formula, gamma_3 = paper_eq8_angles_rad(g)
    angles_deg = np.degrees(rope_angles_to_platform_rad(g, g.nominal_transform))
    assert angles_deg[1] == pytest.approx(46.05, abs=0.005)
    assert math.degrees(gamma_2_paper_formula) == pytest.approx(90.0 - angles_deg[1], abs=1e-9)
    assert math.degrees(gamma_3) == pytest.approx(55.41, abs=0.005)


def test_table1_alone_fixes_gap_x():
    # l'^2 - l''^2 = d_1^2 (corner and middle ropes share d_2 and h).
    assert default_geometry().gap_x_m == pytest.approx(math.sqrt(0.916254**2 - 0.826480**2), abs=1e-7)


def test_anchor_layout_follows_eq3_eq4():
    g = SecuringGeometry(2.0, 1.0, 0.5, 0.3, 0.4)
    b = g.anchors_cargo_m
    big_b = g.anchors_platform_m
    np.testing.assert_allclose(b[0], [1.0, 0.5, 0.0])  # b_1 = (r cos a2, r sin a2, 0): top corner
    np.testing.assert_allclose(b[1], [0.0, 0.5, 0.0])  # b_2 = (0, d/2, 0)
    np.testing.assert_allclose(big_b[1], [0.0, 0.9, 0.0])  # B_2 = (0, d/2 + d_2, 0)
    np.testing.assert_allclose(big_b[3], [-1.3, -0.9, 0.0])  # B_4 = (-R cos a1, -R sin a1, 0)
    # Eq. 3/4 symmetry: b_4 = -b_1, B_6 = mirror of B_1 in y
    np.testing.assert_allclose(b[3], -b[0])
    np.testing.assert_allclose(big_b[5], big_b[0] * [1, -1, 1])


def test_rotation_convention_is_zyx():
    # R = Rz(yaw) Ry(pitch) Rx(roll): a pure yaw of 90 deg maps x to y; the order matters for combined angles.
    np.testing.assert_allclose(rotation_matrix(0.0, 0.0, math.pi / 2) @ [1, 0, 0], [0, 1, 0], atol=1e-15)
    roll, pitch, yaw = 0.3, -0.2, 0.7
    rx = np.array([[1, 0, 0], [0, math.cos(roll), -math.sin(roll)], [0, math.sin(roll), math.cos(roll)]])
    ry = np.array([[math.cos(pitch), 0, math.sin(pitch)], [0, 1, 0], [-math.sin(pitch), 0, math.cos(pitch)]])
    rz = np.array([[math.cos(yaw), -math.sin(yaw), 0], [math.sin(yaw), math.cos(yaw), 0], [0, 0, 1]])
    np.testing.assert_allclose(rotation_matrix(roll, pitch, yaw), rz @ ry @ rx, atol=1e-15)
    pose = (0.01, -0.02, 0.6, roll, pitch, yaw)
    np.testing.assert_allclose(pose_from_transform(homogeneous_transform(*pose)), pose, atol=1e-14)


def test_rope_vectors_match_eq5_at_a_general_pose():
    # Eq. 5: l_i = (d11 b_ix + d12 b_iy + X_p - B_ix, ..., d31 b_ix + d32 b_iy + Z_p) (b_iz = 0, B_iz = 0).
    g = default_geometry()
    t = homogeneous_transform(0.02, -0.01, 0.61, 0.03, -0.02, 0.05)
    d, p = t[:3, :3], t[:3, 3]
    expected = np.array(
        [
            [
                d[0, 0] * bi[0] + d[0, 1] * bi[1] + p[0] - big_bi[0],
                d[1, 0] * bi[0] + d[1, 1] * bi[1] + p[1] - big_bi[1],
                d[2, 0] * bi[0] + d[2, 1] * bi[1] + p[2],
            ]
            for bi, big_bi in zip(g.anchors_cargo_m, g.anchors_platform_m)
        ]
    )
    np.testing.assert_allclose(rope_vectors_m(g, t), expected, rtol=0, atol=1e-15)
    u = rope_unit_vectors(g, t)
    np.testing.assert_allclose(np.linalg.norm(u, axis=1), 1.0, atol=1e-15)


def test_pose_that_makes_a_rope_zero_names_pose_and_rope():
    g = default_geometry()
    # translate the cargo so that b_1 lands on B_1 (x = d_1, y = d_2, z = 0)
    t = homogeneous_transform(g.gap_x_m, g.gap_y_m, 0.0, 0.0, 0.0, 0.0)
    with pytest.raises(DegenerateRopeError, match=r"rope 1 at pose \(x_m=0\.39554.*z_m=0") as info:
        rope_lengths_m(g, t)
    assert isinstance(info.value, ParameterError) and isinstance(info.value, ValueError)
    assert info.value.rope_index == 0


@pytest.mark.parametrize(
    "kwargs, name",
    [
        (dict(cargo_length_m=0.0), "cargo_length_m"),
        (dict(cargo_width_m=-1.0), "cargo_width_m"),
        (dict(cargo_height_m=float("nan")), "cargo_height_m"),
        (dict(gap_x_m=-0.1), "gap_x_m"),
        (dict(gap_y_m=float("inf")), "gap_y_m"),
    ],
    ids=["zero length", "negative width", "nan height", "negative gap x", "infinite gap y"],
)
def test_bad_geometry_is_rejected(kwargs, name):
    base = dict(cargo_length_m=3.4, cargo_width_m=0.95, cargo_height_m=0.595, gap_x_m=0.4, gap_y_m=0.57)
    base.update(kwargs)
    with pytest.raises(ParameterError, match=name):
        SecuringGeometry(**base)


def test_non_rigid_transform_is_rejected():
    g = default_geometry()
    t = g.nominal_transform.copy()
    t[0, 0] = 2.0
    with pytest.raises(ParameterError, match="orthonormal"):
        rope_lengths_m(g, t)
    with pytest.raises(ParameterError, match="roll_rad"):
        homogeneous_transform(0, 0, 0, float("nan"), 0, 0)
