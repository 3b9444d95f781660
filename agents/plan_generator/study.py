"""``rn-gym ptp-study generator``: plan generators fitted on a pool of plans, each variant scored
on the validation episodes by the one evaluator, the best kept.

Two stages: the regression (:func:`~rn_gym.agents.plan_generator.generator.fit_generator`) with
each kind of features and ridge penalty, its path guarded; then the best once unguarded (to show
what the guard does), and the best of each kind refitted on the planner's own cost
(:func:`~rn_gym.agents.plan_generator.amortized.fit_on_cost`) within its
:data:`COST_BUDGETS` of training episodes and iterations, at each margin of
:data:`COST_MARGINS_M`. Every variant's generator is kept in ``variants/``, the best as
``generator.npz``.
"""

from __future__ import annotations

import shutil
import time
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import gymnasium as gym

from rn_gym.agents.plan_generator.amortized import TrainingEpisodes, fit_on_cost, training_episodes
from rn_gym.agents.plan_generator.generator import FEATURES, PlanGenerator, fit_generator
from rn_gym.agents.plan_generator.pool import PlanPool, plan_pool
from rn_gym.agents.plan_generator.tracker import generator_policy, nominal_model
from rn_gym.control.planning.path_optimization import PathCost
from rn_gym.control.planning.ptp_planner import PlannerOptions
from rn_gym.envs.choices import RANDOM_SCENARIO
from rn_gym.evaluation.episodes import VALIDATION_SEED, evaluate
from rn_gym.evaluation.ptp_study import PTP_ENV, parallel_rows, write_study
from rn_gym.physics.params import DEFAULT_ROBOT

GENERATOR_EXPERT_OPTIONS: dict[str, Any] = {
    "duration": 25.0,
    "settle_gain": 8.0,
    "margin": 0.05,
    "warm_start": True,
    "betas": [10.0, 30.0],
    "pace": "uniform",
}
"""The planner's options whose plans a generator learns by default: warm-started (every plan
refines the same reference loops, so plans vary smoothly with start and goal), a 5 cm margin
(room for the generator's error), ending 5 s early, at a uniform pace."""
RIDGES = (0.1, 1.0, 10.0, 100.0)
"""Ridge penalties tried for each kind of features."""
GUARD_M = 0.02
"""The clearance (m) a generated path is held to (:func:`~rn_gym.agents.plan_generator.generator.guarded_knots`)."""
COST_MARGINS_M = (PlannerOptions().margin,)
"""Clearance margins (m) of the cost a generator is refitted on: the planner's own (measured on
the validation episodes, linear features: 5 cm 1.68 deg, 3 cm 1.65 at 300 iterations; 2.5 cm
1.53 at 800)."""
COST_BETA = 30.0
"""The cost's sharpness (1/deg): the planner's last stage's."""
COST_BUDGETS = {"linear": (100, 800), "quadratic": (400, 300)}
"""Per kind of features, the training episodes (the pool's, then the next seeds': they need no
plan) a fit on the cost averages over and its L-BFGS-B iterations, about 10^5 episode-iterations
each (10-15 CPU-minutes): linear features gain nothing from more episodes (measured on the
validation episodes: 100, 1.68 deg; 400, 1.69), quadratic ones over-fit fewer (100, 1.87; 400,
1.59)."""
COST_EPISODES = max(episodes for episodes, _ in COST_BUDGETS.values())
VALIDATION_EPISODES = 20


@dataclass(frozen=True)
class Variant:
    """One way to fit a generator: the regression's features and ridge penalty on the pool's
    first ``size`` plans, the clearance guard (m, or ``None``: the predicted path as it is), and
    the margin (m) of the cost it is then refitted on (``None``: the regression alone)."""

    kind: str
    ridge: float
    size: int
    guard_m: float | None = GUARD_M
    cost_margin_m: float | None = None

    @property
    def name(self) -> str:
        guard = "unguarded" if self.guard_m is None else f"guard{100 * self.guard_m:g}cm"
        fit = "" if self.cost_margin_m is None else f"_cost{100 * self.cost_margin_m:g}cm"
        return f"{self.kind}_ridge{self.ridge:g}_{self.size}plans_{guard}{fit}"

    def fit(self, pool: PlanPool, episodes: TrainingEpisodes, about: dict[str, Any]) -> PlanGenerator:
        """The regression on the pool, then, with a cost margin, its refit on the cost over
        ``episodes``."""
        mine = pool.first(self.size)
        about = {**about, "guard_m": self.guard_m}
        generator = fit_generator(mine.q_starts, mine.q_goals, mine.loops, mine.times, self.kind, self.ridge, about)
        if self.cost_margin_m is None:
            return generator
        planner = PlannerOptions()
        cost = PathCost(
            self.cost_margin_m, COST_BETA, planner.clearance_weight, smoothness_weight=planner.smoothness_weight
        )
        n, iterations = COST_BUDGETS[self.kind]
        fit = {"cost_margin_m": self.cost_margin_m, "cost_beta": COST_BETA, "cost_iterations": iterations,
               "cost_episodes": n}  # fmt: skip
        return fit_on_cost(generator, episodes.first(n), nominal_model(DEFAULT_ROBOT), cost, iterations, fit)[0]

    @classmethod
    def of(cls, row: dict[str, Any]) -> Variant:
        return cls(row["kind"], row["ridge"], row["plans"], row["guard_m"], row["cost_margin_m"])


