"""The agents shipped inside the distribution, loaded by name: ``load_pretrained("inspect")`` or
``rn-gym evaluate --model pretrained:inspect``.

Each lives in ``agents/pretrained/<name>/`` (package data of ``rn_gym.agents.pretrained``) as a
small run folder: ``config.yaml`` (algorithm, env id, env kwargs with the action mode, seed),
``model.zip`` (a stock SB3 zip: ``PPO.load`` opens it without ``custom_objects``) and
``evaluation.json`` (its scores, how it was picked). Which run became which agent, and on what
validation figures, is on the docs site (``docs/site/agents.md``).
"""

from __future__ import annotations

from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING, Any

import gymnasium as gym

from rn_gym.agents.scoring.evaluate import load_agent

if TYPE_CHECKING:
    from stable_baselines3.common.base_class import BaseAlgorithm

PREFIX = "pretrained:"
"""How ``rn-gym evaluate --model`` names a shipped agent."""
MODEL_FILE = "model.zip"


def pretrained_root() -> Path:
    """The folder of the shipped agents (inside the installed package)."""
    return Path(str(resources.files("rn_gym.agents.pretrained")))


def pretrained_names() -> list[str]:
    """The names of the shipped agents."""
    root = pretrained_root()
    return sorted(p.name for p in root.iterdir() if (p / MODEL_FILE).is_file()) if root.is_dir() else []


def pretrained_path(name: str) -> Path:
    """The model file of the shipped agent ``name``; ``ValueError`` naming the known ones."""
    path = pretrained_root() / name / MODEL_FILE
    if not path.is_file():
        raise ValueError(f"no shipped agent {name!r}; the shipped agents are {pretrained_names()}")
    return path


def resolve_model(spec: str) -> Path:
    """A ``--model`` argument as a path: ``pretrained:<name>`` is a shipped agent, anything else a
    run folder or a model zip."""
    return pretrained_path(spec.removeprefix(PREFIX)) if spec.startswith(PREFIX) else Path(spec)


@dataclass(frozen=True)
class PretrainedAgent:
    """A shipped agent: its SB3 model and the env it acts on (id and arguments, the action mode
    among them)."""

    name: str
    model: BaseAlgorithm
    env_id: str
    env_kwargs: dict[str, Any]

    def make_env(self, **overrides: Any) -> gym.Env:
        """The agent's env, with ``overrides`` of its arguments (e.g. ``model_error=0.2``)."""
        return gym.make(self.env_id, **{**self.env_kwargs, **overrides})


def load_pretrained(name: str) -> PretrainedAgent:
    """The shipped agent ``name`` (``inspect``, ``deploy``, ``ptp``, ...)."""
    agent = load_agent(pretrained_path(name))
    return PretrainedAgent(name, agent.model, agent.env_id, dict(agent.env_kwargs))
