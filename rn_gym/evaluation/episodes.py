"""Score any policy with SB3's ``predict`` on an rn-gym env: N seeded episodes, one table.

Every policy, learned or analytic (:class:`rn_gym.policies.ControllerPolicy`), is
scored the same way: episode ``i`` is reset with ``seed + i``, run to its end, and judged by the
env's own ``info["is_success"]``; the base deviation is the score.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import Any, Protocol

import gymnasium as gym
import numpy as np

from rn_gym.envs.space_robot_env import SpaceRobotEnv
from rn_gym.evaluation.rollout import Step, rollout
from rn_gym.util.progress import progress_bar
from rn_gym.validation import check_integer

METRICS = (
    ("success_rate", "success"),
    ("final_task_error", "final task error (the env's error_key)"),
    ("peak_base_deviation_deg", "peak base deviation (deg)"),
    ("peak_base_deviation_deg_x", "peak base deviation about x (deg)"),
    ("peak_base_deviation_deg_y", "peak base deviation about y (deg)"),
    ("peak_base_deviation_deg_z", "peak base deviation about z (deg)"),
    ("rms_base_deviation_deg", "RMS base deviation over the steps (deg)"),
    ("rms_base_deviation_deg_x", "RMS base deviation about x (deg)"),
    ("rms_base_deviation_deg_y", "RMS base deviation about y (deg)"),
    ("rms_base_deviation_deg_z", "RMS base deviation about z (deg)"),
    ("fraction_within_tolerance", "fraction of steps within 0.05 deg"),
    ("collision_rate", "collision"),
    ("episode_length", "episode length (steps)"),
    ("joint_path_length_rad", "joint path length, sum of |dq| (rad)"),
    ("control_effort", "control effort, sum of |qdot|^2 dt (rad^2/s)"),
)
"""The metrics of an episode, each with its description; lower is better except success. The one
set: the evaluator's summary (:data:`SUMMARY`), the curves, side by side, the benchmark and the
model-error studies all read it (the trajectory's
:func:`~rn_gym.evaluation.trajectory.episode_metrics` gives every one)."""

RETURN = "episode_return"
"""The episode's return: summarised by the evaluator, not scored by the benchmark."""

SUMMARY = (
    ("success_rate", "success_rate", "mean"),
    ("collision_rate", "collision_rate", "mean"),
    ("mean_length", "episode_length", "mean"),
    ("mean_final_{error_key}", "final_task_error", "mean"),
    ("mean_return", RETURN, "mean"),
    ("std_return", RETURN, "std"),
    ("mean_peak_base_deviation_deg", "peak_base_deviation_deg", "mean"),
    ("std_peak_base_deviation_deg", "peak_base_deviation_deg", "std"),
    ("max_peak_base_deviation_deg", "peak_base_deviation_deg", "max"),
)
"""The evaluator's summary, ``(key, metric, reduction)``: each key one reduction over the episodes
of a metric of :data:`METRICS` (or of the return); ``{error_key}`` is the env's task error."""

REDUCTIONS: dict[str, Callable[[list[float]], Any]] = {"mean": np.mean, "std": np.std, "max": np.max}


EVALUATION_SEED = 1_000_000
"""First seed of held-out evaluation (test) episodes: far from the seeds agents train on."""

VALIDATION_SEED = 2_000_000
"""First seed of the validation episodes: the fixed episodes of every learning-curve point, on
which the shipped agents are picked (the test episodes stay unseen until the final score)."""

TRAINING_POOL_SEED = 3_000_000
"""First seed of an imitation run's fixed pool of training episodes (``episode_pool``): far from
the test and validation seeds, the same for every run, so an expert that plans each episode
(``optimized_ptp``) plans the pool once and its cached plans serve every run."""

VALIDATION_EPISODES = 20
"""Episodes per learning-curve point: the same 20 at every point of every run."""


class Predictor(Protocol):
    """Anything with SB3's ``predict`` (an SB3 model, a :class:`ControllerPolicy`)."""

    def predict(
        self,
        observation: np.ndarray,
        state: Any = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = True,
    ) -> tuple[np.ndarray, Any]: ...


PolicyFactory = Callable[[gym.Env], Predictor]
"""A policy made for an env (a module-level function or a ``functools.partial`` of one is
picklable, for worker processes)."""


