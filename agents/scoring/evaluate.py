"""A trained agent loaded from its run (``rn-gym evaluate --model RUN``, ``--policy RUN``), checked
against the env it is to act on, and scored from Python with the one evaluator
(:func:`evaluate_policy_on`, an analytic controller too; the command scores side by side,
:mod:`rn_gym.agents.scoring.side_by_side`).

A trained agent is scored on the env its run trained it on: the env id and ``env_kwargs`` of the
run's ``config.yaml`` (an ``action_mode`` changes what its actions mean, so the same network
scores differently on the default env), unless the caller overrides them on purpose.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import gymnasium as gym

from rn_gym.agents.training.config import algo_class
from rn_gym.agents.training.run_folder import BEST_MODEL, CONFIG, latest_model, load_model, read_record
from rn_gym.envs import check_env_kwargs, make_env
from rn_gym.evaluation.episodes import EVALUATION_SEED, Evaluation, Predictor, evaluate
from rn_gym.validation import UsageError

if TYPE_CHECKING:
    from stable_baselines3.common.base_class import BaseAlgorithm


@dataclass(frozen=True)
class TrainedAgent:
    """A trained SB3 model, the file it was loaded from, and the env (id and arguments) its run
    trained it on."""

    model: BaseAlgorithm
    path: Path
    env_id: str
    env_kwargs: dict[str, Any]


def run_env(record: dict[str, Any], run_dir: Path) -> tuple[str, dict[str, Any]]:
    """The env id and arguments that ``record``, the ``config.yaml`` of ``run_dir``, holds;
    ``ValueError`` naming the file unless it records an env id."""
    env_id, env_kwargs = record.get("env_id"), check_env_kwargs(record.get("env_kwargs"), "env_kwargs")
    if not isinstance(env_id, str):
        raise ValueError(f"{run_dir / CONFIG} records no env_id")
    return env_id, env_kwargs


def load_agent(path: Path) -> TrainedAgent:
    """The model of a run folder (its ``best_model.zip``, else its latest model: interrupted,
    final or newest checkpoint) or a model ``.zip`` inside a run folder; the algorithm and the env
    are read from the run's ``config.yaml``. Torch runs the policy on
    :data:`~rn_gym.agents.algos.POLICY_TORCH_THREADS` threads from here on."""
    if not path.exists() or (path.is_file() and path.suffix != ".zip"):
        problem = "does not exist" if not path.exists() else "is neither a run folder nor a model .zip"
        raise UsageError(f"{path} {problem}: give a run folder of rn-gym train or a model .zip in one")
    run_dir = path if path.is_dir() else path.parent
    record = read_record(run_dir)
    if path.is_dir():
        path = run_dir / BEST_MODEL if (run_dir / BEST_MODEL).is_file() else latest_model(run_dir)
    env_id, env_kwargs = run_env(record, run_dir)
    from rn_gym.agents.algos import use_policy_threads

    use_policy_threads()
    return TrainedAgent(load_model(algo_class(record.get("algo")), path, device="cpu"), path, env_id, env_kwargs)


def check_spaces(policy: Predictor, env: gym.Env) -> None:
    """``ValueError`` unless a policy that knows its spaces (an SB3 model) observes and acts in
    shapes of ``env``: another env's observations mean other things, its actions other joints."""
    observation_space, action_space = getattr(policy, "observation_space", None), getattr(policy, "action_space", None)
    if observation_space is None or action_space is None:
        return
    trained = observation_space.shape, action_space.shape
    offered = env.observation_space.shape, env.action_space.shape
    if trained != offered:
        raise ValueError(
            f"the model observes shape {trained[0]} and acts in shape {trained[1]}, but "
            f"{getattr(env.spec, 'id', 'the env')} observes {offered[0]} and acts in {offered[1]}: "
            f"evaluate it on the env it was trained on"
        )


def evaluate_policy_on(
    policy: Predictor | str,
    env_id: str,
    n_episodes: int,
    seed: int = EVALUATION_SEED,
    scenario: str = "random",
    env_kwargs: dict[str, Any] | None = None,
    progress: bool = False,
) -> Evaluation:
    """``n_episodes`` seeded episodes of ``policy`` (a predictor, or an analytic controller's
    name) on ``env_id`` made with ``env_kwargs``: the same evaluator for learned and analytic
    policies (a bar over the episodes when ``progress``)."""
    from rn_gym.policies import ControllerPolicy

    env = make_env(env_id, env_kwargs or {})
    try:
        if isinstance(policy, str):
            policy = ControllerPolicy.for_env(policy, env)
        check_spaces(policy, env)
        return evaluate(policy, env, n_episodes, seed, {"scenario": scenario}, progress=progress)
    finally:
        env.close()
