"""The optimised point-to-point plan: a joint path from start to goal with the least peak base
rotation, keeping a clearance margin, within the speed limits and the task's duration.

The plan is :func:`rn_gym.control.planning.path_optimization.optimize_path` from one or more seeds, the
best kept: the paper's three-phase path (fold, transfer, unfold) resampled at the knots, and
that path with small cyclic motions added (loops in pairs of arm joints a quarter period apart,
the non-holonomic counter-rotation that zero momentum allows: a closed loop in joint space turns
the base by an amount set by the loop's area). A warm start (``warm_start``) begins instead from
the episode's three-phase path plus a reference plan's loops (its knots minus its own three-phase
path): every episode then refines the same loops, so that plans vary smoothly with start and goal
(what a policy that learns them needs). Everything runs on the analytic model and the
robot's own collision geometry (:class:`rn_gym.physics.collision_model.CollisionModel`), never
on the simulator.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np
from threadpoolctl import threadpool_limits

from rn_gym.control.planning.joint_paths import FOLD_Q4, PLAN_STEP_S, JointPath, phase_at, three_phase_path
from rn_gym.control.planning.path_optimization import PathCost, PathProblem, optimize_path, segment_clearances
from rn_gym.control.planning.path_reaction import BaseRateMap, path_rotation
from rn_gym.physics.collision_model import CollisionModel
from rn_gym.physics.model import SpaceRobotModel
from rn_gym.validation import check_integer, check_nonnegative, check_positive

PLANNER_VERSION = 2
"""Bumped whenever a change to the planner changes its plans: cached plans of other versions are
not read."""

REPAIRS = 2  # at most this many reruns of the last stage to mend a close pass between knots
REPAIR_SHARE = 0.8  # a segment is mended when its dense clearance is below this share of the margin


@dataclass(frozen=True)
class PlannerOptions:
    """How a plan is made.

    Args:
        segments: segments of constant joint rates over the plan.
        settle_s: the time left at the end of the task after the plan (s), for the tracker to
            settle on the goal.
        margin: clearance kept from every watched pair of the collision geometry (m).
        clearance_weight: the cost of missing clearance (deg per m^2).
        smoothness_weight: the cost of a change of joint rates between segments (deg per rad^2),
            which keeps the path free of corners a tracker would cut.
        betas: the soft maximum's sharpness at each stage (1/deg), one optimisation each.
        iterations: L-BFGS-B iterations per stage.
        loop_amplitude: the cyclic motions' amplitude (rad) added to the three-phase path in
            each start; 0 starts once, from the three-phase path alone.
        loop_draws: one start per entry, its loops' frequencies, phases and senses drawn by a
            generator seeded with it; the best plan is kept.
        loop_pairs: the joint pairs (0-based) that loop.
        warm_start: start from the episode's three-phase path plus the reference plan's loops (the
            planner's ``reference``: in :class:`rn_gym.baselines.OptimizedPTP`, the paper's case
            planned cold with the same options), instead of the seeds above.
    """

    segments: int = 100
    settle_s: float = 1.5
    margin: float = 0.025
    clearance_weight: float = 1e3
    smoothness_weight: float = 3.0
    betas: tuple[float, ...] = (1.0, 3.0, 10.0, 30.0)
    iterations: int = 300
    loop_amplitude: float = 0.0
    loop_draws: tuple[int, ...] = (0,)
    loop_pairs: tuple[tuple[int, int], ...] = field(default=((0, 1), (0, 3), (1, 3), (1, 2), (2, 3)))
    warm_start: bool = False

    def __post_init__(self) -> None:
        check_integer(self.segments, "segments", low=2)
        check_integer(self.iterations, "iterations")
        for name in ("settle_s", "margin", "clearance_weight", "smoothness_weight", "loop_amplitude"):
            check_nonnegative(getattr(self, name), name)
        if not self.betas:
            raise ValueError("betas must name at least one stage's sharpness")
        for beta in self.betas:
            check_positive(beta, "each of betas")

    def to_dict(self) -> dict[str, Any]:
        """The options as plain data (a plan's cache key holds them; ``warm_start`` only when
        set, so that the keys of plans made before it stay)."""
        values = asdict(self)
        if not self.warm_start:
            del values["warm_start"]
        return values

    def cold(self) -> PlannerOptions:
        """These options without the warm start and with the default stages: how a warm start's
        reference plan is made."""
        return dataclasses.replace(self, warm_start=False, betas=PlannerOptions.betas)


@dataclass(frozen=True)
class PlannedPath:
    """A plan: knot times (s) and joint angles (rad) of the piecewise-linear path, its predicted
    peak base deviation (deg, analytic model), its smallest clearance (m, coal, checked at
    every :data:`rn_gym.control.planning.path_optimization.DENSE_SHARES` point of every segment) and the
    CPU time it took (s)."""

    times: np.ndarray
    knots: np.ndarray
    peak_deg: float
    clearance_m: float
    cpu_s: float = 0.0

    def joint_path(self, step: float = PLAN_STEP_S) -> JointPath:
        """The plan sampled every ``step`` s (:func:`knot_path`)."""
        return knot_path(self.times, self.knots, step)


def knot_path(times: np.ndarray, knots: np.ndarray, step: float = PLAN_STEP_S) -> JointPath:
    """The piecewise-linear path through ``knots`` at ``times`` (s) sampled every ``step`` s:
    angles linear between knots, rates constant over each segment (a sample at a knot takes the
    rate of the segment that starts there), at rest at the end."""
    t = np.linspace(0.0, times[-1], round(times[-1] / step) + 1)
    segment = np.clip(np.searchsorted(times, t, side="right") - 1, 0, len(times) - 2)
    rates = np.diff(knots, axis=0) / np.diff(times)[:, None]
    q = np.column_stack([np.interp(t, times, column) for column in knots.T])
    qdot = rates[segment]
    qdot[-1] = 0.0
    return JointPath(t, q, qdot)


Reference = Callable[[float], PlannedPath]
"""A warm start's reference plan for a task duration (s)."""


