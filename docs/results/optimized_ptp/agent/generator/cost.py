"""What a PTP episode costs each way, on one core: the planner's plan against the generator's
path at reset, and each step's action after it. Run from the repository root (the test
episodes' plans are read from their committed cache, so the planner's figure is the CPU each plan
took when it was made, from the test episodes' rows):

    RN_GYM_PLAN_CACHE=docs/results/optimized_ptp/episodes/plans \
        python docs/results/optimized_ptp/agent/generator/cost.py
"""

from __future__ import annotations

import csv
import time
from pathlib import Path

import gymnasium as gym
import numpy as np

from rn_gym.agents.scoring.resolver import resolve_policy
from rn_gym.envs.choices import RANDOM_SCENARIO
from rn_gym.evaluation.episodes import EVALUATION_SEED

RESULTS = Path(__file__).resolve().parents[2]
EPISODES = 5


def per_step_ms(spec: str) -> tuple[float, float]:
    """The first step's CPU (the plan, or the generated path) and the mean of the others (ms)."""
    env = gym.make("rn_gym/PTP-v1")
    first, rest = [], []
    try:
        policy = resolve_policy(spec, "rn_gym/PTP-v1").build(env)
        for seed in range(EVALUATION_SEED, EVALUATION_SEED + EPISODES):
            observation, _ = env.reset(seed=seed, options={"scenario": RANDOM_SCENARIO})
            done, step = False, 0
            while not done:
                started = time.process_time()
                action, _ = policy.predict(observation, deterministic=True)
                (first if step == 0 else rest).append(1e3 * (time.process_time() - started))
                observation, _, terminated, truncated, _ = env.step(action)
                done, step = terminated or truncated, step + 1
    finally:
        env.close()
    return float(np.median(first)), float(np.mean(rest))


def main() -> None:
    with (RESULTS / "episodes" / "test_episodes.csv").open() as file:
        rows = list(csv.DictReader(file))
    print(
        "| policy | per episode, at reset (s, median of the 50 test episodes) "
        f"| per step after it (ms, {EPISODES} episodes) |"
    )
    print("|---|---|---|")
    for spec, name in (("controller:optimized_ptp", "optimized_ptp"), ("pretrained:ptp", "generator:")):
        plan_s = np.median([float(r["plan_cpu_s"]) for r in rows if r["controller"].startswith(name)])
        _, step_ms = per_step_ms(spec)
        print(f"| `{spec}` | {plan_s:.2f} | {step_ms:.3f} |")


if __name__ == "__main__":
    main()
