"""``rn-gym ptp-study generator``: generators fitted on a pool of plans, each variant (features,
ridge penalty, pool size) scored on the validation episodes by the one evaluator; the best is
kept and scored on the test episodes beside the planner and the paper's three-phase PTP."""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from rn_gym.agents.plan_generator.generator import FEATURES, PlanGenerator, fit_generator
from rn_gym.agents.plan_generator.pool import PTP_ENV_ID, PlanPool, plan_pool
from rn_gym.agents.plan_generator.tracker import generator_policy
from rn_gym.envs.choices import RANDOM_SCENARIO
from rn_gym.evaluation.episodes import VALIDATION_SEED, evaluate
from rn_gym.evaluation.ptp_study import parallel_rows, write_study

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
VALIDATION_EPISODES = 20


GUARDS_M = (0.01, 0.02, 0.03, 0.04)
"""Clearances (m) a guarded generator's path is held to (its loops shrunk until it keeps them)."""


@dataclass(frozen=True)
class Variant:
    """One way to fit a generator: features, ridge penalty, the pool's first ``size`` plans, and
    the clearance guard (m, or ``None``: the predicted path as it is)."""

    kind: str
    ridge: float
    size: int
    guard_m: float | None = None

    def fit(self, pool: PlanPool, about: dict[str, Any]) -> PlanGenerator:
        n = self.size
        about = {**about, "guard_m": self.guard_m}
        return fit_generator(
            pool.q_starts[:n], pool.q_goals[:n], pool.loops[:n], pool.times, self.kind, self.ridge, about
        )

    @classmethod
    def of(cls, row: dict[str, Any]) -> Variant:
        return cls(row["kind"], row["ridge"], row["plans"], row["guard_m"])


def fit_variants(pool_size: int) -> list[Variant]:
    """Every kind of features at every ridge penalty, on the whole pool, unguarded."""
    return [Variant(kind, ridge, pool_size) for kind in FEATURES for ridge in RIDGES]


def guard_variants(best: Variant) -> list[Variant]:
    """The best fit with each clearance guard of :data:`GUARDS_M`."""
    return [Variant(best.kind, best.ridge, best.size, guard) for guard in GUARDS_M]


