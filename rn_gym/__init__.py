"""rn-gym: reinforcement-learning benchmark for free-floating space robots.

The analytic model (:class:`SpaceRobotModel`), the pybullet simulator
(:class:`FreeFloatingSimulator`) and the robot's parameters (:data:`DEFAULT_ROBOT`).
Importing the package registers the Gymnasium environments listed in :data:`ENV_IDS`, by
entry-point strings: no env module is imported until an env is made.
"""

from rn_gym.util import startup

startup.guard()  # before the heavy imports below

from gymnasium.envs.registration import register  # noqa: E402

from rn_gym.physics.model import SpaceRobotModel  # noqa: E402
from rn_gym.physics.params import DEFAULT_ROBOT, RobotParams  # noqa: E402
from rn_gym.physics.simulator import FreeFloatingSimulator  # noqa: E402
from rn_gym.util.deprecated import moved_modules  # noqa: E402

__version__ = "0.1.0"

ENV_ENTRY_POINTS: dict[str, str] = {
    "rn_gym/Inspect-v1": "rn_gym.envs.paper_tasks.inspect:InspectEnv",
    "rn_gym/Deploy-v1": "rn_gym.envs.paper_tasks.deploy:DeployEnv",
    "rn_gym/PTP-v1": "rn_gym.envs.paper_tasks.ptp:PTPEnv",
}
"""Each registered env id and its class. No ``max_episode_steps``: each env ends its episodes
at its task's duration, at any control rate."""

ENV_IDS: list[str] = list(ENV_ENTRY_POINTS)
"""The registered env ids, ``rn_gym/<task>-v1``."""

for _env_id, _entry_point in ENV_ENTRY_POINTS.items():
    register(id=_env_id, entry_point=_entry_point)

moved_modules(  # the old paths of modules that moved, served one version
    __name__,
    {
        "bench": "rn_gym.cli.speed",
        **{name: f"rn_gym.util.{name}" for name in ("files", "flags", "progress", "startup", "yaml_text")},
    },
)

__all__ = [
    "DEFAULT_ROBOT",
    "ENV_ENTRY_POINTS",
    "ENV_IDS",
    "FreeFloatingSimulator",
    "RobotParams",
    "SpaceRobotModel",
    "__version__",
]
