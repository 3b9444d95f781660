"""Hyperparameters of the learned agents: one YAML per algorithm in ``configs/``, keyed by env id.

``default`` applies to every env, the env's own entry overrides it, and ``key:value`` overrides
(the ``-params`` of ``rn-gym train``) override both. Values are parsed as YAML, never evaluated
as Python.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from importlib import resources
from typing import Any

import yaml

ALGORITHMS = ("ppo", "sac", "td3")

#: Keys the trainer reads itself; every other key goes to the SB3 algorithm's constructor.
RUN_KEYS = ("n_timesteps", "n_envs", "eval_freq", "n_eval_episodes", "checkpoint_freq", "env_kwargs",
            "torch_threads")


@dataclass(frozen=True)
class TrainConfig:
    """The resolved hyperparameters of one run."""

    algo: str
    env_id: str
    n_timesteps: int
    n_envs: int
    eval_freq: int
    n_eval_episodes: int
    checkpoint_freq: int
    torch_threads: int
    env_kwargs: dict[str, Any] = field(default_factory=dict)
    algo_kwargs: dict[str, Any] = field(default_factory=dict)

    def as_dict(self) -> dict[str, Any]:
        """The YAML-ready record of the run's configuration."""
        return {"algo": self.algo, "env_id": self.env_id, "n_timesteps": self.n_timesteps,
                "n_envs": self.n_envs, "eval_freq": self.eval_freq, "n_eval_episodes": self.n_eval_episodes,
                "checkpoint_freq": self.checkpoint_freq, "torch_threads": self.torch_threads,
                "env_kwargs": self.env_kwargs, "algo_kwargs": self.algo_kwargs}


def parse_overrides(items: list[str]) -> dict[str, Any]:
    """``["key:value", ...]`` as a dict, each value parsed as YAML (``n_steps:256``,
    ``policy_kwargs:{net_arch: [64, 64]}``)."""
    overrides = {}
    for item in items:
        key, sep, value = item.partition(":")
        if not sep or not key:
            raise ValueError(f"a hyperparameter override must read key:value, got {item!r}")
        overrides[key.strip()] = yaml.safe_load(value)
    return overrides


def load_config(algo: str, env_id: str, overrides: dict[str, Any] | None = None) -> TrainConfig:
    """The hyperparameters of ``algo`` on ``env_id``: default, then the env's entry, then ``overrides``."""
    if algo not in ALGORITHMS:
        raise ValueError(f"unknown algorithm {algo!r}; choose one of {ALGORITHMS}")
    table = yaml.safe_load(resources.files("rn_gym.configs").joinpath(f"{algo}.yaml").read_text())
    if env_id not in table:
        known = sorted(k for k in table if k != "default")
        raise ValueError(f"configs/{algo}.yaml has no entry for {env_id!r}; known: {known}")
    merged = {**table["default"], **(table[env_id] or {}), **(overrides or {})}
    run = {key: merged.pop(key) for key in RUN_KEYS if key in merged}
    for key in ("n_timesteps", "n_envs", "eval_freq", "n_eval_episodes", "checkpoint_freq", "torch_threads"):
        if not isinstance(run.get(key), int) or run[key] < 1:
            raise ValueError(f"{key} must be a positive integer, got {run.get(key)!r}")
    return TrainConfig(algo=algo, env_id=env_id, env_kwargs=dict(run.pop("env_kwargs", None) or {}),
                       algo_kwargs=merged, **run)
