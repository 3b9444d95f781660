"""The analytic controllers and the shipped agents on a perturbed simulated robot (the envs'
``model_error``), the controllers keeping the nominal analytic model: the study and the comparison.

**The study** (``rn-gym model-error``, :func:`model_error_study`): each analytic controller on its
env's paper scenario, nominal (one episode) and perturbed (``n_episodes`` robots).

**The comparison** (``rn-gym model-error --compare``, :func:`compare_under_model_error`): under
model error, where does a gain come from? On the same randomised episodes of each task with a
perturbed simulated robot, every analytic controller of the task runs twice, on its nominal
analytic model:

- **feedforward**, as the paper has it (``joint_velocity`` actions, executed as given);
- **through the held** ``null_space`` **mode**: the same actions, projected into the reaction null
  space at every physics substep, with the arm absorbing the measured angular momentum (the
  base-rate feedback of the mode, not of the controller);

and every shipped agent of the task runs on its own env (its action mode) with the same
perturbation. Each row gives the success rate and the mean peak base deviation with their 95%
bootstrap intervals, and the paired differences of peak base deviation, episode by episode, from
the task's expert run feedforward and (for the agents) run through the held mode, with their
intervals: a controller's gain through the held mode is the mode's momentum feedback, an agent's
difference from the expert through the held mode is what learning adds.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from typing import Any

import gymnasium as gym

from rn_gym import ENV_IDS
from rn_gym.agents.pretrained import PretrainedAgent, load_pretrained, pretrained_names
from rn_gym.baselines import controllers_for, expert_for
from rn_gym.envs import action_mode_of, task_of
from rn_gym.envs.choices import PAPER_SCENARIO
from rn_gym.evaluation.episodes import EVALUATION_SEED, Evaluation, PolicyFactory, evaluate, run_policy_episode
from rn_gym.evaluation.statistics import bootstrap_ci, paired_difference
from rn_gym.policies import ControllerPolicy
from rn_gym.util.progress import progress_bar

FEEDFORWARD, HELD, LEARNED = "feedforward", "held null_space mode", "learned"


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


COMPARED = ("success_rate", "peak_base_deviation_deg")
"""The metrics of :data:`~rn_gym.evaluation.episodes.METRICS` the comparison gives, each with its
interval (the peak base deviation also episode by episode, for the paired differences)."""


def _row(env_id: str, policy: str, how: str, evaluation: Evaluation) -> dict[str, Any]:
    row: dict[str, Any] = {"env_id": env_id, "policy": policy, "how": how}
    for metric in COMPARED:
        values = [float(episode.metric(metric)) for episode in evaluation.episodes]
        row[metric] = {"mean": sum(values) / len(values), "ci95": list(bootstrap_ci(values))}
    row["peak_base_deviation_deg_per_episode"] = [e.peak_base_deviation_deg for e in evaluation.episodes]
    return row


def add_paired_differences(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """``rows`` of one env with the paired differences of peak base deviation from the task's
    expert: from it run feedforward (every row but its own), and for the learned rows from it
    run through the held mode too (what learning adds beyond the mode's feedback)."""
    expert = expert_for(task_of(rows[0]["env_id"]))
    runs = {(row["policy"], row["how"]): row["peak_base_deviation_deg_per_episode"] for row in rows}
    result = []
    for row in rows:
        row = dict(row)
        if (row["policy"], row["how"]) != (expert, FEEDFORWARD):
            row["peak_minus_expert_feedforward_deg"] = paired_difference(
                row["peak_base_deviation_deg_per_episode"], runs[expert, FEEDFORWARD]
            )
        if row["how"].startswith(LEARNED):
            row["peak_minus_expert_held_deg"] = paired_difference(
                row["peak_base_deviation_deg_per_episode"], runs[expert, HELD]
            )
        result.append(row)
    return result


def _policies(env_id: str, agents: list[PretrainedAgent]) -> list[tuple[str, str, dict[str, Any], PolicyFactory]]:
    """``(name, how, env kwargs, what builds the policy for an env)`` of every policy of
    ``env_id``'s task: its controllers both ways, and those of the shipped ``agents`` that act on
    ``env_id``."""
    entries: list[tuple[str, str, dict[str, Any], PolicyFactory]] = []
    for name in controllers_for(task_of(env_id)):
        build = functools.partial(ControllerPolicy.for_env, name)
        entries.append((name, FEEDFORWARD, {"action_mode": "joint_velocity"}, build))
        entries.append((name, HELD, {"action_mode": "null_space"}, build))
    for agent in agents:
        if agent.env_id == env_id:
            mode = action_mode_of(agent.env_kwargs)
            entries.append((f"pretrained:{agent.name}", f"{LEARNED} ({mode})", agent.env_kwargs, agent.policy))
    return entries


def compare_under_model_error(
    model_error: float = 0.2, n_episodes: int = 50, seed: int = EVALUATION_SEED, env_ids: Sequence[str] = tuple(ENV_IDS)
) -> list[dict[str, Any]]:
    """The rows of the comparison (see the module's docstring), episodes seeded ``seed ...``."""
    agents = [load_pretrained(name) for name in pretrained_names()]  # each loaded once
    plan = {env_id: _policies(env_id, agents) for env_id in env_ids}
    bar = progress_bar(total=sum(map(len, plan.values())), desc="model-error comparison", unit="policy")
    rows = []
    for env_id, entries in plan.items():
        evaluations = []
        for name, how, env_kwargs, build in entries:
            bar.set_postfix_str(f"{env_id} {name} {how}")
            with gym.make(env_id, **{**env_kwargs, "model_error": model_error}) as env:
                evaluations.append((name, how, evaluate(build(env), env, n_episodes, seed)))
            bar.update()
        env_rows = [
            {**_row(env_id, name, how, evaluation), "model_error": model_error} for name, how, evaluation in evaluations
        ]
        rows += add_paired_differences(env_rows)
    bar.close()
    return rows


def _interval(entry: dict[str, Any], digits: str = ".3g") -> str:
    low, high = entry["ci95"]
    return f"{entry['mean']:{digits}} [{low:{digits}}, {high:{digits}}]"


def comparison_table(rows: list[dict[str, Any]]) -> str:
    """The comparison as a markdown table."""
    lines = [
        "| env | policy | run | success [95% CI] | peak base deviation, deg [95% CI] | minus the expert feedforward, "
        "paired [95% CI] | minus the expert through the held mode, paired [95% CI] |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        success = r["success_rate"]
        low, high = success["ci95"]
        feedforward, held = r.get("peak_minus_expert_feedforward_deg"), r.get("peak_minus_expert_held_deg")
        lines.append(
            f"| {r['env_id']} | `{r['policy']}` | {r['how']} | {success['mean']:.0%} [{low:.0%}, {high:.0%}] | "
            f"{_interval(r['peak_base_deviation_deg'])} | "
            f"{'(reference)' if feedforward is None else _interval(feedforward)} | "
            f"{'-' if held is None else _interval(held)} |"
        )
    return "\n".join(lines)
