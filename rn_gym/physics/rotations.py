"""Rotation helpers: pybullet quaternions [x, y, z, w], rotation matrices and rotation vectors."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin


def matrix_to_quaternion(rotation: np.ndarray) -> np.ndarray:
    """Unit quaternion [x, y, z, w] of a rotation matrix."""
    return pin.Quaternion(rotation).coeffs().copy()


def rotation_vector(rotation: np.ndarray) -> np.ndarray:
    """Rotation vector (axis * angle, rad) of a rotation matrix: the SO(3) log."""
    return pin.log3(rotation)


def rotation_angle(rotation_vector: np.ndarray) -> float:
    """The angle of a rotation vector (its norm, in its own unit): ``np.linalg.norm``'s own
    formula for a float vector, ``sqrt(v . v)``, the same to the last bit without its dispatch
    (every env step reads two)."""
    return math.sqrt(rotation_vector.dot(rotation_vector))


def axis_angle_matrix(axis: np.ndarray, angle: float) -> np.ndarray:
    """Rotation by ``angle`` rad about the unit vector ``axis``: the SO(3) exp."""
    return pin.exp3(np.asarray(axis, dtype=float) * angle)
