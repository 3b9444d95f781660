"""The aggregates of a benchmark grid, computed with rliable (Agarwal et al., *Deep RL at the
edge of the statistical precipice*, 2021) from the runs' summaries: ``results.json``,
``results.md`` and a figure per env.

Each run has one **primary score** on its test episodes (:data:`PRIMARY`): the success rate on
Inspect and Deploy; on PTP, where the controllers all succeed and the question is what the motion
costs the base, the mean peak base deviation over the successful episodes (undefined for a run
with none). Per env and method, over its runs (seeds):

- the IQM (interquartile mean) and the mean, each with a 95% stratified-bootstrap interval;
- the probability of improvement over the best analytic controller (a deterministic controller
  is one run: its mean over the same episodes), ``P(X > Y)`` with its interval; on PTP a lower
  deviation is the improvement and a run without a successful episode is worse than any with one;
- a performance profile: the fraction of runs whose score beats each threshold.

A method whose runs all lack a primary score has no IQM, mean or profile, and its probability of
improvement is 0 (each of its runs is worse than the controller); one with some has its IQM and
mean over the runs that have one (and says how many), its probability of improvement and profile
over all its runs.
"""

from __future__ import annotations

import contextlib
import json
import os
import platform
import subprocess
import warnings
from collections.abc import Callable, Iterator, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from rn_gym.agents.benchmark.grid import Grid
from rn_gym.agents.benchmark.store import wall_s
from rn_gym.envs import task_of
from rn_gym.util.files import write_text_whole

PRIMARY: dict[str, tuple[str, bool]] = {
    "inspect": ("success rate", True),
    "deploy": ("success rate", True),
    "ptp": ("peak base deviation over successful episodes (deg)", False),
}
"""Per task, the primary score's description and whether higher is better."""
IQM_REPS = 5_000
"""Bootstrap replications of the IQM and mean intervals."""
POI_REPS = 1_000
"""Bootstrap replications of the probability of improvement (each runs a Mann-Whitney U test)
and of the performance profiles' bands."""
RANDOM_STATE = 0
"""Seed of every bootstrap (:func:`_seeded_bootstrap`): the aggregates are the same at every rerun."""
RESULTS = "results.json"


def primary_score(summary: Mapping[str, Any]) -> float | None:
    """The run's primary score (:data:`PRIMARY`), ``None`` when undefined."""
    episodes = summary["episodes"]
    success = np.asarray(episodes["success_rate"], dtype=float)
    if PRIMARY[task_of(summary["env_id"])][1]:
        return float(success.mean())
    if not success.any():
        return None
    return float(np.asarray(episodes["peak_base_deviation_deg"])[success > 0].mean())


def _oriented(scores: list[float | None], higher_better: bool) -> np.ndarray:
    """Scores as an (n, 1) matrix where higher is better: negated when lower is, a run without
    a score at minus infinity."""
    values = [-np.inf if score is None else (score if higher_better else -score) for score in scores]
    return np.asarray(values, dtype=float)[:, None]


@contextlib.contextmanager
def _seeded_bootstrap() -> Iterator[None]:
    """NumPy's global generator seeded with :data:`RANDOM_STATE` for one rliable bootstrap, its
    state restored after: rliable's stratified bootstraps draw their resamples from
    ``np.random.choice``, not from the ``random_state`` they are given (rliable 1.2.0)."""
    state = np.random.get_state()
    np.random.seed(RANDOM_STATE)
    try:
        yield
    finally:
        np.random.set_state(state)


def _bootstrap(func: Callable[..., float], arrays: list[np.ndarray], reps: int) -> dict[str, Any]:
    """``func`` of the (runs, 1) ``arrays`` with its 95% stratified-bootstrap interval
    (rliable's ``get_interval_estimates``); every array of one run resamples to itself, so its
    interval is the point, given without resampling."""
    from rliable import library

    point = float(func(*arrays))
    if all(len(array) == 1 for array in arrays):
        return {"mean": point, "ci95": [point, point]}
    with _seeded_bootstrap(), warnings.catch_warnings():  # rliable hands arch a RandomState, which arch deprecates
        warnings.simplefilter("ignore", FutureWarning)
        _, intervals = library.get_interval_estimates(
            {"m": arrays if len(arrays) > 1 else arrays[0]},
            lambda *x: np.array([func(*x)]),
            reps=reps,
            random_state=np.random.RandomState(RANDOM_STATE),
        )
    low, high = intervals["m"][:, 0]
    return {"mean": point, "ci95": [float(low), float(high)]}


def _interval_estimates(scores: np.ndarray) -> dict[str, dict[str, Any]]:
    """IQM and mean of ``scores`` ((runs, 1)) with stratified-bootstrap 95% intervals."""
    from rliable import metrics

    return {
        "iqm": _bootstrap(metrics.aggregate_iqm, [scores], IQM_REPS),
        "mean": _bootstrap(metrics.aggregate_mean, [scores], IQM_REPS),
    }


