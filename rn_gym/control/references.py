"""The task's side of an episode: what a controller is told at each step, and the task error.

Inspection follows an attitude reference, PTP a goal configuration, deployment nothing (its
path is the controller's own). ``rn-gym reproduce`` and the envs share these references.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property
from typing import Protocol

import numba
import numpy as np

from rn_gym.control.control_input import ControlInput
from rn_gym.control.time_scaling import quintic
from rn_gym.physics.robot_state import RobotState
from rn_gym.physics.rotations import axis_angle_matrix, rotation_vector, so3_exp, so3_log


@numba.njit(cache=True)
def _attitude_tracking(
    turn_world: np.ndarray,
    s: float,
    s_rate: float,
    rotation_start_world: np.ndarray,
    tool_rotation_world: np.ndarray,
    base_rotation_world: np.ndarray,
    out: np.ndarray,
) -> float:
    """The inspection reference at progress ``s`` (rate ``s_rate``) of its time scaling, against
    the tool's attitude: ``R_ref = Exp(turn s) R_start``, the error ``Log(R_ref R_tool^T)`` and
    the rate ``turn s_rate`` (world), written into ``out`` on the current base axes
    (``R_base^T``); returns the error's angle. Compiled (numba): the dozen NumPy and pinocchio
    calls it replaces cost more than their arithmetic at every step."""
    turn = so3_exp(turn_world * s)
    reference = np.zeros((3, 3))
    error_rotation = np.zeros((3, 3))
    for i in range(3):
        for j in range(3):
            for k in range(3):
                reference[i, j] += turn[i, k] * rotation_start_world[k, j]
    for i in range(3):
        for j in range(3):
            for k in range(3):
                error_rotation[i, j] += reference[i, k] * tool_rotation_world[j, k]
    error_world = so3_log(error_rotation)
    for i in range(3):
        out[i] = out[3 + i] = 0.0
        for k in range(3):
            out[i] += base_rotation_world[k, i] * error_world[k]
            out[3 + i] += base_rotation_world[k, i] * turn_world[k] * s_rate
    return math.sqrt(error_world[0] ** 2 + error_world[1] ** 2 + error_world[2] ** 2)


class Reference(Protocol):
    """The task's side of an episode."""

    def control_input(self, state: RobotState) -> ControlInput:
        """What the controller may read at the robot's ``state``."""

    def task_error_deg(self, t: float, q: np.ndarray, tool_rotation_world: np.ndarray) -> float:
        """The task error at time ``t`` (deg); NaN when the task has none."""


@dataclass(frozen=True)
class AttitudeReference:
    """Inspection (paper 4.1): the tool turns by ``angle`` about the fixed world axis
    ``axis_world`` on a quintic over ``duration`` from its attitude ``tool_rotation_start_world``."""

    tool_rotation_start_world: np.ndarray
    axis_world: np.ndarray
    angle: float
    duration: float

    def rotation_world(self, t: float) -> np.ndarray:
        """Reference tool rotation (tool frame to world) at time ``t``."""
        s, _ = quintic(t, self.duration)
        return axis_angle_matrix(self.axis_world, self.angle * s) @ self.tool_rotation_start_world

    @cached_property
    def rotation_vector_world(self) -> np.ndarray:
        """The whole turn as a rotation vector (``axis * angle``, rad, world)."""
        return self.axis_world * self.angle

    def angular_velocity_world(self, t: float) -> np.ndarray:
        """Reference tool angular velocity (rad/s, world) at time ``t``."""
        return self.rotation_vector_world * quintic(t, self.duration)[1]

    def error_world(self, t: float, tool_rotation_world: np.ndarray) -> np.ndarray:
        """Rotation vector (rad, world) taking the tool's attitude to the reference."""
        return rotation_vector(self.rotation_world(t) @ tool_rotation_world.T)

    def tracking_base(
        self, t: float, tool_rotation_world: np.ndarray, base_rotation_world: np.ndarray
    ) -> tuple[np.ndarray, float]:
        """What every env step and controller step reads at ``t``: ``[error, w_ref]`` (6,), the
        orientation error (:meth:`error_world`, rad) and the reference angular velocity
        (:meth:`angular_velocity_world`, rad/s), both in the current base frame, and the
        error's angle (rad); the same values to rounding, in one compiled call
        (:func:`_attitude_tracking`)."""
        s, s_rate = quintic(t, self.duration)
        out = np.empty(6)
        angle = _attitude_tracking(
            self.rotation_vector_world,
            s,
            s_rate,
            self._rotation_start_world,
            np.ascontiguousarray(tool_rotation_world),
            np.ascontiguousarray(base_rotation_world),
            out,
        )
        return out, angle

    @cached_property
    def _rotation_start_world(self) -> np.ndarray:
        return np.ascontiguousarray(self.tool_rotation_start_world, dtype=float)

    def control_input(self, state: RobotState) -> ControlInput:
        tracking, _ = self.tracking_base(state.t, state.tool_rotation_world, state.base_rotation_world)
        return ControlInput(
            state.t,
            state.q,
            state.qdot,
            orientation_error_base=tracking[:3],
            angular_velocity_ref_base=tracking[3:],
        )

    def task_error_deg(self, t: float, q: np.ndarray, tool_rotation_world: np.ndarray) -> float:
        return float(np.degrees(np.linalg.norm(self.error_world(t, tool_rotation_world))))


@dataclass(frozen=True)
class GoalReference:
    """Point-to-point (paper 4.3): reach ``q_goal``; the error is the worst joint's (deg)."""

    q_goal: np.ndarray

    def control_input(self, state: RobotState) -> ControlInput:
        return ControlInput(state.t, state.q, state.qdot, q_goal=self.q_goal)

    def task_error_deg(self, t: float, q: np.ndarray, tool_rotation_world: np.ndarray) -> float:
        return float(np.degrees(np.max(np.abs(q - self.q_goal))))


class FreeReference:
    """Deployment (paper 4.2): no reference; the path is the controller's own."""

    def control_input(self, state: RobotState) -> ControlInput:
        return ControlInput(state.t, state.q, state.qdot)

    def task_error_deg(self, t: float, q: np.ndarray, tool_rotation_world: np.ndarray) -> float:
        return float("nan")
