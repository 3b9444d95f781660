"""rn-gym: reinforcement-learning benchmark for free-floating space robots.

The analytic model (:class:`SpaceRobotModel`), the pybullet simulator
(:class:`FreeFloatingSimulator`) and the robot's parameters (:data:`DEFAULT_ROBOT`).
Importing the package registers the Gymnasium environments listed in :data:`ENV_IDS`.
"""

from gymnasium.envs.registration import register

from rn_gym.model import SpaceRobotModel
from rn_gym.params import DEFAULT_ROBOT, RobotParams
from rn_gym.simulator import FreeFloatingSimulator

ENV_IDS: list[str] = []
"""The registered env ids, ``rn_gym/<task>-v0``."""

_DEFAULT_CONTROL_HZ = 20


def _register_envs() -> None:
    from rn_gym.envs import ENV_CLASSES

    for name, env_class in ENV_CLASSES.items():
        env_id = f"rn_gym/{name}-v0"
        register(id=env_id, entry_point=f"{env_class.__module__}:{env_class.__name__}",
                 max_episode_steps=round(env_class.task_class.duration * _DEFAULT_CONTROL_HZ))
        ENV_IDS.append(env_id)


_register_envs()

__all__ = ["DEFAULT_ROBOT", "ENV_IDS", "FreeFloatingSimulator", "RobotParams", "SpaceRobotModel"]
