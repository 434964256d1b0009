"""Rigid-body kinematics of the 6-DOF cargo: unit quaternions, rotation matrices, point Jacobians.

Attitude: unit quaternion ``q = (w, x, y, z)`` mapping cargo-frame vectors to the platform frame,
``v_O = R(q) v_cargo`` (no singularity, unlike the Euler angles of Eq. 2, which are only an output). The angular
velocity ``omega`` is kept in cargo-frame components, so the kinematics are ``dq/dt = q (x) (0, omega) / 2`` and the
exact update for ``omega`` held over a step h is ``q+ = q (x) exp(omega h / 2)`` (then renormalised).

Velocity of a cargo point at ``s`` (cargo-frame components, from the centre of mass)::

    v = v_c + R (omega x s) = J(s) [v_c; omega],    J(s) = [I, -R [s]x]   (3 x 6)

so a force ``f`` (platform frame) at that point gives the generalized force ``J^T f = [f; s x (R^T f)]`` (force on
the centre of mass, moment about it in cargo-frame components).
"""

from __future__ import annotations

import math

import numpy as np


def skew(v: np.ndarray) -> np.ndarray:
    """Cross-product matrices (..., 3, 3) with ``skew(v) @ w = v x w``."""
    v = np.asarray(v, dtype=float)
    s = np.zeros(v.shape[:-1] + (3, 3))
    s[..., 0, 1], s[..., 0, 2] = -v[..., 2], v[..., 1]
    s[..., 1, 0], s[..., 1, 2] = v[..., 2], -v[..., 0]
    s[..., 2, 0], s[..., 2, 1] = -v[..., 1], v[..., 0]
    return s


def rotation_from_quaternion(q: np.ndarray) -> np.ndarray:
    """Rotation matrix (3, 3) of the unit quaternion ``q = (w, x, y, z)`` (normalised here)."""
    w, x, y, z = np.asarray(q, dtype=float) / math.sqrt(float(np.dot(q, q)))
    return np.array(
        [
            [1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - w * z), 2.0 * (x * z + w * y)],
            [2.0 * (x * y + w * z), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - w * x)],
            [2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y)],
        ]
    )


def quaternion_multiply(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product ``a (x) b`` of quaternions (w, x, y, z)."""
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return np.array(
        [
            aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
        ]
    )


def quaternion_from_rotation_vector(phi: np.ndarray) -> np.ndarray:
    """``exp(phi / 2)``: the unit quaternion of a rotation by ``|phi|`` rad about ``phi / |phi|``."""
    phi = np.asarray(phi, dtype=float)
    angle = math.sqrt(float(np.dot(phi, phi)))
    if angle < 1e-12:
        return np.array([1.0, 0.5 * phi[0], 0.5 * phi[1], 0.5 * phi[2]])
    s = math.sin(0.5 * angle) / angle
    return np.array([math.cos(0.5 * angle), s * phi[0], s * phi[1], s * phi[2]])


def integrate_quaternion(q: np.ndarray, omega_cargo_rad_per_s: np.ndarray, h_s: float) -> np.ndarray:
    """``q (x) exp(omega h / 2)``, renormalised: exact for a cargo-frame angular velocity held over ``h_s``."""
    out = quaternion_multiply(q, quaternion_from_rotation_vector(np.asarray(omega_cargo_rad_per_s) * h_s))
    return out / math.sqrt(float(np.dot(out, out)))


def quaternion_from_euler(roll_rad: float, pitch_rad: float, yaw_rad: float) -> np.ndarray:
    """Quaternion of ``R = Rz(yaw) Ry(pitch) Rx(roll)`` (the convention of ``securing_geometry``, Eq. 2)."""
    qz = quaternion_from_rotation_vector(np.array([0.0, 0.0, yaw_rad]))
    qy = quaternion_from_rotation_vector(np.array([0.0, pitch_rad, 0.0]))
    qx = quaternion_from_rotation_vector(np.array([roll_rad, 0.0, 0.0]))
    return quaternion_multiply(quaternion_multiply(qz, qy), qx)


def euler_from_rotation(r: np.ndarray) -> tuple[float, float, float]:
    """(roll, pitch, yaw) in rad of ``R = Rz(yaw) Ry(pitch) Rx(roll)``, pitch in [-pi/2, pi/2]."""
    pitch = -math.asin(max(-1.0, min(1.0, float(r[2, 0]))))
    return math.atan2(float(r[2, 1]), float(r[2, 2])), pitch, math.atan2(float(r[1, 0]), float(r[0, 0]))


def point_jacobians(r: np.ndarray, s_cargo_m: np.ndarray) -> np.ndarray:
    """J(s) (n, 3, 6) for the cargo points ``s`` (n, 3) relative to the centre of mass (see module docstring)."""
    n = s_cargo_m.shape[0]
    jac = np.zeros((n, 3, 6))
    jac[:, :, :3] = np.eye(3)
    jac[:, :, 3:] = -r @ skew(s_cargo_m)
    return jac


__all__ = [
    "skew",
    "rotation_from_quaternion",
    "quaternion_multiply",
    "quaternion_from_rotation_vector",
    "integrate_quaternion",
    "quaternion_from_euler",
    "euler_from_rotation",
    "point_jacobians",
]
