"""Policies named on the command line (``rn-gym evaluate --policy SPEC``).

A SPEC is ``controller:<name>`` (an analytic controller of the env's task, acting in
``joint_velocity`` mode), ``zero`` (the arm held still), ``random`` (seeded uniform actions),
``pretrained:<name>`` (a shipped agent: an SB3 model, or the plan generator ``pretrained:ptp``),
``generator:<file>`` (a plan generator of PTP saved by ``rn-gym ptp-study generator``, tracked in
``joint_velocity`` mode), a run folder or a model zip in one. A learned policy
keeps the action mode of its run (:data:`ACTION_KEYS` of its env kwargs); what defines the
episode (rates, ``model_error``, the robot, the reward) is the evaluation's, common to all.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import gymnasium as gym

from rn_gym.agents.pretrained import PREFIX, load_pretrained
from rn_gym.agents.scoring.evaluate import check_spaces, load_agent
from rn_gym.agents.scoring.spellings import CONTROLLER, GENERATOR, POLICY_SPECS
from rn_gym.baselines import check_controller_task
from rn_gym.envs import task_of
from rn_gym.evaluation.episodes import PolicyFactory, Predictor
from rn_gym.policies import ControllerPolicy, RandomPolicy, ZeroPolicy

ACTION_KEYS = ("action_mode", "residual_scale")
"""The env kwargs that belong to a policy rather than to the episode."""


@dataclass(frozen=True)
class PolicySpec:
    """A named policy: ``build(env)`` makes it for an env of ``env_id`` made with the common
    kwargs and this policy's ``action_kwargs`` on top."""

    name: str
    action_kwargs: dict[str, Any]
    build: PolicyFactory


@dataclass(frozen=True)
class LearnedPolicy:
    """A learned policy by name (a shipped agent, a run folder or a model zip): the name as given
    (a path normalised), the file it was loaded from, the env (id and arguments) it was trained
    on, and what builds it for an env of that id."""

    name: str
    path: Path
    env_id: str
    env_kwargs: dict[str, Any]
    policy: PolicyFactory


def load_learned(spec: str) -> LearnedPolicy:
    """The learned policy ``spec`` names: ``pretrained:<name>`` (an SB3 model or a plan
    generator), else a run folder or a model zip; ``ValueError`` naming the problem."""
    if spec.startswith(PREFIX):
        agent = load_pretrained(spec.removeprefix(PREFIX))
        return LearnedPolicy(spec, agent.path, agent.env_id, agent.env_kwargs, agent.policy)
    run = load_agent(Path(spec))
    return LearnedPolicy(str(Path(spec)), run.path, run.env_id, run.env_kwargs, lambda env: run.model)


def _learned(spec: str, env_id: str) -> PolicySpec:
    learned = load_learned(spec)
    if learned.env_id != env_id:
        raise ValueError(f"--policy {learned.name} was trained on {learned.env_id}, not {env_id}")
    action_kwargs = {key: value for key, value in learned.env_kwargs.items() if key in ACTION_KEYS}

    def build(env: gym.Env) -> Predictor:
        predictor = learned.policy(env)
        check_spaces(predictor, env)
        return predictor

    return PolicySpec(learned.name, action_kwargs, build)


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
    from rn_gym.agents.plan_generator.generator import PlanGenerator
    from rn_gym.agents.plan_generator.tracker import generator_policy

    if task_of(env_id) != "ptp":
        raise ValueError(f"--policy {spec}: a plan generator plans PTP motions, not {task_of(env_id)} ones")
    generator = PlanGenerator.load(Path(spec.removeprefix(GENERATOR)))
    return PolicySpec(spec, {"action_mode": "joint_velocity"}, lambda env: generator_policy(generator, env))


def build_policy(spec: str, env_id: str, env: gym.Env) -> Predictor:
    """The policy ``spec`` names, built for ``env`` (a module-level function: bound with
    ``functools.partial`` it is a factory a worker process can receive)."""
    return resolve_policy(spec, env_id).build(env)
