"""A pool of optimised plans to fit a generator on: the planner's plans of a run of seeded
episodes (made, or read from the plan cache), each with its start and goal as the expert decodes
them from the episode's first observation and its loops."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from rn_gym.agents.plan_generator.amortized import TrainingEpisodes
from rn_gym.agents.plan_generator.generator import plan_loops
from rn_gym.evaluation.ptp_study import PLANNER, parallel_rows, planned_episode


@dataclass(frozen=True)
class PlanPool:
    """Plans of the episodes ``seeds``: starts and goals (rad, episodes x joints), loops (rad,
    episodes x knots x joints, :func:`~rn_gym.agents.plan_generator.generator.plan_loops`) at the
    optimiser's equal knot times ``times`` (s), the three-phase paths they loop around (rad,
    like ``loops``), and predicted peaks (deg)."""

    seeds: np.ndarray
    q_starts: np.ndarray
    q_goals: np.ndarray
    loops: np.ndarray
    times: np.ndarray
    three_phase: np.ndarray
    peaks_deg: np.ndarray

    def first(self, n: int) -> PlanPool:
        """The first ``n`` plans."""
        return PlanPool(
            self.seeds[:n], self.q_starts[:n], self.q_goals[:n], self.loops[:n], self.times, self.three_phase[:n],
            self.peaks_deg[:n],
        )  # fmt: skip

    def episodes(self) -> TrainingEpisodes:
        """The pool's episodes, to fit a generator on their cost."""
        return TrainingEpisodes(self.seeds, self.q_starts, self.q_goals, self.three_phase)


def plan_pool(
    n_episodes: int, seed: int, options: dict[str, Any], env_kwargs: dict[str, Any] | None = None, jobs: int = 1
) -> PlanPool:
    """The planner's plans (with ``options``, as an expert is given them) of the episodes seeded
    ``seed`` on, ``jobs`` processes at a time; episodes not in the plan cache are planned."""
    tasks = [(s, dict(env_kwargs or {}), dict(options)) for s in range(seed, seed + n_episodes)]
    rows = parallel_rows(_pool_row, tasks, jobs, "pool")
    starts, goals, loops, paths, peaks = (
        np.array([row[name] for row in rows]) for name in ("q_start", "q_goal", "loops", "three_phase", "peak_deg")
    )
    return PlanPool(np.arange(seed, seed + n_episodes), starts, goals, loops, rows[0]["times"], paths, peaks)


def _pool_row(task: tuple[int, dict[str, Any], dict[str, Any]]) -> list[dict[str, Any]]:
    """The plan of episode ``seed`` (as the expert makes it acting on the env) and its loops."""
    seed, env_kwargs, options = task
    controller = planned_episode(PLANNER, seed, env_kwargs, options).controllers[0]
    path = controller.phases[0]  # type: ignore[attr-defined]
    planned, _ = controller.planned(path.q[0], path.q[-1])  # type: ignore[attr-defined]
    times = np.linspace(0.0, planned.times[-1], len(planned.times))
    loops = plan_loops(controller.model, path.q[0], path.q[-1], planned.knots, times)
    row = {"q_start": path.q[0], "q_goal": path.q[-1], "loops": loops, "times": times}
    return [{**row, "three_phase": planned.knots - loops, "peak_deg": planned.peak_deg}]