def probability_of_improvement(scores_x: np.ndarray, scores_y: np.ndarray) -> dict[str, Any]:
    """rliable's ``P(X > Y)`` of oriented (n, 1) scores, with its 95% bootstrap interval."""
    from rliable import metrics

    return _bootstrap(metrics.probability_of_improvement, [scores_x, scores_y], POI_REPS)


def _method_runs(grid: Grid, summaries: Mapping[str, dict[str, Any]], env_id: str, method: str) -> dict[str, Any]:
    runs = [run for run in grid.runs if run.env_id == env_id and run.method == method]
    found = [summaries[run.run_id] for run in runs if run.run_id in summaries]
    scores = [primary_score(summary) for summary in found]
    row: dict[str, Any] = {
        "kind": runs[0].kind,
        "seeds": [run.seed for run in runs],
        "finished_seeds": [summary["seed"] for summary in found],
        "scores": scores,
        "runs_with_score": sum(score is not None for score in scores),
    }
    if found:
        row["success_rate"] = float(np.mean([summary["metrics"]["success_rate"]["mean"] for summary in found]))
        row["peak_base_deviation_deg"] = float(
            np.mean([summary["metrics"]["peak_base_deviation_deg"]["mean"] for summary in found])
        )
        row["env_steps"] = float(np.mean([summary["env_steps"] for summary in found]))
        row["cpu_s"] = float(sum(summary["cpu_s"] for summary in found))
    defined = np.asarray([score for score in scores if score is not None], dtype=float)[:, None]
    if len(defined):
        row.update(_interval_estimates(defined))
    return row


def _best_controller(rows: Mapping[str, dict[str, Any]], higher_better: bool) -> str | None:
    """The analytic controller with the best primary score (one run each)."""
    scored = {
        name: row["scores"][0]
        for name, row in rows.items()
        if name.startswith("controller:") and row["scores"] and row["scores"][0] is not None
    }
    if not scored:
        return None
    return (max if higher_better else min)(scored, key=lambda name: scored[name])


def _env_results(grid: Grid, summaries: Mapping[str, dict[str, Any]], env_id: str) -> dict[str, Any]:
    description, higher_better = PRIMARY[task_of(env_id)]
    rows = {method: _method_runs(grid, summaries, env_id, method) for method in grid.methods[env_id]}
    best = _best_controller(rows, higher_better)
    for name, row in rows.items():
        if best is not None and name != best and row["scores"]:
            row["probability_of_improvement"] = probability_of_improvement(
                _oriented(row["scores"], higher_better), _oriented(rows[best]["scores"], higher_better)
            )
    return {"primary_score": description, "higher_is_better": higher_better, "best_controller": best, "methods": rows}


def _commit() -> str | None:
    """The git commit of the rn-gym code that aggregates (not of the working folder's repository);
    ``None`` outside a git checkout."""
    try:
        result = subprocess.run(
            ["git", "rev-parse", "HEAD"],
            capture_output=True,
            text=True,
            check=True,
            timeout=10,
            cwd=Path(__file__).resolve().parent,
        )
    except (OSError, subprocess.SubprocessError):
        return None
    return result.stdout.strip()


def aggregate(grid: Grid, summaries: Mapping[str, dict[str, Any]], out: Path, command: str) -> dict[str, Any]:
    """The grid's results from ``summaries`` (those of its runs that finished)."""
    missing = [run.run_id for run in grid.runs if run.run_id not in summaries]
    return {
        "grid": Path(grid.source).name,
        "config_hash": grid.config_hash,
        "commit": _commit(),
        "command": command,
        "machine": {
            "system": platform.platform(),
            "processor": platform.processor() or platform.machine(),
            "cpus": os.cpu_count(),
        },
        "evaluation": grid.evaluation.__dict__,
        "env_kwargs": grid.env_kwargs,
        "runs": {"expected": len(grid.runs), "finished": len(grid.runs) - len(missing), "missing": missing},
        "cpu_s": float(sum(summary["cpu_s"] for summary in summaries.values())),
        "wall_s": wall_s(out),
        "envs": {env_id: _env_results(grid, summaries, env_id) for env_id in grid.envs},
    }


def _cell(entry: Mapping[str, Any] | None, digits: str = ".3g") -> str:
    if entry is None:
        return "-"
    low, high = entry["ci95"]
    return f"{entry['mean']:{digits}} [{low:{digits}}, {high:{digits}}]"


