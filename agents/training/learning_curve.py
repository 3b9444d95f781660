"""Learning curves: a run's scores on the same fixed validation episodes as it trains.

Every point of every run is an evaluation of the current policy (deterministic) on the
:data:`~rn_gym.evaluation.episodes.VALIDATION_EPISODES` episodes seeded from
:data:`~rn_gym.evaluation.episodes.VALIDATION_SEED`, by the one evaluator, so points compare
across runs, methods and seeds. Points are appended to the run folder's ``curve.jsonl``:
nothing is lost when a run stops, and a resumed run goes on with the same file.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import gymnasium as gym
from stable_baselines3.common.callbacks import BaseCallback

from rn_gym.evaluation.episodes import VALIDATION_EPISODES, VALIDATION_SEED, Predictor, evaluate

CURVE_METRICS = ("success_rate", "mean_peak_base_deviation_deg", "collision_rate", "mean_length")
"""What each point records besides its step counts: keys of the evaluator's summary
(:data:`~rn_gym.evaluation.episodes.SUMMARY`)."""


def curve_point(policy: Predictor, env: gym.Env, env_steps: int, expert_queries: int = 0) -> dict[str, Any]:
    """One learning-curve point: ``policy`` on the validation episodes of ``env``."""
    summary = evaluate(policy, env, VALIDATION_EPISODES, seed=VALIDATION_SEED).summary()
    return {"env_steps": env_steps, "expert_queries": expert_queries, **{k: summary[k] for k in CURVE_METRICS}}


def append_point(path: Path, point: dict[str, Any]) -> None:
    with path.open("a") as stream:
        stream.write(json.dumps(point) + "\n")


def read_curve(path: Path) -> list[dict[str, Any]]:
    """The points of a ``curve.jsonl``, in order."""
    return [json.loads(line) for line in path.read_text().splitlines() if line.strip()]


class CurveCallback(BaseCallback):
    """Appends a curve point every ``every`` env steps and at the end of training.

    ``steps_before`` counts env steps the run took before this training (demonstrations,
    imitation rollouts), so the curve's x axis is every simulated step."""

    def __init__(self, path: Path, env: gym.Env, every: int, steps_before: int = 0) -> None:
        super().__init__()
        self.path, self.env, self.every, self.steps_before = path, env, every, steps_before
        self._last = -1

    def _record(self) -> None:
        if self.num_timesteps != self._last:
            self._last = self.num_timesteps
            append_point(self.path, curve_point(self.model, self.env, self.steps_before + self.num_timesteps))

    def _on_training_start(self) -> None:
        if not self.path.exists():  # a fresh run starts its curve at its untrained policy
            self._record()

    def _on_step(self) -> bool:
        if self.num_timesteps // self.every != (self.num_timesteps - self.training_env.num_envs) // self.every:
            self._record()
        return True

    def _on_training_end(self) -> None:
        self._record()
