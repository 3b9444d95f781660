"""The simulated robot's state at one instant, read once from the simulator and shared by every
reader of it (the envs' observation, reward and info; the scenario runner's recording)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numba
import numpy as np

from rn_gym.physics.rotations import so3_log
from rn_gym.physics.simulator import FreeFloatingSimulator


@numba.njit(cache=True)
def base_deviation(base_rotation_world: np.ndarray) -> np.ndarray:
    """``[x, y, z, total]`` (deg): the rotation vector of ``base_rotation_world`` on the initial
    base axes and its norm, in one compiled call (every env step reads both)."""
    vector = so3_log(base_rotation_world)
    out = np.empty(4)
    for i in range(3):
        out[i] = vector[i] * (180.0 / math.pi)
    out[3] = math.sqrt(out[0] * out[0] + out[1] * out[1] + out[2] * out[2])
    return out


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
    def _base_deviation(self) -> np.ndarray:
        return base_deviation(np.ascontiguousarray(self.base_rotation_world))

    @property
    def base_deviation_deg_xyz(self) -> np.ndarray:
        """Base rotation since the start: rotation vector (deg) on the initial base axes
        (computed once: the observation, the reward and the info all read it)."""
        return self._base_deviation[:3]

    @property
    def base_deviation_deg(self) -> float:
        """The total base rotation since the start (deg): the norm of :attr:`base_deviation_deg_xyz`."""
        return float(self._base_deviation[3])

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
