"""rn-gym: reinforcement-learning benchmark for free-floating space robots.

The analytic model (:class:`SpaceRobotModel`), the pybullet simulator
(:class:`FreeFloatingSimulator`) and the robot's parameters (:data:`DEFAULT_ROBOT`).
"""

from rn_gym.model import SpaceRobotModel
from rn_gym.params import DEFAULT_ROBOT, RobotParams
from rn_gym.simulator import FreeFloatingSimulator

__all__ = ["DEFAULT_ROBOT", "FreeFloatingSimulator", "RobotParams", "SpaceRobotModel"]