def regression_variants(pool_size: int) -> list[Variant]:
    """Every kind of features at every ridge penalty, on the whole pool, guarded."""
    return [Variant(kind, ridge, pool_size) for kind in FEATURES for ridge in RIDGES]


def unguarded_and_cost_variants(regressions: Sequence[dict[str, Any]]) -> list[Variant]:
    """The best regression unguarded; and the best regression of each kind of features refitted
    on the cost at each of :data:`COST_MARGINS_M`."""
    best = [Variant.of(best_row([r for r in regressions if r["kind"] == kind])) for kind in FEATURES]
    unguarded = replace(Variant.of(best_row(regressions)), guard_m=None)
    return [unguarded] + [replace(fit, cost_margin_m=margin) for fit in best for margin in COST_MARGINS_M]


_SUMMARY_COLUMNS = {
    "success": "success_rate",
    "contact": "collision_rate",
    "mean_peak_deg": "mean_peak_base_deviation_deg",
    "largest_peak_deg": "max_peak_base_deviation_deg",
}
"""The study's columns and the evaluator's summary keys they read."""


def score_generator(generator: PlanGenerator, n_episodes: int, seed: int) -> dict[str, Any]:
    """Success, contact and peak base deviation of the generator tracked on ``n_episodes``
    episodes of the PTP env seeded ``seed`` on."""
    env = gym.make(PTP_ENV)
    try:
        evaluation = evaluate(generator_policy(generator, env), env, n_episodes, seed, {"scenario": RANDOM_SCENARIO})
    finally:
        env.close()
    summary = evaluation.summary()  # the one metric set, under the study's column names
    return {
        **{column: summary[key] for column, key in _SUMMARY_COLUMNS.items()},
        "peaks_deg": [episode.peak_base_deviation_deg for episode in evaluation.episodes],
    }


def _variant_row(task: tuple[Variant, PlanPool, TrainingEpisodes, dict[str, Any], Path]) -> list[dict[str, Any]]:
    """Fit one variant, keep its generator in ``folder`` and score it (one worker's job)."""
    variant, pool, episodes, about, folder = task
    started = time.process_time()
    generator = variant.fit(pool, episodes, about)
    fit_cpu_s = time.process_time() - started
    generator.save(folder / f"{variant.name}.npz")
    scores = score_generator(generator, VALIDATION_EPISODES, VALIDATION_SEED)
    row = {"name": variant.name, "kind": variant.kind, "ridge": variant.ridge, "plans": variant.size}
    return [
        {**row, "guard_m": variant.guard_m, "cost_margin_m": variant.cost_margin_m, "fit_cpu_s": fit_cpu_s, **scores}
    ]


