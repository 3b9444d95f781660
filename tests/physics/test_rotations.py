"""The compiled SO(3) exp and log against pinocchio's, from zero through the series' edge to pi,
and the compiled kernels built on them against their NumPy definitions."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from rn_gym.control.references import AttitudeReference
from rn_gym.physics.robot_state import base_deviation
from rn_gym.physics.rotations import rotation_vector, so3_exp, so3_log

ANGLES = [0.0, 1e-12, 1e-8, 1e-5, 9.9e-5, 1.01e-4, 1e-3, 0.1, 1.0, 2.0, 3.0, 3.13, np.pi - 1e-3, np.pi - 1e-7]


def rotation_vectors(angle: float, count: int = 40) -> np.ndarray:
    rng = np.random.default_rng(round(angle * 1e6))
    axes = rng.normal(size=(count, 3))
    return axes / np.linalg.norm(axes, axis=1, keepdims=True) * angle


@pytest.mark.parametrize("angle", ANGLES)
def test_the_compiled_exp_is_pinocchios(angle: float) -> None:
    for phi in rotation_vectors(angle):
        np.testing.assert_allclose(so3_exp(phi), pin.exp3(phi), rtol=0, atol=1e-15)


@pytest.mark.parametrize("angle", ANGLES)
def test_the_compiled_log_undoes_the_exp_and_is_pinocchios(angle: float) -> None:
    """To rounding of the rotation matrix (1e-15, or 1e-13 of the angle); pinocchio's own log
    strays up to about 5e-12 just below pi (3.13 rad), hence the looser bound against it."""
    for phi in rotation_vectors(angle):
        rotation = pin.exp3(phi)
        np.testing.assert_allclose(so3_log(rotation), phi, rtol=0, atol=1e-15 + 1e-13 * angle)
        np.testing.assert_allclose(so3_log(rotation), pin.log3(rotation), rtol=0, atol=1e-15 + 1e-11 * angle)


def test_the_log_of_a_half_turn_is_a_half_turn_about_its_axis() -> None:
    for axis in np.eye(3):
        log = so3_log(pin.exp3(axis * np.pi))
        assert np.linalg.norm(log) == pytest.approx(np.pi, abs=1e-12)
        np.testing.assert_allclose(np.abs(log), axis * np.pi, atol=1e-12)


def test_the_base_deviation_is_the_rotation_vector_in_degrees_and_its_norm() -> None:
    for phi in rotation_vectors(0.01):
        deviation = base_deviation(pin.exp3(phi))
        expected = np.degrees(rotation_vector(pin.exp3(phi)))
        np.testing.assert_allclose(deviation[:3], expected, rtol=1e-12)
        assert deviation[3] == pytest.approx(np.linalg.norm(expected), rel=1e-13)


def test_the_compiled_attitude_tracking_is_the_reference_in_the_base_frame() -> None:
    rng = np.random.default_rng(3)
    axis = rng.normal(size=3)
    reference = AttitudeReference(pin.exp3(rng.normal(size=3)), axis / np.linalg.norm(axis), 2.5, 10.0)
    for t in (0.0, 1.3, 5.0, 9.9, 12.0):
        tool, base = pin.exp3(rng.normal(size=3)), pin.exp3(rng.normal(size=3) * 1e-3)
        tracking, angle = reference.tracking_base(t, tool, base)
        error_world = reference.error_world(t, tool)
        np.testing.assert_allclose(tracking[:3], base.T @ error_world, rtol=0, atol=1e-12)
        np.testing.assert_allclose(tracking[3:], base.T @ reference.angular_velocity_world(t), rtol=0, atol=1e-15)
        assert angle == pytest.approx(np.linalg.norm(error_world), abs=1e-12)
