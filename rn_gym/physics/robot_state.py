"""The simulated robot's state at one instant, read once from the simulator and shared by every
reader of it (the envs' observation, reward and info; the scenario runner's recording)."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from rn_gym.physics.rotations import rotation_angle, rotation_vector
from rn_gym.physics.simulator import FreeFloatingSimulator


@dataclass(frozen=True)
class RobotState:
    """The simulated robot at time ``t``. Every reset puts the base unrotated at the origin, so
    the world frame is the initial base frame."""

    t: float
    q: np.ndarray
    qdot: np.ndarray
    base_position_world: np.ndarray
    base_rotation_world: np.ndarray  # base frame to world (= initial base frame)
    base_angular_velocity_base: np.ndarray
    tool_position_world: np.ndarray
    tool_rotation_world: np.ndarray

    @cached_property
    def base_deviation_deg_xyz(self) -> np.ndarray:
        """Base rotation since the start: rotation vector (deg) on the initial base axes
        (computed once: the observation, the reward and the info all read it)."""
        return np.degrees(rotation_vector(self.base_rotation_world))

    @cached_property
    def base_deviation_deg(self) -> float:
        """The total base rotation since the start (deg): the norm of :attr:`base_deviation_deg_xyz`."""
        return rotation_angle(self.base_deviation_deg_xyz)

    @property
    def tool_position_base(self) -> np.ndarray:
        """Tool position from the base CoM, current base frame (m)."""
        return self.base_rotation_world.T @ (self.tool_position_world - self.base_position_world)

    @property
    def tool_distance_m(self) -> float:
        """Tool distance from the base centre (m)."""
        return float(np.linalg.norm(self.tool_position_world - self.base_position_world))


def read_state(sim: FreeFloatingSimulator, t: float) -> RobotState:
    """The state of ``sim`` at time ``t``."""
    return RobotState(t, *sim.robot_reading())
