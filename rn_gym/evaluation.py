"""Score any policy with SB3's ``predict`` on an rn-gym env: N seeded episodes, one table.

Every policy, learned or analytic (:class:`rn_gym.baselines.policies.ControllerPolicy`), is
scored the same way: episode ``i`` is reset with ``seed + i``, run to its end, and judged by the
env's own ``info["is_success"]``; the base deviation is the score.

``rn-gym model-error [--model-error 0.2] [--episodes 20]`` runs the model-error study: the
analytic controllers on the paper's scenarios, nominal and with a perturbed simulated robot.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Protocol

import gymnasium as gym
import numpy as np
from tqdm import tqdm

EVALUATION_SEED = 1_000_000
"""First seed of held-out evaluation episodes: far from the seeds agents train on."""


class Predictor(Protocol):
    """Anything with SB3's ``predict`` (an SB3 model, a :class:`ControllerPolicy`)."""

    def predict(self, observation: np.ndarray, state: Any = None, episode_start: np.ndarray | None = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]: ...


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
        return {"success_rate": self.success_rate,
                "collision_rate": float(np.mean([e.collision for e in self.episodes])),
                "mean_length": float(np.mean([e.length for e in self.episodes])),
                f"mean_final_{self.error_key}": float(np.mean([e.final_task_error for e in self.episodes])),
                "mean_return": float(np.mean(returns)),
                "std_return": float(np.std(returns)), "mean_peak_base_deviation_deg": float(np.mean(peaks)),
                "std_peak_base_deviation_deg": float(np.std(peaks)),
                "max_peak_base_deviation_deg": float(np.max(peaks))}


def run_episode(policy: Predictor, env: gym.Env, seed: int, options: dict[str, Any] | None = None,
                deterministic: bool = True) -> EpisodeMetrics:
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
    error_key = env.unwrapped.task.error_key
    return EpisodeMetrics(seed, bool(info["is_success"]), episode_return, length, info["peak_base_deviation_deg"],
                          tuple(float(x) for x in peak_xyz), float(info[error_key]), bool(info["collision"]))


def evaluate(policy: Predictor, env: gym.Env, n_episodes: int, seed: int = 0, options: dict[str, Any] | None = None,
             deterministic: bool = True) -> Evaluation:
    """``n_episodes`` episodes of ``policy`` on ``env``, episode ``i`` seeded ``seed + i``."""
    if n_episodes < 1:
        raise ValueError(f"n_episodes must be >= 1, got {n_episodes}")
    episodes = tuple(run_episode(policy, env, seed + i, options, deterministic) for i in range(n_episodes))
    return Evaluation(env.unwrapped.task.error_key, episodes)


# ---------------------------------------------------------------------- model-error study
ANALYTIC_CONTROLLERS: dict[str, tuple[str, ...]] = {
    "rn_gym/Inspect-v0": ("rns_inspection", "extended_jacobian", "conventional"),
    "rn_gym/Deploy-v0": ("rns_deploy",),
    "rn_gym/PTP-v0": ("three_phase", "joint_interpolation"),
}
"""The analytic controllers of each env."""


def model_error_study(model_error: float = 0.2, n_episodes: int = 20, seed: int = 0) -> list[dict[str, Any]]:
    """Each analytic controller on its env's paper scenario: nominal (one episode) and with
    ``model_error`` (``n_episodes`` perturbed robots, seeds ``seed ...``)."""
    from rn_gym.baselines.policies import ControllerPolicy

    rows = []
    paper = {"scenario": "paper"}
    progress = tqdm(total=sum(map(len, ANALYTIC_CONTROLLERS.values())), desc="model-error study", unit="controller")
    for env_id, names in ANALYTIC_CONTROLLERS.items():
        with gym.make(env_id) as nominal_env, gym.make(env_id, model_error=model_error) as perturbed_env:
            for name in names:
                progress.set_postfix_str(f"{env_id}/{name}")
                nominal = run_episode(ControllerPolicy.for_env(name, nominal_env), nominal_env, seed, paper)
                perturbed = evaluate(ControllerPolicy.for_env(name, perturbed_env), perturbed_env, n_episodes,
                                     seed, paper)
                rows.append({"env_id": env_id, "controller": name, "model_error": model_error,
                             "nominal_peak_base_deviation_deg": nominal.peak_base_deviation_deg,
                             "nominal_success": nominal.success, **perturbed.summary()})
                progress.update()
    progress.close()
    return rows


def markdown_table(rows: list[dict[str, Any]]) -> str:
    """The study as a markdown table (deviations in deg)."""
    n = rows[0]["model_error"]
    lines = [f"| env | controller | nominal peak | peak, model_error={n} (mean +- std) | max "
             "| success nominal -> perturbed |",
             "|---|---|---|---|---|---|"]
    lines += [f"| {r['env_id']} | {r['controller']} | {r['nominal_peak_base_deviation_deg']:.4g} | "
              f"{r['mean_peak_base_deviation_deg']:.4g} +- {r['std_peak_base_deviation_deg']:.2g} | "
              f"{r['max_peak_base_deviation_deg']:.4g} | {r['nominal_success']:d} -> {r['success_rate']:.0%} |"
              for r in rows]
    return "\n".join(lines)
