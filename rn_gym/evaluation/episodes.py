"""Score any policy with SB3's ``predict`` on an rn-gym env: N seeded episodes, one table.

Every policy, learned or analytic (:class:`rn_gym.policies.ControllerPolicy`), is
scored the same way: episode ``i`` is reset with ``seed + i``, run to its end, and judged by the
env's own ``info["is_success"]``; the base deviation is the score.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any, Protocol

import gymnasium as gym
import numpy as np

from rn_gym.envs.space_robot_env import SpaceRobotEnv
from rn_gym.progress import progress_bar
from rn_gym.validation import check_integer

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


@dataclass(frozen=True)
class Evaluation:
    """The episodes of one policy on one env."""

    error_key: str
    episodes: tuple[EpisodeMetrics, ...]

    @property
    def success_rate(self) -> float:
        return float(np.mean([e.success for e in self.episodes]))

    def summary(self) -> dict[str, float]:
        """Success rate, collision rate, mean episode length, mean final task error (natural
        units of ``error_key``), and mean and standard deviation of return and peak base deviation."""
        peaks = [e.peak_base_deviation_deg for e in self.episodes]
        returns = [e.episode_return for e in self.episodes]
        return {
            "success_rate": self.success_rate,
            "collision_rate": float(np.mean([e.collision for e in self.episodes])),
            "mean_length": float(np.mean([e.length for e in self.episodes])),
            f"mean_final_{self.error_key}": float(np.mean([e.final_task_error for e in self.episodes])),
            "mean_return": float(np.mean(returns)),
            "std_return": float(np.std(returns)),
            "mean_peak_base_deviation_deg": float(np.mean(peaks)),
            "std_peak_base_deviation_deg": float(np.std(peaks)),
            "max_peak_base_deviation_deg": float(np.max(peaks)),
        }


def task_error_key(env: gym.Env) -> str:
    """The info key of ``env``'s task error; ``ValueError`` unless it is an rn-gym env."""
    unwrapped = env.unwrapped
    if not isinstance(unwrapped, SpaceRobotEnv):
        raise ValueError(f"the evaluator scores rn-gym envs, got {type(unwrapped).__name__}")
    return unwrapped.task.error_key


def run_policy_episode(
    policy: Predictor, env: gym.Env, seed: int, options: dict[str, Any] | None = None, deterministic: bool = True
) -> EpisodeMetrics:
    """Reset ``env`` with ``seed`` and ``options`` and run ``policy`` to the episode's end."""
    obs, info = env.reset(seed=seed, options=options)
    episode_return, length, peak_xyz = 0.0, 0, np.zeros(3)
    done = False
    while not done:
        action, _ = policy.predict(obs, deterministic=deterministic)
        obs, reward, terminated, truncated, info = env.step(action)
        episode_return += float(reward)
        length += 1
        peak_xyz = np.maximum(peak_xyz, np.abs(info["base_deviation_deg_xyz"]))
        done = terminated or truncated
    error_key = task_error_key(env)
    x, y, z = (float(v) for v in peak_xyz)
    return EpisodeMetrics(
        seed,
        bool(info["is_success"]),
        episode_return,
        length,
        info["peak_base_deviation_deg"],
        (x, y, z),
        float(info[error_key]),
        bool(info["collision"]),
    )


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
