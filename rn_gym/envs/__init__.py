"""The Gymnasium environments of rn-gym: one small file per task on the shared core."""

from rn_gym.envs.core import SpaceRobotEnv
from rn_gym.envs.deploy import DeployEnv
from rn_gym.envs.inspect import InspectEnv
from rn_gym.envs.ptp import PTPEnv

ENV_CLASSES: dict[str, type[SpaceRobotEnv]] = {"Inspect": InspectEnv, "Deploy": DeployEnv, "PTP": PTPEnv}
"""Registered as ``rn_gym/<name>-v0``."""

__all__ = ["ENV_CLASSES", "DeployEnv", "InspectEnv", "PTPEnv", "SpaceRobotEnv"]
