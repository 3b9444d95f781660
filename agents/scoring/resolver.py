"""Policies named on the command line (``rn-gym evaluate --policy SPEC``).

A SPEC is ``controller:<name>`` (an analytic controller of the env's task, acting in
``joint_velocity`` mode), ``zero`` (the arm held still), ``random`` (seeded uniform actions),
``pretrained:<name>`` (a shipped agent), ``generator:<file or name>`` (a plan generator of PTP,
tracked in ``joint_velocity`` mode: a file, or one shipped, ``generator:ptp``), a run folder or a
model zip in one. A learned policy
keeps the action mode of its run (:data:`ACTION_KEYS` of its env kwargs); what defines the
episode (rates, ``model_error``, the robot, the reward) is the evaluation's, common to all.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import gymnasium as gym

from rn_gym.agents.pretrained import PREFIX, resolve_model
from rn_gym.agents.scoring.evaluate import check_spaces, load_agent
from rn_gym.baselines import check_controller_task
from rn_gym.envs import task_of
from rn_gym.evaluation.episodes import Predictor
from rn_gym.policies import ControllerPolicy, RandomPolicy, ZeroPolicy

CONTROLLER = "controller:"
GENERATOR = "generator:"
POLICY_SPECS = (
    "controller:<name>, zero, random, pretrained:<name>, generator:<file or name>, a run folder or a model zip"
)
"""The spellings of a policy (``--policy``)."""
ACTION_KEYS = ("action_mode", "residual_scale")
"""The env kwargs that belong to a policy rather than to the episode."""


@dataclass(frozen=True)
class PolicySpec:
    """A named policy: ``build(env)`` makes it for an env of ``env_id`` made with the common
    kwargs and this policy's ``action_kwargs`` on top."""

    name: str
    action_kwargs: dict[str, Any]
    build: Callable[[gym.Env], Predictor]


def _learned(spec: str, env_id: str) -> PolicySpec:
    path = resolve_model(spec)
    agent = load_agent(path)
    if agent.env_id != env_id:
        raise ValueError(f"--policy {spec} was trained on {agent.env_id}, not {env_id}")
    action_kwargs = {key: value for key, value in agent.env_kwargs.items() if key in ACTION_KEYS}

    def build(env: gym.Env) -> Predictor:
        check_spaces(agent.model, env)
        return agent.model

    return PolicySpec(spec if spec.startswith(PREFIX) else str(Path(spec)), action_kwargs, build)


def resolve_policy(spec: str, env_id: str, seed: int = 0) -> PolicySpec:
    """The policy ``spec`` names, for ``env_id``; ``ValueError`` naming the problem (an unknown
    controller or one of another task, a missing run, a model of another env)."""
    if spec.startswith(CONTROLLER):
        name = spec.removeprefix(CONTROLLER)
        check_controller_task(name, task_of(env_id))
        return PolicySpec(spec, {"action_mode": "joint_velocity"}, lambda env: ControllerPolicy.for_env(name, env))
    if spec.startswith(GENERATOR):
        return _generator(spec, env_id)
    if spec == "zero":
        return PolicySpec(spec, {}, lambda env: ZeroPolicy(env.action_space))
    if spec == "random":
        return PolicySpec(spec, {}, lambda env: RandomPolicy(env.action_space, seed))
    if spec.startswith(PREFIX) or Path(spec).exists():
        return _learned(spec, env_id)
    raise ValueError(f"unknown policy {spec!r}: give {POLICY_SPECS}")


def _generator(spec: str, env_id: str) -> PolicySpec:
    from rn_gym.agents.plan_generator.generator import PlanGenerator, generator_path
    from rn_gym.agents.plan_generator.tracker import generator_policy

    if task_of(env_id) != "ptp":
        raise ValueError(f"--policy {spec}: a plan generator plans PTP motions, not {task_of(env_id)} ones")
    generator = PlanGenerator.load(generator_path(spec.removeprefix(GENERATOR)))
    return PolicySpec(spec, {"action_mode": "joint_velocity"}, lambda env: generator_policy(generator, env))


def build_policy(spec: str, env_id: str, env: gym.Env) -> Predictor:
    """The policy ``spec`` names, built for ``env`` (a module-level function: bound with
    ``functools.partial`` it is a factory a worker process can receive)."""
    return resolve_policy(spec, env_id).build(env)