class PTPPlanner:
    """Plans optimised point-to-point paths on ``model`` (see the module's docstring); a warm
    start takes its loops from ``reference`` (required with ``options.warm_start``)."""

    def __init__(
        self, model: SpaceRobotModel, options: PlannerOptions | None = None, reference: Reference | None = None
    ) -> None:
        self.model = model
        self.options = options or PlannerOptions()
        if self.options.warm_start and reference is None:
            raise ValueError("a warm start needs a reference plan")
        self.reference = reference
        self._reference_loops: dict[float, np.ndarray] = {}  # per task duration
        self.rate_map = BaseRateMap(model)
        self.collision = CollisionModel(model)
        self.velocity_limit = np.array(model.params.joint_velocity_limit, dtype=float)
        self.position_limit = float(model.params.joint_position_limit)

    def check(self, q_start: np.ndarray, q_goal: np.ndarray, duration: float) -> None:
        """``ValueError`` naming the problem when no plan can exist: a goal outside the joint
        limits or in collision, or a duration too short for the speed limits."""
        plan_s = duration - self.options.settle_s
        outside = np.flatnonzero(np.abs(q_goal) > self.position_limit)
        if outside.size:
            j = int(outside[0])
            raise ValueError(
                f"the goal puts joint {j + 1} at {np.degrees(q_goal[j]):.1f} deg, outside the joint limits "
                f"+-{np.degrees(self.position_limit):.0f} deg"
            )
        clearance = self.collision.clearance(q_goal)
        if clearance < 0.0:
            raise ValueError(f"the goal configuration is in collision (its parts overlap by {-100 * clearance:.1f} cm)")
        needed = float(np.max(np.abs(q_goal - q_start) / self.velocity_limit))
        if needed > plan_s:
            raise ValueError(
                f"the duration is too short: the speed limits need at least {needed + self.options.settle_s:.1f} s "
                f"to reach the goal ({needed:.1f} s of motion and {self.options.settle_s:g} s to settle), "
                f"got {duration:g} s"
            )

    def plan(self, q_start: np.ndarray, q_goal: np.ndarray, duration: float) -> PlannedPath:
        """The best plan from start to goal over ``duration`` s (the task's; the plan ends
        ``settle_s`` before it), on one thread: BLAS threads on these small matrices double
        the CPU for no gain in time (measured: 13.1 s of CPU in 7.4 s against 6.2 in 6.2)."""
        self.check(q_start, q_goal, duration)
        with threadpool_limits(limits=1, user_api="blas"):
            return self._plan(q_start, q_goal, duration)

    def _plan(self, q_start: np.ndarray, q_goal: np.ndarray, duration: float) -> PlannedPath:
        started = time.process_time()
        opts = self.options
        problem = PathProblem(
            q_start, q_goal, duration - opts.settle_s, opts.segments, self.velocity_limit, self.position_limit
        )
        stages = tuple(
            PathCost(
                opts.margin,
                beta,
                opts.clearance_weight,
                smoothness_weight=opts.smoothness_weight,
                midpoints=k == len(opts.betas) - 1,
            )
            for k, beta in enumerate(opts.betas)
        )
        best: PlannedPath | None = None
        for seed in self.seeds(problem, duration):
            knots = optimize_path(problem, seed, self.rate_map, self.collision, stages, opts.iterations)
            candidate = self._repaired(problem, knots, stages[-1])
            if best is None or _better(candidate, best, opts.margin):
                best = candidate
        assert best is not None
        return dataclasses.replace(best, cpu_s=time.process_time() - started)

    def _repaired(self, problem: PathProblem, knots: np.ndarray, last: PathCost) -> PlannedPath:
        """The plan of ``knots``, its last stage run again (up to :data:`REPAIRS` times) with
        every segment whose dense clearance misses the margin watched densely: the knots and
        midpoints the stages watch can miss a short close pass between them."""
        clearances = segment_clearances(self.collision, knots)
        dense: frozenset[int] = frozenset()
        for _ in range(REPAIRS):
            if np.all(clearances >= REPAIR_SHARE * last.margin):
                break
            dense |= frozenset(np.flatnonzero(clearances < last.margin).tolist())
            stage = dataclasses.replace(last, dense_segments=dense)
            knots = optimize_path(problem, knots, self.rate_map, self.collision, (stage,), self.options.iterations)
            clearances = segment_clearances(self.collision, knots)
        times = retimed(knots, self.velocity_limit, problem.duration)
        return PlannedPath(times, knots, path_rotation(self.rate_map, knots).peak_deg, float(clearances.min()))

    def seeds(self, problem: PathProblem, duration: float) -> list[np.ndarray]:
        """The starts: the three-phase path at the knots with the reference plan's loops (a warm
        start), or with cyclic motions added, one draw each."""
        times = np.linspace(0.0, problem.duration, problem.segments + 1)
        base = three_phase_knots(self.model, problem.q_start, problem.q_goal, times)
        opts = self.options
        if self.reference is not None and opts.warm_start:
            return [base + self.reference_loops(duration, times)]
        if opts.loop_amplitude == 0.0:
            return [base]
        return [
            base + loops(times, opts.loop_pairs, opts.loop_amplitude, np.random.default_rng(draw))
            for draw in opts.loop_draws
        ]

    def reference_loops(self, duration: float, times: np.ndarray) -> np.ndarray:
        """The reference plan's loops at ``times`` (the knot times of a plan of ``duration``):
        looked up and integrated once per duration, not at every plan."""
        if duration not in self._reference_loops:
            assert self.reference is not None
            self._reference_loops[duration] = self.loops_of(self.reference(duration), times)
        return self._reference_loops[duration]

    def loops_of(self, plan: PlannedPath, times: np.ndarray) -> np.ndarray:
        """A plan's knots minus its own three-phase path at the same knots: its loops."""
        return plan.knots - three_phase_knots(self.model, plan.knots[0], plan.knots[-1], times)


