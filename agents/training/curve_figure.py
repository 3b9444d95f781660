"""`rn-gym curves RUN... --out DIR`: learning curves of run folders, by method, mean and spread
over seeds.

A run's method is its algorithm and action mode (with its ``model_error``, and where it started
from, when a run records them); runs of one env and method are its seeds. Each run's
``curve.jsonl`` points (the same fixed validation episodes at every point, see
:mod:`rn_gym.agents.training.learning_curve`) are put on a common grid of env steps (each run's curve held at its
last point beyond its end, none before its first), and the grid's mean, minimum and maximum over
seeds are written to ``DIR/curves.json`` and drawn, per env, in ``DIR/<env>_curves.png``: success
rate and peak base deviation against env steps.
"""

from __future__ import annotations

import json
from collections import defaultdict
from pathlib import Path
from typing import Any

import numpy as np

from rn_gym.agents.pretrained import PREFIX
from rn_gym.agents.training.learning_curve import read_curve
from rn_gym.agents.training.run_folder import CURVE, read_record
from rn_gym.envs import action_mode_of
from rn_gym.util.files import write_text_whole

GRID_POINTS = 50
REACHED_SUCCESS = 0.8
"""A method "reaches" success when the mean over its seeds of the validation success rate does."""
PANELS = (
    ("success_rate", "success rate (validation)", "linear"),
    ("mean_peak_base_deviation_deg", "peak base deviation (deg)", "log"),
)


def _source(init: str) -> str:
    """How a method names an ``--init`` source: a shipped agent by name, a run by its algorithm."""
    if init.startswith(PREFIX):
        return init
    path = Path(init)
    try:
        return str(read_record(path if path.is_dir() else path.parent)["algo"])
    except (ValueError, KeyError):
        return path.name


def method_of(record: dict[str, Any]) -> str:
    """The method of a run: algorithm, action mode (and model error), and its start when it
    records one."""
    env_kwargs = record.get("env_kwargs") or {}
    mode = action_mode_of(env_kwargs)
    error = f", model_error {env_kwargs['model_error']:g}" if env_kwargs.get("model_error") else ""
    start = f" from {_source(record['init'])}" if record.get("init") else ""
    return f"{record['algo']} ({mode}{error}){start}"


def load_runs(run_dirs: list[Path]) -> dict[tuple[str, str], list[tuple[int, list[dict[str, Any]]]]]:
    """``{(env_id, method): [(seed, points), ...]}``; ``ValueError`` for a folder without a curve."""
    runs: dict[tuple[str, str], list[tuple[int, list[dict[str, Any]]]]] = defaultdict(list)
    for run_dir in run_dirs:
        if not (run_dir / CURVE).is_file():
            raise ValueError(f"{run_dir} has no {CURVE}: train it with -params curve_freq:<steps>")
        record = read_record(run_dir)
        runs[record["env_id"], method_of(record)].append((record["seed"], read_curve(run_dir / CURVE)))
    return dict(runs)


def aggregate(seeds: list[tuple[int, list[dict[str, Any]]]]) -> dict[str, Any]:
    """Mean, minimum and maximum over seeds of each curve metric on a common grid of env steps."""
    start = max(points[0]["env_steps"] for _, points in seeds)
    end = max(points[-1]["env_steps"] for _, points in seeds)
    grid = np.linspace(start, end, GRID_POINTS) if end > start else np.array([float(end)])
    result: dict[str, Any] = {"env_steps": grid.tolist(), "seeds": sorted(seed for seed, _ in seeds)}
    for metric, _, _ in PANELS:
        values = np.array(
            [np.interp(grid, [p["env_steps"] for p in points], [p[metric] for p in points]) for _, points in seeds]
        )
        result[metric] = {
            "mean": values.mean(axis=0).tolist(),
            "min": values.min(axis=0).tolist(),
            "max": values.max(axis=0).tolist(),
        }
    result["env_steps_to_reach"] = steps_to_reach(seeds)
    result["expert_queries"] = float(np.mean([points[-1].get("expert_queries", 0) for _, points in seeds]))
    return result