def _row(name: str, row: Mapping[str, Any]) -> str:
    seeds = f"{len(row['finished_seeds'])}/{len(row['seeds'])}"
    if row["runs_with_score"] < len(row["finished_seeds"]):
        seeds += f" ({row['runs_with_score']} scored)"
    steps = f"{row['env_steps']:,.0f}" if row.get("env_steps") else "-"
    success = f"{row['success_rate']:.0%}" if "success_rate" in row else "-"
    cpu = f"{row['cpu_s'] / 60:.1f}" if "cpu_s" in row else "-"
    poi = _cell(row.get("probability_of_improvement"), ".2f")
    cells = [name, seeds, steps, _cell(row.get("iqm")), _cell(row.get("mean")), poi, success, cpu]
    return "| " + " | ".join(cells) + " |"


def results_table(results: Mapping[str, Any]) -> str:
    """The results as markdown: per env, one row per method (the results table of docs/site/benchmark.md)."""
    runs, machine = results["runs"], results["machine"]
    lines = [
        f"Grid `{results['grid']}` (config hash `{results['config_hash']}`): "
        f"{runs['finished']} of {runs['expected']} runs finished, {results['cpu_s'] / 3600:.2f} CPU-hours, "
        f"{results['wall_s'] / 3600:.2f} h of wall on {machine['cpus']} CPUs ({machine['system']}); "
        f"{results['evaluation']['episodes']} test episodes per run from seed {results['evaluation']['seed']}. "
        f"Command: `{results['command']}`.",
    ]
    for env_id, env in results["envs"].items():
        direction = "higher" if env["higher_is_better"] else "lower"
        lines += [
            "",
            f"**{env_id}**: primary score {env['primary_score']} ({direction} is better); "
            f"improvement over the best controller, {env['best_controller'] or '-'}.",
            "",
            "| method | seeds | env steps | IQM [95% CI] | mean [95% CI] | P(improve) [95% CI] | success | CPU min |",
            "|---|---|---|---|---|---|---|---|",
            *(_row(name, row) for name, row in env["methods"].items()),
        ]
    return "\n".join(lines)


def _plot_env(env_id: str, env: Mapping[str, Any], path: Path) -> None:
    """IQM intervals and performance profiles of one env's methods."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from rliable import library

    from rn_gym.evaluation.figures import save_figures

    rows = {name: row for name, row in env["methods"].items() if "iqm" in row}
    higher = env["higher_is_better"]
    fig, (bars, profile) = plt.subplots(1, 2, figsize=(12, 0.4 * len(rows) + 2.5))
    for index, row in enumerate(rows.values()):
        low, high = row["iqm"]["ci95"]
        bars.plot([low, high], [index, index], lw=6, alpha=0.5, solid_capstyle="butt")
        bars.plot(row["iqm"]["mean"], index, "k|", ms=12)
    bars.set_yticks(range(len(rows)), list(rows), fontsize=8)
    bars.set(xlabel=f"IQM of {env['primary_score']}", title=f"{env_id}: IQM, 95% CI")
    finite = [score for row in rows.values() for score in row["scores"] if score is not None]
    taus = np.linspace(0, 1, 101) if higher else np.geomspace(max(min(finite), 1e-9), max(finite) * 1.01, 101)
    oriented = {name: _oriented(row["scores"], higher) for name, row in rows.items()}
    thresholds = taus if higher else -taus
    with _seeded_bootstrap(), warnings.catch_warnings():  # rliable's create_performance_profile
        warnings.simplefilter("ignore", FutureWarning)
        profiles, bands = library.get_interval_estimates(
            oriented,
            lambda scores: library.score_distributions(scores, thresholds),
            reps=POI_REPS,
            random_state=np.random.RandomState(RANDOM_STATE),
        )
    for name, curve in profiles.items():
        (line,) = profile.plot(taus, curve, label=name)
        profile.fill_between(taus, bands[name][0], bands[name][1], color=line.get_color(), alpha=0.15)
    profile.set(
        xlabel=env["primary_score"],
        ylabel=f"fraction of runs {'above' if higher else 'below'}",
        xscale="linear" if higher else "log",
        title="performance profile",
    )
    profile.legend(fontsize=7)
    save_figures({fig: path}, dpi=110)


def write_results(results: Mapping[str, Any], out: Path) -> list[Path]:
    """``results.json``, ``results.md`` and ``figures/<env>.png`` in ``out``; the paths."""
    out.mkdir(parents=True, exist_ok=True)
    paths = [out / RESULTS, out / "results.md"]
    write_text_whole(paths[0], json.dumps(results, indent=1))
    write_text_whole(paths[1], results_table(results) + "\n")
    for env_id, env in results["envs"].items():
        if any("iqm" in row for row in env["methods"].values()):
            paths.append(out / "figures" / f"{env_id.split('/')[-1]}.png")
            paths[-1].parent.mkdir(exist_ok=True)
            _plot_env(env_id, env, paths[-1])
    return paths
