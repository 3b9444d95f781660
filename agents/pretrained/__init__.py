"""The agents shipped inside the distribution, loaded by name: ``load_pretrained("inspect")`` or
``rn-gym evaluate --policy pretrained:inspect``.

Each lives in ``agents/pretrained/<name>/`` (package data of ``rn_gym.agents.pretrained``) as a
small run folder: ``config.yaml`` (algorithm, env id, env kwargs with the action mode, seed),
the agent, and ``evaluation.json`` (its scores on the test episodes). The agent is either
``model.zip``, a stock SB3 zip (``PPO.load`` opens it without ``custom_objects``), or
``generator.npz``, a plan generator of PTP (:mod:`rn_gym.agents.plan_generator`) tracked in
``joint_velocity`` mode: it acts like any policy but is no SB3 model, so it cannot start an RL run.
Which run became which agent, and on what validation figures, is on the docs site
(``docs/site/agents.md``).
"""

from __future__ import annotations

from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING, Any

import gymnasium as gym

from rn_gym.agents.scoring.evaluate import load_agent, run_env
from rn_gym.agents.training.run_folder import read_record
from rn_gym.validation import UsageError

if TYPE_CHECKING:
    from stable_baselines3.common.base_class import BaseAlgorithm

    from rn_gym.evaluation.episodes import Predictor

PREFIX = "pretrained:"
"""How ``rn-gym evaluate --policy`` names a shipped agent."""
MODEL_FILE = "model.zip"
GENERATOR_FILE = "generator.npz"
AGENT_FILES = (MODEL_FILE, GENERATOR_FILE)
"""The files a shipped agent is held in: an SB3 model or a plan generator."""


def pretrained_root() -> Path:
    """The folder of the shipped agents (inside the installed package)."""
    return Path(str(resources.files("rn_gym.agents.pretrained")))


def _agent_file(folder: Path) -> Path | None:
    return next((folder / name for name in AGENT_FILES if (folder / name).is_file()), None)


def pretrained_names() -> list[str]:
    """The names of the shipped agents."""
    root = pretrained_root()
    return sorted(p.name for p in root.iterdir() if _agent_file(p)) if root.is_dir() else []


def pretrained_file(name: str) -> Path:
    """The agent file of the shipped agent ``name`` (``model.zip`` or ``generator.npz``);
    ``UsageError`` naming the known ones."""
    path = _agent_file(pretrained_root() / name)
    if path is None:
        raise UsageError(f"no shipped agent {name!r}; the shipped agents are {pretrained_names()}")
    return path


def pretrained_path(name: str) -> Path:
    """The SB3 model file of the shipped agent ``name``; ``UsageError`` if there is no such agent
    or if it is a plan generator (no SB3 model: it acts, but cannot start a run)."""
    path = pretrained_file(name)
    if path.name != MODEL_FILE:
        raise UsageError(
            f"{PREFIX}{name} is a plan generator, not an SB3 model: it acts (--policy {PREFIX}{name}) "
            "but cannot be loaded by SB3 or start a run"
        )
    return path


def resolve_model(spec: str) -> Path:
    """A ``--model`` argument as a path: ``pretrained:<name>`` is a shipped SB3 agent, anything
    else a run folder or a model zip."""
    return pretrained_path(spec.removeprefix(PREFIX)) if spec.startswith(PREFIX) else Path(spec)


@dataclass(frozen=True)
class PretrainedAgent:
    """A shipped agent: its SB3 model (``None`` for a plan generator), the env it acts on (id and
    arguments, the action mode among them) and :meth:`policy`, what acts on an env."""

    name: str
    model: BaseAlgorithm | None
    env_id: str
    env_kwargs: dict[str, Any]
    path: Path

    def make_env(self, **overrides: Any) -> gym.Env:
        """The agent's env, with ``overrides`` of its arguments (e.g. ``model_error=0.2``)."""
        return gym.make(self.env_id, **{**self.env_kwargs, **overrides})

    def policy(self, env: gym.Env) -> Predictor:
        """What acts on ``env`` (an env of :attr:`env_id`): the SB3 model, or the plan generator
        tracked on ``env``'s nominal analytic model."""
        if self.model is not None:
            return self.model
        from rn_gym.agents.plan_generator.generator import PlanGenerator
        from rn_gym.agents.plan_generator.tracker import generator_policy

        return generator_policy(PlanGenerator.load(self.path), env)


def load_pretrained(name: str) -> PretrainedAgent:
    """The shipped agent ``name`` (``inspect``, ``deploy``, ``ptp``, ...)."""
    path = pretrained_file(name)
    if path.name == MODEL_FILE:
        agent = load_agent(path)
        return PretrainedAgent(name, agent.model, agent.env_id, dict(agent.env_kwargs), path)
    env_id, env_kwargs = run_env(read_record(path.parent), path.parent)
    return PretrainedAgent(name, None, env_id, dict(env_kwargs), path)
