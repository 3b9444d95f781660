"""How much a plan varies between episodes, cold and warm-started, on the imitation's training pool.

For each pool episode (reset seeds from 3,000,000; margin 5 cm, 25 s, as the imitation's expert
plans them) it takes the plan as shipped (cold: three-phase start, four stages) and the
warm-started one (the paper case's loops on the episode's own three-phase path, stages 10 and 30
per deg), both from the plan cache (planned when missing), and reports:
- each plan's loops, its knots minus the episode's three-phase path (101 x 7, rad);
- how well the 8 varied angles (joints 1-4 of start and goal) predict the loops: 5-fold ridge
  regression, held-out RMS, beside the RMS of predicting the training folds' mean;
- the median cosine similarity of two episodes' loops, the plans' predicted peaks, clearance.

    python docs/results/optimized_ptp/agent/warm_start/plan_variation.py 60 OUT.json
writes OUT.json and OUT.png.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import gymnasium as gym
import matplotlib
import numpy as np

import rn_gym  # noqa: F401  (registers the envs)
from rn_gym.baselines import OptimizedPTP
from rn_gym.control.planning.ptp_planner import three_phase_knots
from rn_gym.evaluation.episodes import TRAINING_POOL_SEED

matplotlib.use("Agg")
import matplotlib.pyplot as plt

DURATION = 25.0
EXPERTS = {
    "cold": {"margin": 0.05},
    "warm": {"margin": 0.05, "warm_start": True, "betas": (10.0, 30.0)},
}


def pool_plans(episodes: int) -> list[dict]:
    env = gym.make("rn_gym/PTP-v1")
    model = env.unwrapped.model
    experts = {kind: OptimizedPTP(model, DURATION, **options) for kind, options in EXPERTS.items()}
    rows = []
    for index in range(episodes):
        env.reset(seed=TRAINING_POOL_SEED + index)
        q_start, q_goal = env.unwrapped._state.q.copy(), env.unwrapped.task.q_goal
        row: dict = {"x": np.concatenate([q_start[:4], q_goal[:4]])}
        for kind, expert in experts.items():
            plan, _ = expert.planned(q_start, q_goal)
            times = np.linspace(0.0, DURATION - expert.planner.options.settle_s, len(plan.knots))
            row[kind] = plan.knots - three_phase_knots(model, q_start, q_goal, times)
            row[f"{kind}_peak"], row[f"{kind}_clearance"] = plan.peak_deg, plan.clearance_m
        rows.append(row)
        print(index, {kind: round(row[f"{kind}_peak"], 3) for kind in EXPERTS}, flush=True)
    return rows


def heldout_rms(features: np.ndarray, targets: np.ndarray, folds: int = 5, ridge: float = 1e-2) -> tuple[float, float]:
    """Held-out RMS of a ridge regression, and of the training folds' mean, over ``folds`` folds."""
    design = np.hstack([np.ones((len(features), 1)), (features - features.mean(0)) / features.std(0)])
    fold = np.arange(len(targets)) % folds
    linear, mean = [], []
    for k in range(folds):
        test, train = fold == k, fold != k
        a = design[train]
        weights = np.linalg.solve(a.T @ a + ridge * np.eye(a.shape[1]), a.T @ targets[train])
        linear.append(((design[test] @ weights - targets[test]) ** 2).mean())
        mean.append(((targets[test] - targets[train].mean(0)) ** 2).mean())
    return float(np.sqrt(np.mean(linear))), float(np.sqrt(np.mean(mean)))


def similarities(loops: np.ndarray) -> np.ndarray:
    unit = loops / np.linalg.norm(loops, axis=1, keepdims=True)
    return (unit @ unit.T)[np.triu_indices(len(loops), 1)]


def summary(rows: list[dict]) -> dict:
    features = np.array([row["x"] for row in rows])
    out: dict = {"episodes": len(rows), "duration_s": DURATION, "experts": EXPERTS}
    for kind in EXPERTS:
        loops = np.array([row[kind].ravel() for row in rows])
        linear, mean = heldout_rms(features, loops)
        peaks = np.array([row[f"{kind}_peak"] for row in rows])
        out[kind] = {
            "loops_rms_rad": float(np.sqrt((loops**2).mean())),
            "heldout_linear_rms_rad": linear,
            "heldout_mean_rms_rad": mean,
            "loops_cosine_median": float(np.median(similarities(loops))),
            "peak_mean_deg": float(peaks.mean()),
            "peak_max_deg": float(peaks.max()),
            "clearance_min_cm": 100.0 * min(row[f"{kind}_clearance"] for row in rows),
        }
    return out


def figure(rows: list[dict], out: dict, path: Path) -> None:
    fig, (left, right) = plt.subplots(1, 2, figsize=(10, 4))
    cold, warm = ([row[f"{kind}_peak"] for row in rows] for kind in EXPERTS)
    left.scatter(cold, warm, s=14)
    top = 1.05 * max(cold + warm)
    left.plot([0, top], [0, top], "k--", lw=0.8)
    left.set(xlabel="cold plan: predicted peak base deviation (deg)", ylabel="warm-started plan (deg)")
    left.set_title(f"{len(rows)} training-pool episodes, margin 5 cm, {DURATION:g} s", fontsize=9)
    for kind in EXPERTS:
        loops = np.array([row[kind].ravel() for row in rows])
        stats = out[kind]
        label = f"{kind}: held-out {stats['heldout_linear_rms_rad']:.3f} rad (mean {stats['heldout_mean_rms_rad']:.3f})"
        right.hist(similarities(loops), bins=30, alpha=0.6, label=label)
    right.set(xlabel="cosine similarity of two episodes' loops", ylabel="pairs of episodes")
    right.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main() -> None:
    episodes, target = int(sys.argv[1]), Path(sys.argv[2])
    rows = pool_plans(episodes)
    out = summary(rows)
    target.write_text(json.dumps(out, indent=1) + "\n")
    figure(rows, out, target.with_suffix(".png"))
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
