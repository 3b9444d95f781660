"""The algorithms ``rn-gym train`` knows: one map (rl-baselines3-zoo's ``ALGOS``) that the
config loader, the trainer, the evaluator and the CLI's ``--algo`` all read, so an algorithm is
added in one place. Each needs a ``configs/<name>.yaml``.

Importing this module imports Stable-Baselines3 and torch (seconds): the CLI imports it only when
a command needs it. The imitation methods, which train an SB3 policy by regression on an
analytic expert's actions rather than by reinforcement, are the second map, :data:`IMITATION`.
"""

from __future__ import annotations

import torch
from stable_baselines3 import PPO, SAC, TD3
from stable_baselines3.common.base_class import BaseAlgorithm

ALGOS: dict[str, type[BaseAlgorithm]] = {"ppo": PPO, "sac": SAC, "td3": TD3}

IMITATION: dict[str, type[BaseAlgorithm]] = {"bc": PPO, "dagger": PPO}
"""The imitation methods of ``rn-gym train`` (:mod:`rn_gym.agents.imitation`: behaviour cloning
and DAgger of an analytic expert), each with the SB3 class whose actor it trains and whose stock
``.zip`` it saves. Each needs a ``configs/<name>.yaml``."""

POLICY_TORCH_THREADS = 1
"""Torch threads wherever rn-gym runs a policy it did not train in that process (evaluate, side
by side, enjoy, the model-error comparison, the benchmark's runs): SB3 predicts one observation at
a time, where torch's default of a thread per core only adds synchronisation (one ``predict``
7,423 us against 356 us with one thread, on a loaded 2-core machine). Training sets its run's own
``torch_threads``."""


def use_policy_threads() -> None:
    """Set torch to :data:`POLICY_TORCH_THREADS` threads for this process."""
    torch.set_num_threads(POLICY_TORCH_THREADS)