def best_row(rows: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """The variant of most successes, then of least mean peak, on the validation episodes."""
    return min(rows, key=lambda row: (-row["success"], row["mean_peak_deg"]))


def run_generator_study(n_episodes: int, seed: int, options: dict[str, Any], jobs: int, out: Path) -> Iterable[Path]:
    """Plan (or read) the pool; score every regression, then the best unguarded and refitted on
    the cost; keep the best as ``generator.npz``, write the table, rows and figure."""
    pool = plan_pool(n_episodes, seed, options, jobs=jobs)
    more = training_episodes(max(COST_EPISODES - n_episodes, 0), seed + n_episodes, pool.times, jobs)
    episodes = pool.episodes().joined(more)
    about = {"pool_seed": seed, "pool_episodes": n_episodes, "options": options, **_tracking(options)}
    folder = out / "variants"
    folder.mkdir(parents=True, exist_ok=True)

    def scored(candidates: list[Variant]) -> list[dict[str, Any]]:
        tasks = [(v, pool, episodes, about, folder) for v in candidates]
        return parallel_rows(_variant_row, tasks, jobs, "generators")

    rows = scored(regression_variants(n_episodes))
    rows += scored(unguarded_and_cost_variants(rows))
    best = best_row(rows)
    shutil.copyfile(folder / f"{best['name']}.npz", out / "generator.npz")
    table = markdown_table(rows, best)
    print(table)
    summary = {"pool": about, "best": {k: v for k, v in best.items() if k != "peaks_deg"}, "rows": rows}
    flat = [{k: v for k, v in row.items() if k != "peaks_deg"} for row in rows]
    return [out / "generator.npz", *write_study(flat, summary, table, out, "generators"), _figure(rows, out)]


def _tracking(options: dict[str, Any]) -> dict[str, Any]:
    """The expert's tracking options the generator's tracker takes over."""
    return {key: options[key] for key in ("settle_gain",) if key in options}


def markdown_table(rows: Sequence[dict[str, Any]], best: dict[str, Any]) -> str:
    lines = [
        f"Generators scored on {VALIDATION_EPISODES} validation episodes (seeds {VALIDATION_SEED:,} on); "
        "the best (marked) is kept. Fit: the regression on the pool's plans, or it refitted on the "
        "planner's cost at a margin; CPU: the fit's, one core.",
        "",
        "| features | ridge | plans | guard (cm) | fit | success | contact | mean peak (deg) | largest peak (deg) "
        "| fit CPU (s) |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for row in rows:
        mark = " **best**" if row is best else ""
        guard = "none" if row["guard_m"] is None else f"{100 * row['guard_m']:g}"
        fit = "regression" if row["cost_margin_m"] is None else f"cost, {100 * row['cost_margin_m']:g} cm"
        lines.append(
            f"| {row['kind']}{mark} | {row['ridge']:g} | {row['plans']} | {guard} | {fit} | {row['success']:.0%} "
            f"| {row['contact']:.0%} | {row['mean_peak_deg']:.2f} | {row['largest_peak_deg']:.2f} "
            f"| {row['fit_cpu_s']:.0f} |"
        )
    return "\n".join(lines)


def _figure(rows: Sequence[dict[str, Any]], out: Path) -> Path:
    """The regressions by ridge penalty; the best regression, unguarded, guarded and refitted on
    the cost; and the validation episodes' peaks of the best regression and of the best."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from rn_gym.evaluation.figures import save_figures

    fig, (by_ridge, by_fit, by_episode) = plt.subplots(1, 3, figsize=(15, 4))
    regressions = [r for r in rows if r["cost_margin_m"] is None and r["guard_m"] is not None]
    for kind in FEATURES:
        mine = [r for r in regressions if r["kind"] == kind]
        by_ridge.plot([r["ridge"] for r in mine], [r["mean_peak_deg"] for r in mine], "o-", label=kind)
    by_ridge.set(xscale="log", xlabel="ridge penalty", ylabel="mean peak base deviation (deg)",
                 title="the regression, guarded")  # fmt: skip
    by_ridge.legend()
    regression = best_row(regressions)
    stage = [regression, *(r for r in rows if r["guard_m"] is None or r["cost_margin_m"] is not None)]
    labels = [_label(r) for r in stage]
    by_fit.bar(labels, [r["mean_peak_deg"] for r in stage], color="C0")
    for k, row in enumerate(stage):
        by_fit.annotate(f"{row['success']:.0%}", (k, row["mean_peak_deg"]), ha="center", va="bottom")
    by_fit.set(ylabel="mean peak base deviation (deg)", title="the best regressions refitted (success above each bar)")
    by_fit.tick_params(axis="x", labelsize=7, labelrotation=20)
    best = best_row(rows)
    for row, style in ((regression, "o"), (best, "s")):
        by_episode.plot(row["peaks_deg"], style, label=_label(row))
    by_episode.set(xlabel=f"validation episode (seed - {VALIDATION_SEED:,})", ylabel="peak base deviation (deg)",
                   title="every validation episode")  # fmt: skip
    by_episode.legend(fontsize=8)
    return save_figures({fig: out / "generators.png"}, dpi=110)[0]


def _label(row: dict[str, Any]) -> str:
    if row["cost_margin_m"] is not None:
        return f"{row['kind']}, cost {100 * row['cost_margin_m']:g} cm"
    return f"{row['kind']}, regression" + ("" if row["guard_m"] is not None else " unguarded")
