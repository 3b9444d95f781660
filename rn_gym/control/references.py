"""The task's side of an episode: what a controller is told at each step, and the task error.

Inspection follows an attitude reference, PTP a goal configuration, deployment nothing (its
path is the controller's own). ``rn-gym reproduce`` and the envs share these references.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from rn_gym.control.control_input import ControlInput
from rn_gym.control.time_scaling import quintic
from rn_gym.physics.robot_state import RobotState
from rn_gym.physics.rotations import axis_angle_matrix, rotation_vector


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

    def angular_velocity_world(self, t: float) -> np.ndarray:
        """Reference tool angular velocity (rad/s, world) at time ``t``."""
        return self.axis_world * self.angle * quintic(t, self.duration)[1]

    def error_world(self, t: float, tool_rotation_world: np.ndarray) -> np.ndarray:
        """Rotation vector (rad, world) taking the tool's attitude to the reference."""
        return rotation_vector(self.rotation_world(t) @ tool_rotation_world.T)

    def control_input(self, state: RobotState) -> ControlInput:
        to_base = state.base_rotation_world.T
        return ControlInput(
            state.t,
            state.q,
            state.qdot,
            orientation_error_base=to_base @ self.error_world(state.t, state.tool_rotation_world),
            angular_velocity_ref_base=to_base @ self.angular_velocity_world(state.t),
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
