"""How well start and goal predict a warm-started plan's joint rates at each time, paced evenly
(the plan's own timing) or uniformly (its knots at equal times): what a policy that sees the time
left must learn. For the imitation's training pool (reset seeds from 3,000,000) whose warm plans
are in the plan cache, the rates every 0.05 s over the 23.5 s plan, over the speed limits, are
predicted by a 5-fold ridge regression on the 8 varied angles (joints 1-4 of start and goal);
prints the held-out RMS, beside that of predicting the training folds' mean, and the RMS rate.

    python docs/results/optimized_ptp/agent/warm_start/pace_variation.py 60

It plans nothing: plan the pool first (``rn-gym ptp-study plans --seed 3000000 --episodes 60
--options '{duration: 25.0, margin: 0.05, warm_start: true, betas: [10.0, 30.0]}'``), or run the
imitation with that expert. ``pace_variation.txt`` read the 55 of 60 plans an imitation run had made.
"""

from __future__ import annotations

import sys

import gymnasium as gym
import numpy as np
from plan_variation import heldout_rms  # this folder's: the same regression

import rn_gym  # noqa: F401  (registers the envs)
from rn_gym.baselines import OptimizedPTP
from rn_gym.control.planning.plan_cache import cache_folder, plan_key
from rn_gym.evaluation.episodes import TRAINING_POOL_SEED

DURATION = 25.0
EXPERT = {"margin": 0.05, "warm_start": True, "betas": (10.0, 30.0)}


def rates(knots: np.ndarray, times: np.ndarray, at: np.ndarray) -> np.ndarray:
    segment = np.clip(np.searchsorted(times, at, side="right") - 1, 0, len(times) - 2)
    return (np.diff(knots, axis=0) / np.diff(times)[:, None])[segment]


def main() -> None:
    env = gym.make("rn_gym/PTP-v1")
    model = env.unwrapped.model
    expert = OptimizedPTP(model, DURATION, **EXPERT)
    limit = np.array(model.params.joint_velocity_limit)
    features, paced = [], {"even": [], "uniform": []}
    for index in range(int(sys.argv[1])):
        env.reset(seed=TRAINING_POOL_SEED + index)
        q_start, q_goal = env.unwrapped._state.q.copy(), env.unwrapped.task.q_goal
        key = plan_key(q_start, q_goal, DURATION, model.params.to_dict(), expert.planner.options.to_dict())
        if not (cache_folder() / f"{key}.npz").exists():
            continue  # not planned by the imitation run: skipped, not planned here
        plan, _ = expert.planned(q_start, q_goal)
        at = np.arange(0.0, DURATION - expert.planner.options.settle_s - 1e-9, 0.05)
        paced["even"].append(rates(plan.knots, plan.times, at) / limit)
        paced["uniform"].append(rates(plan.knots, np.linspace(0.0, plan.times[-1], len(plan.times)), at) / limit)
        features.append(np.concatenate([q_start[:4], q_goal[:4]]))
    print(f"{len(features)} cached warm plans of the pool")
    for pace, samples in paced.items():
        targets = np.array(samples).reshape(len(samples), -1)
        linear, mean = heldout_rms(np.array(features), targets)
        print(
            f"{pace:8s} pace: held-out RMS rate error {linear:.3f} of the speed limit (mean predictor {mean:.3f}), "
            f"RMS rate {float(np.sqrt((targets**2).mean())):.3f}"
        )


if __name__ == "__main__":
    main()
