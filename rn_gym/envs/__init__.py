"""The Gymnasium environments of rn-gym: one small file per task on the shared env.

``task.py`` (what a task is), ``layout.py`` (the observation vector), ``choices.py`` (cameras
and scenarios), ``action_modes.py`` (how an action becomes joint rates), ``space_robot_env.py`` (simulator,
reward, info), ``model_error.py`` (the perturbed simulated robot), then one file per task:
``inspect.py``, ``deploy.py``, ``ptp.py``.
"""

import gymnasium as gym
from gymnasium.envs.registration import load_env_creator

from rn_gym import ENV_IDS
from rn_gym.envs.deploy import DeployEnv
from rn_gym.envs.inspect import InspectEnv
from rn_gym.envs.ptp import PTPEnv
from rn_gym.envs.space_robot_env import SpaceRobotEnv


def env_class(env_id: str) -> type[SpaceRobotEnv]:
    """The env class registered as ``env_id`` (``ValueError`` unless it is an rn-gym env)."""
    try:
        entry_point = gym.spec(env_id).entry_point
    except gym.error.Error as exc:
        raise ValueError(f"unknown env {env_id!r}: {exc}") from None
    creator = load_env_creator(entry_point) if isinstance(entry_point, str) else entry_point
    if not (isinstance(creator, type) and issubclass(creator, SpaceRobotEnv)):
        raise ValueError(f"{env_id!r} is not an rn-gym env; rn-gym's are {list(ENV_IDS)}")
    return creator


def task_of(env_id: str) -> str:
    """The task (``Task.name``) of the rn-gym env ``env_id``."""
    return env_class(env_id).task_class.name


__all__ = ["DeployEnv", "InspectEnv", "PTPEnv", "SpaceRobotEnv", "env_class", "task_of"]
