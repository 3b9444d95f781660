"""Policies scored side by side on identical episodes (``rn-gym evaluate --policy A --policy B ...``).

Every policy meets the same episodes: episode ``i`` is reset with ``seed + i`` on an env made
with the same episode-defining kwargs, so starts, goals and perturbed robots are the same (each
trajectory records its reset observation and a digest of the simulated robot); each policy adds
only its own action kwargs (:mod:`rn_gym.agents.scoring.resolver`). Per policy, every metric of
:data:`~rn_gym.evaluation.episodes.METRICS` is a mean over the episodes with its 95% bootstrap
interval. :func:`write_side_by_side` writes ``metrics.json`` (``{SPEC: {metric: {"mean": m,
"ci95": [lo, hi]}}}``), ``metrics.csv`` and ``episode_<seed>.png``: base deviation and task error
against time for every policy on the first episode (the paper's Figs. 6, 7 and 10 drawn for any
policies).
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from rn_gym.agents.scoring.resolver import resolve_policy
from rn_gym.envs import make_env
from rn_gym.evaluation.episodes import METRICS
from rn_gym.evaluation.trajectory import Trajectory, metrics_with_intervals, record_trajectory
from rn_gym.util.files import write_csv_whole, write_text_whole
from rn_gym.util.progress import progress_bar
from rn_gym.validation import check_integer


def evaluate_side_by_side(
    env_id: str,
    specs: Sequence[str],
    n_episodes: int,
    seed: int,
    scenario: str = "random",
    env_kwargs: dict[str, Any] | None = None,
    progress: bool = False,
    policy_seed: int | None = None,
) -> dict[str, list[Trajectory]]:
    """The trajectories of each policy of ``specs`` on the same ``n_episodes`` episodes (the
    ``random`` policy's actions seeded with ``policy_seed``, default ``seed``)."""
    if len(set(specs)) != len(specs):
        raise ValueError(f"a policy is named twice in {list(specs)}")
    check_integer(n_episodes, "n_episodes")
    policies = [
        resolve_policy(spec, env_id, seed if policy_seed is None else policy_seed) for spec in specs
    ]  # every spec checked first
    bar = progress_bar(
        total=len(policies) * n_episodes, desc="evaluate", unit="episode", disable=None if progress else True
    )
    results: dict[str, list[Trajectory]] = {}
    for policy in policies:
        env = make_env(env_id, {**(env_kwargs or {}), **policy.action_kwargs})
        try:
            predictor = policy.build(env)
            bar.set_postfix_str(policy.name)
            results[policy.name] = []
            for i in range(n_episodes):
                results[policy.name].append(record_trajectory(predictor, env, seed + i, {"scenario": scenario}))
                bar.update()
        finally:
            env.close()
    bar.close()
    return results


def side_by_side_metrics(results: dict[str, list[Trajectory]]) -> dict[str, dict[str, dict[str, Any]]]:
    """``{policy: {metric: {"mean": m, "ci95": [lo, hi]}}}``."""
    return {name: metrics_with_intervals(trajectories) for name, trajectories in results.items()}


def table(metrics: dict[str, dict[str, dict[str, Any]]]) -> str:
    """The main metrics as a plain table, one row per policy."""
    shown = ("success_rate", "peak_base_deviation_deg", "rms_base_deviation_deg", "final_task_error", "episode_length")
    lines = ["policy | " + " | ".join(shown)]
    for name, values in metrics.items():
        cells = [
            f"{values[key]['mean']:.4g} [{values[key]['ci95'][0]:.4g}, {values[key]['ci95'][1]:.4g}]" for key in shown
        ]
        lines.append(f"{name} | " + " | ".join(cells))
    return "\n".join(lines)


def _interval(entry: dict[str, Any]) -> str:
    low, high = entry["ci95"]
    return f"{entry['mean']:.4g} [{low:.4g}, {high:.4g}]"


def write_side_by_side(results: dict[str, list[Trajectory]], out: Path, env_id: str) -> dict[str, Any]:
    """``metrics.json``, ``metrics.csv`` and the first episode's figure in ``out``; the metrics."""
    metrics = side_by_side_metrics(results)
    write_text_whole(out / "metrics.json", json.dumps(metrics, indent=2))
    rows = [
        [name, key, values[key]["mean"], *values[key]["ci95"]] for name, values in metrics.items() for key, _ in METRICS
    ]
    write_csv_whole(out / "metrics.csv", [["policy", "metric", "mean", "ci95_low", "ci95_high"], *rows])
    _plot_first_episode(results, out, env_id)
    return metrics


def _plot_first_episode(results: dict[str, list[Trajectory]], out: Path, env_id: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from rn_gym.evaluation.figures import save_figures

    fig, (attitude, error) = plt.subplots(1, 2, figsize=(11, 3.8))
    first = next(iter(results.values()))[0]
    for name, trajectories in results.items():
        trajectory = trajectories[0]
        deviation = np.linalg.norm(trajectory.base_deviation_deg_xyz, axis=1)
        attitude.plot(trajectory.t, np.maximum(deviation, 1e-9), label=name)
        error.plot(trajectory.t, trajectory.task_error, label=name)
    attitude.axhline(0.05, color="k", ls=":", lw=1, label="0.05 deg")
    attitude.set(xlabel="t (s)", ylabel="base deviation (deg)", yscale="log")
    error.set(xlabel="t (s)", ylabel=first.error_key)
    attitude.legend(fontsize=7)
    fig.suptitle(f"{env_id}, episode seeded {first.seed}: every policy on the same episode")
    save_figures({fig: out / f"episode_{first.seed}.png"}, dpi=110)