def size_variants(best: Variant) -> list[Variant]:
    """The best variant fitted on halves of the pool down to 25 plans: how many plans it takes."""
    sizes = [best.size // 2**k for k in range(1, 5) if best.size // 2**k >= 25]
    return [Variant(best.kind, best.ridge, size, best.guard_m) for size in sizes]


def score_generator(generator: PlanGenerator, n_episodes: int, seed: int) -> dict[str, Any]:
    """Success, contact and peak base deviation of the generator tracked on ``n_episodes``
    episodes of the PTP env seeded ``seed`` on."""
    env = gym.make(PTP_ENV_ID)
    try:
        evaluation = evaluate(generator_policy(generator, env), env, n_episodes, seed, {"scenario": RANDOM_SCENARIO})
    finally:
        env.close()
    peaks = [episode.peak_base_deviation_deg for episode in evaluation.episodes]
    return {
        "success": float(np.mean([episode.success for episode in evaluation.episodes])),
        "contact": float(np.mean([episode.collision for episode in evaluation.episodes])),
        "mean_peak_deg": float(np.mean(peaks)),
        "largest_peak_deg": float(np.max(peaks)),
        "peaks_deg": peaks,
    }


def _variant_row(task: tuple[Variant, PlanPool, dict[str, Any]]) -> list[dict[str, Any]]:
    variant, pool, about = task
    scores = score_generator(variant.fit(pool, about), VALIDATION_EPISODES, VALIDATION_SEED)
    row = {"kind": variant.kind, "ridge": variant.ridge, "plans": variant.size, "guard_m": variant.guard_m}
    return [{**row, **scores}]


def best_row(rows: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """The variant of most successes, then of least mean peak, on the validation episodes."""
    return min(rows, key=lambda row: (-row["success"], row["mean_peak_deg"]))


def run_generator_study(n_episodes: int, seed: int, options: dict[str, Any], jobs: int, out: Path) -> Iterable[Path]:
    """Plan (or read) the pool; score every fit, then the best with each clearance guard, then the
    best on smaller pools; keep the best as ``generator.npz``, write the table, rows and figure."""
    pool = plan_pool(n_episodes, seed, options, jobs=jobs)
    about = {"pool_seed": seed, "pool_episodes": n_episodes, "options": options, **_tracking(options)}

    def scored(candidates: list[Variant]) -> list[dict[str, Any]]:
        return parallel_rows(_variant_row, [(v, pool, about) for v in candidates], jobs, "generators")

    rows = scored(fit_variants(n_episodes))
    rows += scored(guard_variants(Variant.of(best_row(rows))))
    rows += scored(size_variants(Variant.of(best_row(rows))))
    best = best_row(rows)
    generator = Variant.of(best).fit(pool, about)
    generator.save(out / "generator.npz")
    table = markdown_table(rows, best)
    print(table)
    summary = {"pool": about, "best": {k: v for k, v in best.items() if k != "peaks_deg"}}
    flat = [{k: v for k, v in row.items() if k != "peaks_deg"} for row in rows]
    return [out / "generator.npz", *write_study(flat, summary, table, out, "generators"), _figure(rows, out)]


def _tracking(options: dict[str, Any]) -> dict[str, Any]:
    """The expert's tracking options the generator's tracker takes over."""
    return {key: options[key] for key in ("settle_gain",) if key in options}


def markdown_table(rows: Sequence[dict[str, Any]], best: dict[str, Any]) -> str:
    lines = [
        f"Generators scored on {VALIDATION_EPISODES} validation episodes (seeds {VALIDATION_SEED:,} on); "
        "the best (marked) is kept.",
        "",
        "| features | ridge | plans | guard (cm) | success | contact | mean peak (deg) | largest peak (deg) |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for row in rows:
        mark = " **best**" if row is best else ""
        guard = "none" if row["guard_m"] is None else f"{100 * row['guard_m']:g}"
        lines.append(
            f"| {row['kind']}{mark} | {row['ridge']:g} | {row['plans']} | {guard} | {row['success']:.0%} "
            f"| {row['contact']:.0%} "
            f"| {row['mean_peak_deg']:.2f} | {row['largest_peak_deg']:.2f} |"
        )
    return "\n".join(lines)


def _figure(rows: Sequence[dict[str, Any]], out: Path) -> Path:
    """Mean peak and success of each stage's variants: the fits by ridge penalty, the best fit by
    clearance guard, the best variant by pool size."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from rn_gym.evaluation.figures import save_figures

    fig, (by_ridge, by_guard, by_size) = plt.subplots(1, 3, figsize=(14, 3.8))
    largest = max(row["plans"] for row in rows)
    for kind in FEATURES:
        mine = [r for r in rows if r["kind"] == kind and r["plans"] == largest and r["guard_m"] is None]
        by_ridge.plot([r["ridge"] for r in mine], [r["mean_peak_deg"] for r in mine], "o-", label=kind)
    by_ridge.set(xscale="log", xlabel="ridge penalty", ylabel="mean peak base deviation (deg)",
                 title=f"unguarded, {largest} plans")  # fmt: skip
    by_ridge.legend()
    best = best_row(rows)
    same = [r for r in rows if (r["kind"], r["ridge"]) == (best["kind"], best["ridge"])]
    guarded = sorted((r for r in same if r["plans"] == largest), key=lambda r: r["guard_m"] or 0.0)
    _peak_and_success(by_guard, [100 * (r["guard_m"] or 0.0) for r in guarded], guarded)
    by_guard.set(xlabel="clearance guard (cm; 0: none)", title=f"{best['kind']}, ridge {best['ridge']:g}")
    sized = sorted((r for r in same if r["guard_m"] == best["guard_m"]), key=lambda r: r["plans"])
    _peak_and_success(by_size, [r["plans"] for r in sized], sized)
    by_size.set(xscale="log", xlabel="plans in the pool", title="the best: how many plans it takes")
    fig.suptitle(f"plan generators on {VALIDATION_EPISODES} validation episodes (seeds {VALIDATION_SEED:,} on)")
    return save_figures({fig: out / "generators.png"}, dpi=110)[0]


def _peak_and_success(axis: Any, x: list[float], rows: Sequence[dict[str, Any]]) -> None:
    axis.plot(x, [r["mean_peak_deg"] for r in rows], "o-", label="mean peak (deg)")
    axis.set(ylabel="mean peak base deviation (deg)")
    twin = axis.twinx()
    twin.plot(x, [100 * r["success"] for r in rows], "s--", color="C2", label="success (%)")
    twin.set(ylabel="success (%)", ylim=(0, 105))
