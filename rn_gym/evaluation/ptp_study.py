"""The optimised PTP measured: every test episode against the paper's PTP controllers, and what
limits the plan on the paper's case.

- :func:`score_episodes`: the PTP env's episodes (by default the test episodes, seeded
  1,000,000 on), each controller of the PTP task on each, with the peak base deviation, success,
  contact, pybullet's smallest clearance along the motion (at every control step) and, for the
  planner, the CPU time of its plan; learned policies beside them (``learned``), each measured
  against the planner. Episodes run in parallel processes (``jobs``); each plan is
  single-threaded, so its CPU time is what it costs on one core.
- :func:`limits_study`: the paper's case planned with other clearance margins and durations, and
  with no clearance at all (the method's bound, through the base), tracked on the simulator.

Both write a CSV of their rows, a JSON summary, a markdown table and a figure into ``out``.
"""

from __future__ import annotations

import functools
import json
import multiprocessing
from collections.abc import Callable, Iterable, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from rn_gym.baselines import OptimizedPTP, controllers_for
from rn_gym.control.references import GoalReference
from rn_gym.control.scenarios import paper_scenarios
from rn_gym.envs.choices import RANDOM_SCENARIO
from rn_gym.evaluation.episodes import EVALUATION_SEED, PolicyFactory, Predictor
from rn_gym.evaluation.figures import save_figures
from rn_gym.evaluation.paper.scenario_runner import common_metrics, run_scenario
from rn_gym.evaluation.paper_bounds import (
    LEARNED_PTP_MIN_SUCCESS,
    LEARNED_PTP_TO_OPTIMIZED_MAX,
    OPTIMIZED_TO_THREE_PHASE_MAX,
)
from rn_gym.evaluation.trajectory import episode_metrics, record_trajectory
from rn_gym.physics.model import SpaceRobotModel
from rn_gym.physics.simulator import FreeFloatingSimulator
from rn_gym.policies import ControllerPolicy
from rn_gym.util.files import write_csv_whole, write_text_whole
from rn_gym.util.progress import progress_bar
from rn_gym.validation import check_integer

if TYPE_CHECKING:
    import gymnasium as gym

PTP_ENV = "rn_gym/PTP-v1"
PLANNER = OptimizedPTP.name
REFERENCE = "three_phase"  # the paper's PTP, which the planner is measured against
MARGINS_M = (0.005, 0.01, 0.015, 0.02, 0.025, 0.03)  # 0.025: the planner's default
DURATIONS_S = (20.0, 30.0, 45.0)
LIMITS_PHYSICS_HZ = 1000.0  # the limits study runs as rn-gym reproduce does
LIMITS_CONTROL_HZ = 100.0


# ---------------------------------------------------------------------- test episodes
def _ptp_env(env_kwargs: dict[str, Any]) -> gym.Env:
    """The PTP env, made in a worker process (a fresh one registers the envs on import)."""
    import gymnasium as gym

    import rn_gym  # noqa: F401

    return gym.make(PTP_ENV, **env_kwargs)


def _episode_rows(task: tuple[int, dict[str, Any], tuple[tuple[str, PolicyFactory], ...]]) -> list[dict[str, Any]]:
    """Every PTP controller, and every other policy named, on the episode seeded ``seed`` (one
    worker's job)."""
    seed, env_kwargs, others = task
    env = _ptp_env(env_kwargs)
    rows = []
    factories: list[tuple[str, PolicyFactory]] = [
        (name, functools.partial(ControllerPolicy.for_env, name)) for name in controllers_for("ptp")
    ]
    try:
        for name, factory in [*factories, *others]:
            policy = factory(env)
            trajectory = record_trajectory(policy, env, seed, {"scenario": RANDOM_SCENARIO})
            metrics = episode_metrics(trajectory)
            sim = env.unwrapped.sim  # type: ignore[attr-defined]
            clearance = min(_clearance_at(sim, q) for q in trajectory.q)
            plan = _plan_info(policy)
            rows.append(
                {
                    "seed": seed,
                    "controller": name,
                    "success": trajectory.success,
                    "collision": trajectory.collision,
                    "peak_base_deviation_deg": metrics["peak_base_deviation_deg"],
                    "final_task_error_deg": metrics["final_task_error"],
                    "min_clearance_m": clearance,
                    "predicted_peak_deg": plan.get("predicted_peak_deg", ""),
                    "plan_cpu_s": plan.get("plan_cpu_s", ""),
                }
            )
    finally:
        env.close()
    return rows