@dataclass(frozen=True)
class EpisodeMetrics:
    """One episode: success, return, length (steps), peak base deviation (total and largest
    absolute component per initial base axis, deg), final task error (the env's ``error_key``,
    natural units) and whether it ended in contact."""

    seed: int
    success: bool
    episode_return: float
    length: int
    peak_base_deviation_deg: float
    peak_base_deviation_deg_xyz: tuple[float, float, float]
    final_task_error: float
    collision: bool

    def metric(self, name: str) -> float:
        """The episode's value of the metric ``name`` (of :data:`METRICS` that a rollout's
        statistics hold, or :data:`RETURN`)."""
        x, y, z = self.peak_base_deviation_deg_xyz
        values = {
            "success_rate": self.success,
            "collision_rate": self.collision,
            "episode_length": self.length,
            "final_task_error": self.final_task_error,
            RETURN: self.episode_return,
            "peak_base_deviation_deg": self.peak_base_deviation_deg,
            "peak_base_deviation_deg_x": x,
            "peak_base_deviation_deg_y": y,
            "peak_base_deviation_deg_z": z,
        }
        return values[name]


@dataclass(frozen=True)
class Evaluation:
    """The episodes of one policy on one env."""

    error_key: str
    episodes: tuple[EpisodeMetrics, ...]

    @property
    def success_rate(self) -> float:
        return float(np.mean([e.success for e in self.episodes]))

    def summary(self) -> dict[str, float]:
        """Each entry of :data:`SUMMARY`: success rate, collision rate, mean episode length, mean
        final task error (natural units of ``error_key``), and mean and standard deviation of return
        and peak base deviation (and its largest)."""
        return {
            key.format(error_key=self.error_key): float(REDUCTIONS[how]([e.metric(metric) for e in self.episodes]))
            for key, metric, how in SUMMARY
        }


def task_error_key(env: gym.Env) -> str:
    """The info key of ``env``'s task error; ``ValueError`` unless it is an rn-gym env."""
    unwrapped = env.unwrapped
    if not isinstance(unwrapped, SpaceRobotEnv):
        raise ValueError(f"the evaluator scores rn-gym envs, got {type(unwrapped).__name__}")
    return unwrapped.task.error_key


class EpisodeStatistics:
    """The observer that keeps an episode's :class:`EpisodeMetrics`."""

    def on_reset(self, env: gym.Env, observation: np.ndarray, info: dict[str, Any]) -> None:
        self.episode_return, self.length, self.peak_xyz = 0.0, 0, np.zeros(3)
        self.info = info

    def on_step(self, env: gym.Env, step: Step) -> None:
        self.episode_return += step.reward
        self.length += 1
        self.peak_xyz = np.maximum(self.peak_xyz, np.abs(step.info["base_deviation_deg_xyz"]))
        self.info = step.info

    def metrics(self, env: gym.Env, seed: int) -> EpisodeMetrics:
        """The episode's metrics, read from the last info."""
        info, error_key = self.info, task_error_key(env)
        x, y, z = (float(v) for v in self.peak_xyz)
        return EpisodeMetrics(
            seed,
            bool(info["is_success"]),
            self.episode_return,
            self.length,
            info["peak_base_deviation_deg"],
            (x, y, z),
            float(info[error_key]),
            bool(info["collision"]),
        )


def run_policy_episode(
    policy: Predictor, env: gym.Env, seed: int, options: dict[str, Any] | None = None, deterministic: bool = True
) -> EpisodeMetrics:
    """Reset ``env`` with ``seed`` and ``options`` and run ``policy`` to the episode's end (one
    :func:`~rn_gym.evaluation.rollout.rollout` with :class:`EpisodeStatistics`)."""
    statistics = EpisodeStatistics()
    rollout(policy, env, seed, [statistics], options, deterministic)
    return statistics.metrics(env, seed)


def evaluate(
    policy: Predictor,
    env: gym.Env,
    n_episodes: int,
    seed: int = 0,
    options: dict[str, Any] | None = None,
    deterministic: bool = True,
    progress: bool = False,
) -> Evaluation:
    """``n_episodes`` episodes of ``policy`` on ``env``, episode ``i`` seeded ``seed + i``
    (with a progress bar over the episodes when ``progress``)."""
    check_integer(n_episodes, "n_episodes")
    seeds: Iterable[int] = range(seed, seed + n_episodes)
    if progress:
        seeds = progress_bar(seeds, desc="evaluate", unit="episode")
    episodes = tuple(run_policy_episode(policy, env, s, options, deterministic) for s in seeds)
    return Evaluation(task_error_key(env), episodes)
