"""The algorithms ``rn-gym train`` knows: one map (rl-baselines3-zoo's ``ALGOS``) that the
config loader, the trainer, the evaluator and the CLI's ``--algo`` all read, so an algorithm is
added in one place. Each needs a ``configs/<name>.yaml``.

Importing this module imports Stable-Baselines3 and torch (seconds): the CLI imports it only when
a command needs it.
"""

from __future__ import annotations

from stable_baselines3 import PPO, SAC, TD3
from stable_baselines3.common.base_class import BaseAlgorithm

ALGOS: dict[str, type[BaseAlgorithm]] = {"ppo": PPO, "sac": SAC, "td3": TD3}
