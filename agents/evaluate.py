"""Score a trained agent or an analytic controller with the one evaluator (`rn-gym evaluate`)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import gymnasium as gym
import yaml

from rn_gym.evaluation.episodes import EVALUATION_SEED, Evaluation, Predictor, evaluate


def load_agent(path: Path) -> Predictor:
    """A trained SB3 model from a ``.zip``, or from a run folder (its ``best_model.zip``, else
    ``final_model.zip``); the algorithm is read from the run's ``config.yaml``."""
    from rn_gym.agents.train import ALGORITHM_CLASSES

    run_dir = path if path.is_dir() else path.parent
    model_path = path
    if path.is_dir():
        model_path = next((run_dir / n for n in ("best_model.zip", "final_model.zip") if (run_dir / n).exists()),
                          None)
        if model_path is None:
            raise ValueError(f"{run_dir} holds no best_model.zip or final_model.zip")
    config_path = run_dir / "config.yaml"
    if not config_path.exists():
        raise ValueError(f"{config_path} is missing: cannot tell which algorithm made {model_path}")
    algo = yaml.safe_load(config_path.read_text())["algo"]
    return ALGORITHM_CLASSES[algo].load(model_path, device="cpu")


def evaluate_policy_on(policy: Predictor | str, env_id: str, n_episodes: int, seed: int = EVALUATION_SEED,
                       scenario: str = "random", env_kwargs: dict[str, Any] | None = None) -> Evaluation:
    """``n_episodes`` seeded episodes of ``policy`` (a predictor, or an analytic controller's
    name) on ``env_id``: the same evaluator for learned and analytic policies."""
    from rn_gym.policies import ControllerPolicy

    with gym.make(env_id, **(env_kwargs or {})) as env:
        predictor = ControllerPolicy.for_env(policy, env) if isinstance(policy, str) else policy
        return evaluate(predictor, env, n_episodes, seed, {"scenario": scenario})