def _plan_info(policy: Predictor) -> dict[str, Any]:
    """What a planning controller says of its last plan (its ``plan_info``), else nothing."""
    controllers = getattr(policy, "controllers", None)
    return getattr(controllers[0], "plan_info", {}) if controllers else {}


def _clearance_at(sim: FreeFloatingSimulator, q: np.ndarray) -> float:
    sim.reset(q)
    return sim.clearance()


def parallel_rows(
    work: Callable[[Any], list[dict[str, Any]]], tasks: Sequence[Any], jobs: int, desc: str
) -> list[dict[str, Any]]:
    """``work`` on every task, ``jobs`` processes at a time (fresh ones: no simulator is shared)."""
    check_integer(jobs, "jobs")
    rows: list[dict[str, Any]] = []
    bar = progress_bar(total=len(tasks), desc=desc, unit="case")
    if jobs == 1:
        for task in tasks:
            rows += work(task)
            bar.update()
    else:
        with multiprocessing.get_context("spawn").Pool(min(jobs, len(tasks))) as pool:
            for result in pool.imap(work, tasks):
                rows += result
                bar.update()
    bar.close()
    return rows


def score_episodes(
    n_episodes: int = 50,
    seed: int = EVALUATION_SEED,
    env_kwargs: dict[str, Any] | None = None,
    jobs: int = 1,
    learned: Mapping[str, PolicyFactory] | None = None,
) -> list[dict[str, Any]]:
    """A row per PTP controller (and per ``learned`` policy, by name: a factory of the policy
    for an env that a worker process can receive) and episode, the episodes seeded ``seed`` on."""
    check_integer(n_episodes, "n_episodes")
    check_integer(seed, "seed", low=0)
    others = tuple((learned or {}).items())
    tasks = [(seed + i, dict(env_kwargs or {}), others) for i in range(n_episodes)]
    return parallel_rows(_episode_rows, tasks, jobs, "ptp episodes")