def steps_to_reach(seeds: list[tuple[int, list[dict[str, Any]]]], level: float = REACHED_SUCCESS) -> float | None:
    """The first env steps at which the mean over seeds of the success rate reaches ``level``,
    on the union of the seeds' own points (each seed held at its last point beyond its end);
    ``None`` when it never does."""
    for x in sorted({p["env_steps"] for _, points in seeds for p in points}):
        rates = [
            np.interp(x, [p["env_steps"] for p in points], [p["success_rate"] for p in points]) for _, points in seeds
        ]
        if np.mean(rates) >= level:
            return float(x)
    return None


def seeds_phrase(count: int) -> str:
    """``1 seed``, ``3 seeds``."""
    return f"{count} seed" if count == 1 else f"{count} seeds"


def plot(curves: dict[str, dict[str, Any]], env_id: str, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import FixedLocator

    from rn_gym.evaluation.figures import save_figures

    fig, axes = plt.subplots(1, len(PANELS), figsize=(11, 3.8))
    for method, curve in curves.items():
        x = np.array(curve["env_steps"])
        for ax, (metric, label, scale) in zip(axes, PANELS, strict=True):
            line = ax.plot(x, curve[metric]["mean"], label=f"{method}, {seeds_phrase(len(curve['seeds']))}")[0]
            ax.fill_between(x, curve[metric]["min"], curve[metric]["max"], color=line.get_color(), alpha=0.2)
            ax.set(xlabel="env steps (log beyond 1,000)", ylabel=label, yscale=scale)
    end = max(curve["env_steps"][-1] for curve in curves.values())
    decades = [10.0**k for k in range(3, int(np.log10(max(end, 1))) + 1)]
    for ax in axes:
        ax.set_xscale("symlog", linthresh=1000)
        ax.set_xlim(0, end)
        ax.xaxis.set_major_locator(FixedLocator([0, *(decades or [end])]))  # symlog's own overlap below 1,000
    axes[0].legend(fontsize=7)
    fig.suptitle(f"{env_id}: mean over seeds, band from the worst to the best seed")
    save_figures({fig: path}, dpi=110)


def markdown_table(curves: dict[str, dict[str, Any]]) -> str:
    """Per env and method: seeds, env steps until the mean success reaches 80%, env steps and
    expert queries in all, and the last point's mean success and peak base deviation (the
    validation episodes)."""
    lines = [
        f"| env | method | seeds | env steps to {REACHED_SUCCESS:.0%} success | env steps in all | expert queries "
        "| final success | final peak base deviation (deg) |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for env_id, methods in curves.items():
        for method, curve in methods.items():
            reached = curve["env_steps_to_reach"]
            lines.append(
                f"| {env_id} | {method} | {', '.join(map(str, curve['seeds']))} | "
                f"{'never' if reached is None else f'{reached:,.0f}'} | {curve['env_steps'][-1]:,.0f} | "
                f"{curve['expert_queries']:,.0f} | {curve['success_rate']['mean'][-1]:.0%} | "
                f"{curve['mean_peak_base_deviation_deg']['mean'][-1]:.2g} |"
            )
    return "\n".join(lines)


def write_curves(run_dirs: list[Path], out: Path) -> dict[str, dict[str, Any]]:
    """The curves of ``run_dirs`` into ``out`` (``curves.json``, ``curves.md`` and one figure per env)."""
    runs = load_runs(run_dirs)
    out.mkdir(parents=True, exist_ok=True)
    by_env: dict[str, dict[str, Any]] = defaultdict(dict)
    for (env_id, method), seeds in sorted(runs.items()):
        by_env[env_id][method] = aggregate(seeds)
    for env_id, curves in by_env.items():
        plot(curves, env_id, out / f"{env_id.split('/')[-1]}_curves.png")
    write_text_whole(out / "curves.json", json.dumps(by_env, indent=1))
    write_text_whole(out / "curves.md", markdown_table(by_env) + "\n")
    return dict(by_env)