def retimed(knots: np.ndarray, velocity_limit: np.ndarray, duration: float) -> np.ndarray:
    """Knot times that spread ``duration`` over the segments in proportion to the time each needs
    at the speed limits, so the whole path runs at one fraction of them (the least that fits):
    the base rotation depends on the path's shape only, and an even pace is the easiest to track."""
    needed = np.max(np.abs(np.diff(knots, axis=0)) / velocity_limit, axis=1)
    needed = np.maximum(needed, 1e-3 * max(float(needed.sum()), 1e-9))
    return np.concatenate([[0.0], np.cumsum(needed)]) * (duration / needed.sum())


def _better(candidate: PlannedPath, best: PlannedPath, margin: float) -> bool:
    """A plan that keeps half the margin beats one that does not; then the lower peak wins."""
    keeps, best_keeps = candidate.clearance_m >= 0.5 * margin, best.clearance_m >= 0.5 * margin
    return keeps > best_keeps or (keeps == best_keeps and candidate.peak_deg < best.peak_deg)


def three_phase_knots(model: SpaceRobotModel, q_start: np.ndarray, q_goal: np.ndarray, times: np.ndarray) -> np.ndarray:
    """The paper's three-phase path (a third of the time per phase) at ``times``, ending exactly
    on the goal."""
    phases = three_phase_path(model, q_start, q_goal, FOLD_Q4, (times[-1] / 3.0,) * 3)
    knots = np.array([phase_at(phases, t).at(t)[0] for t in times])
    knots[0], knots[-1] = q_start, q_goal
    return knots


def loops(
    times: np.ndarray, pairs: tuple[tuple[int, int], ...], amplitude: float, rng: np.random.Generator
) -> np.ndarray:
    """Small closed loops in pairs of joints (sine and cosine a quarter period apart), windowed
    to vanish at both ends, with random frequencies, phases and senses."""
    u = times / times[-1]
    window = np.sin(np.pi * u) ** 2
    offsets = np.zeros((len(times), 7))
    for i, j in pairs:
        cycles = rng.integers(1, 4)
        phase = rng.uniform(0.0, 2.0 * np.pi)
        sense = rng.choice([-1.0, 1.0])
        angle = 2.0 * np.pi * cycles * u + phase
        offsets[:, i] += amplitude * window * np.sin(angle)
        offsets[:, j] += sense * amplitude * window * np.cos(angle)
    return offsets