def episodes_summary(rows: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """Per controller: success and contact rates, mean and largest peak, smallest clearance; for
    the planner also its peak over the reference's on each episode and its plan CPU time."""
    by_name: dict[str, list[dict[str, Any]]] = {}
    for row in rows:
        by_name.setdefault(row["controller"], []).append(row)
    summary: dict[str, Any] = {"episodes": len(by_name[REFERENCE]), "controllers": {}}
    for name, own in by_name.items():
        peaks = np.array([row["peak_base_deviation_deg"] for row in own])
        summary["controllers"][name] = {
            "success_rate": float(np.mean([row["success"] for row in own])),
            "collision_rate": float(np.mean([row["collision"] for row in own])),
            "mean_peak_deg": float(peaks.mean()),
            "max_peak_deg": float(peaks.max()),
            "min_clearance_m": float(min(row["min_clearance_m"] for row in own)),
        }
    ratios = _ratios(by_name[PLANNER], by_name[REFERENCE])
    summary["ratio_to_reference"] = {"mean": float(ratios.mean()), "max": float(ratios.max())}
    summary["plan_cpu_s"] = {
        name: {"median": float(np.median(cpu)), "max": float(cpu.max()), "mean": float(cpu.mean())}
        for name, own in by_name.items()
        if len(cpu := np.array([float(row["plan_cpu_s"]) for row in own if row["plan_cpu_s"] != ""])) == len(own)
    }
    planner_mean = summary["controllers"][PLANNER]["mean_peak_deg"]
    summary["learned_over_planner"] = {
        name: summary["controllers"][name]["mean_peak_deg"] / planner_mean
        for name in by_name
        if name not in controllers_for("ptp")
    }
    return summary


def _ratios(planner: Sequence[dict[str, Any]], reference: Sequence[dict[str, Any]]) -> np.ndarray:
    peaks = {row["seed"]: row["peak_base_deviation_deg"] for row in reference}
    return np.array([row["peak_base_deviation_deg"] / peaks[row["seed"]] for row in planner])


def episodes_table(summary: dict[str, Any]) -> str:
    """The summary as markdown."""
    env_kwargs = summary.get("env_kwargs") or {}
    arguments = ", ".join(f"`{key}={value}`" for key, value in env_kwargs.items()) or "the env's defaults"
    lines = [
        f"{summary['episodes']} episodes of `{PTP_ENV}` seeded {summary.get('seed', EVALUATION_SEED):,} on "
        f"(`joint_velocity` actions, {arguments}).",
        "",
        "| controller | success | contact | mean peak (deg) | largest peak (deg) | least clearance (cm) |",
        "|---|---|---|---|---|---|",
    ]
    for name, values in summary["controllers"].items():
        lines.append(
            f"| `{name}` | {values['success_rate']:.0%} | {values['collision_rate']:.0%} | "
            f"{values['mean_peak_deg']:.3g} | {values['max_peak_deg']:.3g} | {100 * values['min_clearance_m']:.2f} |"
        )
    ratio = summary["ratio_to_reference"]
    lines += [
        "",
        f"`{PLANNER}` over `{REFERENCE}` on the same episode: mean {ratio['mean']:.3f}, largest {ratio['max']:.3f} "
        f"(the project's bound: {OPTIMIZED_TO_THREE_PHASE_MAX} on every episode).",
    ]
    lines += [
        f"`{name}`'s mean peak over `{PLANNER}`'s: {over:.3f} (the project's bound for a learned policy: "
        f"{LEARNED_PTP_TO_OPTIMIZED_MAX}, at {LEARNED_PTP_MIN_SUCCESS:.0%} success or more)."
        for name, over in summary.get("learned_over_planner", {}).items()
    ]
    lines += [
        f"`{name}`: CPU per plan, one core: median {cpu['median']:.3g} s, mean {cpu['mean']:.3g} s, "
        f"largest {cpu['max']:.3g} s."
        for name, cpu in summary["plan_cpu_s"].items()
    ]
    return "\n".join(lines)


def plot_episodes(rows: Sequence[dict[str, Any]], out: Path) -> list[Path]:
    """Each episode's peak under every controller, and the planner's ratio to the reference."""
    import matplotlib.pyplot as plt

    fig, (peaks_ax, ratio_ax) = plt.subplots(1, 2, figsize=(12, 3.8), width_ratios=(2, 1))
    names = list(dict.fromkeys(row["controller"] for row in rows))
    first = min(row["seed"] for row in rows)
    for name in names:
        own = [row for row in rows if row["controller"] == name]
        x = [row["seed"] - first for row in own]
        peaks_ax.plot(x, [row["peak_base_deviation_deg"] for row in own], "o", ms=4, label=name)
    peaks_ax.set(
        xlabel=f"episode (seed - {first:,})", ylabel="peak base deviation (deg)", yscale="log", title="every episode"
    )
    peaks_ax.legend(fontsize=7)
    ratios = _ratios([r for r in rows if r["controller"] == PLANNER], [r for r in rows if r["controller"] == REFERENCE])
    ratio_ax.hist(ratios, bins=15, range=(0.0, max(1.2 * OPTIMIZED_TO_THREE_PHASE_MAX, ratios.max())), color="C1")
    ratio_ax.axvline(OPTIMIZED_TO_THREE_PHASE_MAX, color="k", ls=":", label=f"bound {OPTIMIZED_TO_THREE_PHASE_MAX}")
    ratio_ax.set(xlabel=f"{PLANNER} / {REFERENCE}, peak", ylabel="episodes", title="same episode, ratio")
    ratio_ax.legend(fontsize=7)
    return save_figures({fig: out / "test_episodes.png"}, dpi=110)


# ---------------------------------------------------------------------- plans alone
def planned_episode(name: str, seed: int, env_kwargs: dict[str, Any], options: dict[str, Any]) -> ControllerPolicy:
    """The PTP controller ``name`` (with ``options``) as an expert acting on the env: after its
    first step on the episode seeded ``seed``, so that it has made (or read) its plan."""
    env = _ptp_env(env_kwargs)
    try:
        policy = ControllerPolicy.for_env(name, env, **options)
        observation, _ = env.reset(seed=seed, options={"scenario": RANDOM_SCENARIO})
        policy.predict(observation)
    finally:
        env.close()
    return policy


def _plan_row(task: tuple[int, dict[str, Any], dict[str, Any]]) -> list[dict[str, Any]]:
    """The planner's plan of the episode seeded ``seed``, made (or found in the cache) as an
    expert acting on the env makes it."""
    seed, env_kwargs, options = task
    planner = planned_episode(PLANNER, seed, env_kwargs, options).controllers[0]
    return [{"seed": seed, **planner.plan_info}]  # type: ignore[attr-defined]


def make_plans(
    n_episodes: int, seed: int, env_kwargs: dict[str, Any], options: dict[str, Any], jobs: int = 1
) -> list[dict[str, Any]]:
    """Plan (into the cache) the episodes seeded ``seed`` on, with the planner's ``options``:
    what an imitation run with ``episode_pool`` (seeds from
    :data:`rn_gym.evaluation.episodes.TRAINING_POOL_SEED`) then finds ready."""
    check_integer(n_episodes, "n_episodes")
    check_integer(seed, "seed", low=0)
    tasks = [(seed + i, dict(env_kwargs), dict(options)) for i in range(n_episodes)]
    return parallel_rows(_plan_row, tasks, jobs, "plans")


def run_plans(
    n_episodes: int, seed: int, env_kwargs: dict[str, Any], options: dict[str, Any], jobs: int, out: Path
) -> Iterable[Path]:
    """`rn-gym ptp-study plans`: plan the episodes, write what each plan predicts and cost."""
    rows = make_plans(n_episodes, seed, env_kwargs, options, jobs)
    cpu = np.array([row["plan_cpu_s"] for row in rows])
    summary: dict[str, Any] = {
        "seed": seed,
        "episodes": n_episodes,
        "options": options,
        "cached_before": int(sum(row["cached"] for row in rows)),
        "plan_cpu_s": {"median": float(np.median(cpu)), "max": float(cpu.max())},
        "mean_predicted_peak_deg": float(np.mean([row["predicted_peak_deg"] for row in rows])),
    }
    table = (
        f"{n_episodes} plans from seed {seed:,} ({summary['cached_before']} found in the cache), options {options}: "
        f"predicted peak {summary['mean_predicted_peak_deg']:.3g} deg on average, "
        f"CPU per plan median {summary['plan_cpu_s']['median']:.1f} s, largest {summary['plan_cpu_s']['max']:.1f} s."
    )
    print(table)
    return write_study(rows, summary, table, out, "plans")


# ---------------------------------------------------------------------- limits
def limits_cases() -> list[tuple[str, float, dict[str, Any]]]:
    """(what varies, its value, the planner's options and duration): margins at the task's
    duration, durations at the default margin, and no clearance term at all."""
    duration = paper_scenarios().ptp.duration
    cases = [("margin_m", m, {"margin": m, "duration": duration}) for m in MARGINS_M]
    cases += [("duration_s", d, {"duration": d}) for d in DURATIONS_S]
    cases.append(("no_clearance", 0.0, {"clearance_weight": 0.0, "duration": duration}))
    return cases


def _limit_row(case: tuple[str, float, dict[str, Any]]) -> list[dict[str, Any]]:
    varied, value, options = case
    scenario = paper_scenarios().ptp
    model = SpaceRobotModel.default()
    options = dict(options)
    duration = options.pop("duration")
    controller = OptimizedPTP(model, duration, **options)
    with FreeFloatingSimulator(physics_hz=LIMITS_PHYSICS_HZ) as sim:
        recording = run_scenario(
            sim, controller, GoalReference(scenario.q_goal), scenario.q_start, duration, LIMITS_CONTROL_HZ
        )
    metrics = common_metrics(recording)
    return [
        {
            "varied": varied,
            "value": value,
            "peak_base_deviation_deg": metrics["peak_base_deviation_deg"],
            "predicted_peak_deg": controller.plan_info["predicted_peak_deg"],
            "min_clearance_m": metrics["min_clearance_m"],
            "final_task_error_deg": metrics["final_task_error_deg"],
            "plan_cpu_s": controller.plan_info["plan_cpu_s"],
        }
    ]


def limits_study(jobs: int = 1) -> list[dict[str, Any]]:
    """A row per case of :func:`limits_cases`, on the paper's case."""
    return parallel_rows(_limit_row, limits_cases(), jobs, "ptp limits")


def limits_table(rows: Sequence[dict[str, Any]]) -> str:
    """The rows as markdown."""
    lines = [
        "| varied | value | peak, tracked (deg) | peak, planned (deg) | least clearance (cm) | plan CPU (s) |",
        "|---|---|---|---|---|---|",
    ]
    for row in rows:
        value = f"{100 * row['value']:g} cm" if row["varied"] == "margin_m" else f"{row['value']:g} s"
        value = "none" if row["varied"] == "no_clearance" else value
        lines.append(
            f"| {row['varied']} | {value} | {row['peak_base_deviation_deg']:.3f} | {row['predicted_peak_deg']:.3f} | "
            f"{100 * row['min_clearance_m']:.2f} | {row['plan_cpu_s']:.0f} |"
        )
    return "\n".join(lines)


def plot_limits(rows: Sequence[dict[str, Any]], out: Path) -> list[Path]:
    """Peak against margin and against duration, with the no-clearance bound drawn across."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(10, 3.6), sharey=True)
    bound = [row for row in rows if row["varied"] == "no_clearance"]
    for ax, varied, scale, label in (
        (axes[0], "margin_m", 100.0, "clearance margin (cm)"),
        (axes[1], "duration_s", 1.0, "duration (s)"),
    ):
        own = [row for row in rows if row["varied"] == varied]
        x = [scale * row["value"] for row in own]
        ax.plot(x, [row["peak_base_deviation_deg"] for row in own], "o-", label="tracked in pybullet")
        ax.plot(x, [row["predicted_peak_deg"] for row in own], "s--", label="planned (analytic model)")
        if bound:
            ax.axhline(bound[0]["predicted_peak_deg"], color="k", ls=":", label="no clearance (through the base)")
        ax.set(xlabel=label, title=f"paper's case: peak against {label.split(' (')[0]}")
        ax.legend(fontsize=7)
    axes[0].set_ylabel("peak base deviation (deg)")
    return save_figures({fig: out / "limits.png"}, dpi=110)


# ---------------------------------------------------------------------- writing
def write_study(rows: Sequence[dict[str, Any]], summary: Any, table: str, out: Path, name: str) -> list[Path]:
    """``<name>.csv`` (the rows), ``<name>.json`` (the summary) and ``<name>.md`` (the table)."""
    paths = [out / f"{name}.csv", out / f"{name}.json", out / f"{name}.md"]
    fields = list(rows[0])
    write_csv_whole(paths[0], [fields, *([row[field] for field in fields] for row in rows)])
    write_text_whole(paths[1], json.dumps(summary, indent=2) + "\n")
    write_text_whole(paths[2], table + "\n")
    return paths


def run_episodes_study(
    n_episodes: int,
    seed: int,
    env_kwargs: dict[str, Any],
    jobs: int,
    out: Path,
    learned: Mapping[str, PolicyFactory] | None = None,
) -> Iterable[Path]:
    """`rn-gym ptp-study episodes`: score (the PTP controllers, and the ``learned`` policies
    beside them), summarise, write and draw."""
    import matplotlib

    matplotlib.use("Agg")
    rows = score_episodes(n_episodes, seed, env_kwargs, jobs, learned)
    summary = {"env_kwargs": env_kwargs, "seed": seed, **episodes_summary(rows)}
    table = episodes_table(summary)
    print(table)
    return [*write_study(rows, summary, table, out, "test_episodes"), *plot_episodes(rows, out)]


def run_limits_study(jobs: int, out: Path) -> Iterable[Path]:
    """`rn-gym ptp-study limits`: plan, track, write and draw."""
    import matplotlib

    matplotlib.use("Agg")
    rows = limits_study(jobs)
    table = limits_table(rows)
    print(table)
    return [*write_study(rows, rows, table, out, "limits"), *plot_limits(rows, out)]
