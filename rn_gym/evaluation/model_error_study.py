"""The model-error study (`rn-gym model-error`): the analytic controllers on the paper's scenarios,
nominal and with a perturbed simulated robot (the envs' ``model_error``); the controllers keep the
nominal analytic model."""

from __future__ import annotations

from typing import Any

import gymnasium as gym

from rn_gym import ENV_IDS
from rn_gym.baselines import controllers_for
from rn_gym.envs import task_of
from rn_gym.envs.choices import PAPER_SCENARIO
from rn_gym.evaluation.episodes import evaluate, run_policy_episode
from rn_gym.policies import ControllerPolicy
from rn_gym.util.progress import progress_bar


def model_error_study(model_error: float = 0.2, n_episodes: int = 20, seed: int = 0) -> list[dict[str, Any]]:
    """Each analytic controller on its env's paper scenario: nominal (one episode) and with
    ``model_error`` (``n_episodes`` perturbed robots, seeds ``seed ...``)."""
    rows = []
    paper = {"scenario": PAPER_SCENARIO}
    controllers = {env_id: controllers_for(task_of(env_id)) for env_id in ENV_IDS}
    progress = progress_bar(total=sum(map(len, controllers.values())), desc="model-error study", unit="controller")
    for env_id, names in controllers.items():
        with gym.make(env_id) as nominal_env, gym.make(env_id, model_error=model_error) as perturbed_env:
            for name in names:
                progress.set_postfix_str(f"{env_id}/{name}")
                nominal = run_policy_episode(ControllerPolicy.for_env(name, nominal_env), nominal_env, seed, paper)
                perturbed = evaluate(
                    ControllerPolicy.for_env(name, perturbed_env), perturbed_env, n_episodes, seed, paper
                )
                rows.append(
                    {
                        "env_id": env_id,
                        "controller": name,
                        "model_error": model_error,
                        "nominal_peak_base_deviation_deg": nominal.peak_base_deviation_deg,
                        "nominal_success": nominal.success,
                        **perturbed.summary(),
                    }
                )
                progress.update()
    progress.close()
    return rows


def markdown_table(rows: list[dict[str, Any]]) -> str:
    """The study as a markdown table (deviations in deg)."""
    n = rows[0]["model_error"]
    lines = [
        f"| env | controller | nominal peak | peak, model_error={n} (mean +- std) | x nominal | max "
        "| success nominal -> perturbed |",
        "|---|---|---|---|---|---|---|",
    ]
    lines += [
        f"| {r['env_id']} | {r['controller']} | {r['nominal_peak_base_deviation_deg']:.4g} | "
        f"{r['mean_peak_base_deviation_deg']:.4g} +- {r['std_peak_base_deviation_deg']:.2g} | "
        f"{r['mean_peak_base_deviation_deg'] / r['nominal_peak_base_deviation_deg']:.3g} | "
        f"{r['max_peak_base_deviation_deg']:.4g} | {r['nominal_success']:d} -> {r['success_rate']:.0%} |"
        for r in rows
    ]
    return "\n".join(lines)
