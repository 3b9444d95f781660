"""Optimised point-to-point motion: beyond the paper's three-phase scheme.

:class:`OptimizedPTP` plans at reset, on the analytic model and the robot's own collision
geometry, the joint path from start to goal whose peak base rotation is least
(:mod:`rn_gym.control.planning.ptp_planner`), then tracks it as every path tracker does. Plans are cached
on disk (:mod:`rn_gym.control.planning.plan_cache`), so the same episode is planned once.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from rn_gym.baselines.ptp import PathTracker
from rn_gym.control.planning.joint_paths import JointPath
from rn_gym.control.planning.plan_cache import cached_plan, plan_key
from rn_gym.control.planning.ptp_planner import PlannedPath, PlannerOptions, PTPPlanner
from rn_gym.control.scenarios import paper_scenarios
from rn_gym.physics.model import SpaceRobotModel

TRACKING_GAIN = 10.0
"""Joint feedback gain (1/s) along the plan: tighter than the paper's trackers, since the base
rotation a plan leaves is that of its exact path (measured on the paper's case through the PTP
env: 2.12 deg at 2/s, 2.08 at 10/s for a plan predicting 1.94, before smoothing)."""


PACES = ("even", "uniform")
"""How a plan's knots are timed along the task (see :class:`OptimizedPTP`'s ``pace``)."""


class OptimizedPTP(PathTracker):
    """PTP along a planned path of least peak base rotation, tracked with joint feedback.

    Args:
        duration: the task's duration (s); the plan ends ``settle_s`` before it.
        gain, settle_gain: as every path tracker's.
        cache: keep plans on disk (the folder of :func:`rn_gym.control.planning.plan_cache.cache_folder`).
        pace: ``"even"``, the plan's own timing (the whole path at one fraction of the speed
            limits), or ``"uniform"``, its knots at the optimiser's equal segment times (within
            the speed limits too; the same path, so the same base rotation, its loops at the same
            times in every episode). Not a planner option: the same cached plan serves both.
        **planner: :class:`rn_gym.control.planning.ptp_planner.PlannerOptions` fields.

    After :meth:`reset`, ``plan_info`` holds the plan's predicted peak (deg), its clearance (m),
    the CPU time it took (s, when it was made) and whether it came from the cache.
    """

    name = "optimized_ptp"
    task = "ptp"

    def __init__(
        self,
        model: SpaceRobotModel,
        duration: float = 30.0,
        gain: float = TRACKING_GAIN,
        settle_gain: float | None = None,
        cache: bool = True,
        pace: str = "even",
        **planner: Any,
    ) -> None:
        super().__init__(model, duration, gain, settle_gain)
        if pace not in PACES:
            raise ValueError(f"pace must be one of {', '.join(PACES)}, got {pace!r}")
        self.pace = pace
        options = PlannerOptions(**planner)
        self.cache = cache
        self.planner = PTPPlanner(model, options, self.reference_plan if options.warm_start else None)
        self.plan_info: dict[str, Any] = {}

    def plan(self, q_start: np.ndarray, q_goal: np.ndarray) -> list[JointPath]:
        planned, hit = self.planned(q_start, q_goal)
        self.plan_info = {
            "predicted_peak_deg": planned.peak_deg,
            "planned_clearance_m": planned.clearance_m,
            "plan_cpu_s": planned.cpu_s,
            "cached": hit,
        }
        if self.pace == "uniform":
            planned = dataclasses.replace(planned, times=np.linspace(0.0, planned.times[-1], len(planned.times)))
        return [planned.joint_path()]

    def planned(self, q_start: np.ndarray, q_goal: np.ndarray) -> tuple[PlannedPath, bool]:
        """The plan from ``q_start`` to ``q_goal`` and whether it came from the cache (a cached
        plan was checked when it was made: its key holds the start, goal and duration)."""
        return self._planned(self.planner, q_start, q_goal, self.duration)

    def reference_plan(self, duration: float) -> PlannedPath:
        """A warm start's reference: the paper's case planned cold with the same options."""
        scenario = paper_scenarios().ptp
        cold = PTPPlanner(self.model, self.planner.options.cold())
        return self._planned(cold, scenario.q_start, scenario.q_goal, duration)[0]

    def _planned(
        self, planner: PTPPlanner, q_start: np.ndarray, q_goal: np.ndarray, duration: float
    ) -> tuple[PlannedPath, bool]:
        def make() -> PlannedPath:
            return planner.plan(q_start, q_goal, duration)

        if not self.cache:
            return make(), False
        key = plan_key(q_start, q_goal, duration, self.model.params.to_dict(), planner.options.to_dict())
        return cached_plan(key, make)
