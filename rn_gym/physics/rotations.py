"""Rotation helpers: pybullet quaternions [x, y, z, w], rotation matrices and rotation vectors.

The SO(3) exp and log come twice, on purpose: pinocchio's (:func:`rotation_vector`,
:func:`axis_angle_matrix`), the cheapest to call from Python, and compiled ones
(:func:`so3_exp`, :func:`so3_log`, numba) for the compiled kernels that make the envs'
per-step quantities (the base deviation, the inspection's orientation error) in one call each,
where a NumPy or pinocchio call per operation cost more than the arithmetic. A test holds the
compiled ones to the rotation they invert (1e-15, or 1e-13 of the angle) and to pinocchio's
(1e-15 for the exp; 1e-11 of the angle for the log, whose pinocchio form strays about 5e-12 just
below pi), near 0 and near pi included.
"""

from __future__ import annotations

import math

import numba
import numpy as np
import pinocchio as pin

_SERIES_BELOW_RAD = 1e-4  # below this angle sin(t)/t and its kin are taken from their series
_NEAR_PI_COSINE = -0.99  # below this cos(angle), log3 reads the axis from the symmetric part


def matrix_to_quaternion(rotation: np.ndarray) -> np.ndarray:
    """Unit quaternion [x, y, z, w] of a rotation matrix."""
    return pin.Quaternion(rotation).coeffs().copy()


@numba.njit(cache=True)
def so3_exp(phi: np.ndarray) -> np.ndarray:
    """The rotation matrix ``Exp(phi)`` of the rotation vector ``phi`` (Rodrigues:
    ``E + sin t / t K + (1 - cos t) / t^2 K^2``, ``K = [phi x]``, ``t = |phi|``)."""
    x, y, z = phi[0], phi[1], phi[2]
    t2 = x * x + y * y + z * z
    t = math.sqrt(t2)
    if t < _SERIES_BELOW_RAD:
        a, b = 1.0 - t2 / 6.0, 0.5 - t2 / 24.0
    else:
        a, b = math.sin(t) / t, (1.0 - math.cos(t)) / t2
    rotation = np.empty((3, 3))
    rotation[0, 0] = 1.0 - b * (y * y + z * z)
    rotation[1, 1] = 1.0 - b * (x * x + z * z)
    rotation[2, 2] = 1.0 - b * (x * x + y * y)
    rotation[0, 1], rotation[1, 0] = b * x * y - a * z, b * x * y + a * z
    rotation[0, 2], rotation[2, 0] = b * x * z + a * y, b * x * z - a * y
    rotation[1, 2], rotation[2, 1] = b * y * z - a * x, b * y * z + a * x
    return rotation


@numba.njit(cache=True)
def so3_log(rotation: np.ndarray) -> np.ndarray:
    """The rotation vector ``Log(R)`` (axis * angle, angle in [0, pi]) of a rotation matrix. The
    angle is ``atan2(|v|, (tr R - 1) / 2)`` with ``v`` the vee of R's antisymmetric part
    (``sin t`` times the axis), accurate at small angles; near pi, where ``v`` vanishes, the
    axis is read from R's symmetric part, its sign from ``v``."""
    r = rotation
    vx, vy, vz = 0.5 * (r[2, 1] - r[1, 2]), 0.5 * (r[0, 2] - r[2, 0]), 0.5 * (r[1, 0] - r[0, 1])
    cosine = 0.5 * (r[0, 0] + r[1, 1] + r[2, 2] - 1.0)
    sine = math.sqrt(vx * vx + vy * vy + vz * vz)
    angle = math.atan2(sine, cosine)
    out = np.empty(3)
    if cosine > _NEAR_PI_COSINE:
        scale = 1.0 + angle * angle / 6.0 if angle < _SERIES_BELOW_RAD else angle / sine
        out[0], out[1], out[2] = scale * vx, scale * vy, scale * vz
        return out
    # R + R^T = 2 cos t E + 2 (1 - cos t) a a^T: the axis from the column of the largest diagonal
    i = 0
    for k in range(1, 3):
        if r[k, k] > r[i, i]:
            i = k
    column = np.empty(3)
    for k in range(3):
        column[k] = 0.5 * (r[k, i] + r[i, k])
    column[i] -= cosine
    norm = math.sqrt(column[0] ** 2 + column[1] ** 2 + column[2] ** 2)
    sign = 1.0 if column[0] * vx + column[1] * vy + column[2] * vz >= 0.0 else -1.0
    for k in range(3):
        out[k] = sign * angle * column[k] / norm
    return out


def rotation_vector(rotation: np.ndarray) -> np.ndarray:
    """Rotation vector (axis * angle, rad) of a rotation matrix: the SO(3) log."""
    return pin.log3(rotation)


def axis_angle_matrix(axis: np.ndarray, angle: float) -> np.ndarray:
    """Rotation by ``angle`` rad about the unit vector ``axis``: the SO(3) exp."""
    return pin.exp3(np.asarray(axis, dtype=float) * angle)
