"""The plan generator: an optimised plan's loops predicted from the episode's start and goal.

An optimised plan (:class:`rn_gym.control.planning.ptp_planner.PTPPlanner`) is the paper's three-phase
path plus loops, the cyclic motions whose non-holonomic counter-rotation keeps the base still.
Warm-started plans refine the same reference loops in every episode, so their loops vary
smoothly with the start and goal. The generator fits that variation by ridge regression on
features of the varied joints (:data:`rn_gym.physics.params.ARM_JOINTS` of start and goal,
standardised: linear, or linear and quadratic; refitted on the planner's cost by
:mod:`~rn_gym.agents.plan_generator.amortized`), and generates a path as the episode's own
three-phase path plus the predicted loops: it starts and ends exactly where the episode does,
and nothing is optimised.
"""

from __future__ import annotations

import functools
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from rn_gym.control.planning.path_optimization import segment_clearances
from rn_gym.control.planning.ptp_planner import three_phase_knots
from rn_gym.physics.collision_model import CollisionModel
from rn_gym.physics.model import SpaceRobotModel
from rn_gym.physics.params import ARM_JOINTS
from rn_gym.util.files import whole_file

FEATURES = ("linear", "quadratic")
"""The generator's features of the standardised inputs."""
GUARD_SHARES = np.linspace(1.0, 0.0, 11)
"""The shares of its loops a guarded path tries if pushing its knots out was not enough, largest
first (0: the three-phase path)."""
GUARD_PUSH_M = 0.005
"""How far (m) beyond the guard's clearance a knot is pushed, so that the segments either side
of it keep the guard's clearance too."""
GUARD_ROUNDS = 30
"""Rounds of pushes at most."""
_ARRAYS = ("times", "center", "scale", "mean_loops", "weights")


def generator_inputs(q_start: np.ndarray, q_goal: np.ndarray) -> np.ndarray:
    """The varied joints of start and goal (rad), the regression's inputs (last axis)."""
    arm = list(ARM_JOINTS)
    return np.concatenate([np.asarray(q_start)[..., arm], np.asarray(q_goal)[..., arm]], axis=-1)


def features(z: np.ndarray, kind: str) -> np.ndarray:
    """Features of standardised inputs ``z`` (last axis): ``z`` and a constant, plus every product
    ``z_i z_j`` (i <= j) for ``"quadratic"``."""
    if kind not in FEATURES:
        raise ValueError(f"features must be one of {list(FEATURES)}, got {kind!r}")
    parts = [z, np.ones((*z.shape[:-1], 1))]
    if kind == "quadratic":
        i, j = np.triu_indices(z.shape[-1])
        parts.append(z[..., i] * z[..., j])
    return np.concatenate(parts, axis=-1)


@dataclass(frozen=True)
class PlanGenerator:
    """Loops (rad, at knot times ``times``, s) as ``mean_loops + features(z) @ weights``, with
    ``z = (inputs - center) / scale``; ``about`` records how it was fitted (plain data)."""

    times: np.ndarray
    center: np.ndarray
    scale: np.ndarray
    mean_loops: np.ndarray
    weights: np.ndarray
    kind: str
    about: dict[str, Any]

    def loops(self, q_start: np.ndarray, q_goal: np.ndarray) -> np.ndarray:
        """The predicted loops (knots x joints, rad) of the motion from ``q_start`` to ``q_goal``."""
        z = (generator_inputs(q_start, q_goal) - self.center) / self.scale
        return (self.mean_loops + features(z, self.kind) @ self.weights).reshape(len(self.times), -1)

    def knots(
        self, model: SpaceRobotModel, q_start: np.ndarray, q_goal: np.ndarray, guard: CollisionModel | None = None
    ) -> np.ndarray:
        """The generated path's knots (rad): the three-phase path plus the predicted loops, ending
        exactly at start and goal; with a ``guard``, held ``about["guard_m"]`` clear of contact
        (:func:`guarded_knots`)."""
        three_phase = three_phase_at(model, q_start, q_goal, self.times)
        loops = self.loops(q_start, q_goal)
        if guard is None:
            knots = three_phase + loops
        else:
            knots = guarded_knots(guard, three_phase, loops, float(self.about["guard_m"]))
        knots[0], knots[-1] = q_start, q_goal
        return knots

    def save(self, path: Path) -> None:
        """Write the generator to ``path`` (``.npz``), whole or not at all."""
        arrays = {name: getattr(self, name) for name in _ARRAYS}
        with whole_file(path) as partial:
            np.savez(partial, about=np.array(json.dumps({"kind": self.kind, **self.about})), **arrays)

    @classmethod
    def load(cls, path: Path) -> PlanGenerator:
        """The generator saved at ``path``; ``ValueError`` naming the file if it is not one."""
        try:
            with np.load(path) as stored:
                about = json.loads(str(stored["about"]))
                arrays = {name: stored[name] for name in _ARRAYS}
        except (OSError, KeyError, ValueError) as error:
            raise ValueError(f"{path} is not a plan generator ({error})") from None
        return cls(**arrays, kind=about.pop("kind"), about=about)


def guarded_knots(collision: CollisionModel, base: np.ndarray, loops: np.ndarray, least_m: float) -> np.ndarray:
    """The path ``base + loops`` held ``least_m`` (m) clear of contact: each knot closer than
    that to contact (coal, the robot's own geometry) is pushed out along its distances' joint
    gradients (:meth:`~rn_gym.physics.collision_model.CollisionModel.close_pairs`), a few rounds;
    should a segment still come closer (:func:`rn_gym.control.planning.path_optimization.segment_clearances`),
    the loops shrink by :data:`GUARD_SHARES` until it does not. A check and a local push, not an
    optimisation: the base rotation is not looked at."""
    knots = base + loops
    target = least_m + GUARD_PUSH_M
    for _ in range(GUARD_ROUNDS):
        pushes = [(k, pair) for k in range(1, len(knots) - 1) for pair in collision.close_pairs(knots[k], target)]
        for k, pair in pushes:
            norm2 = float(pair.gradient @ pair.gradient)
            if norm2 > 0.0:
                knots[k] += (target - pair.distance) * pair.gradient / norm2
        if not pushes:
            break
    for share in GUARD_SHARES:
        shrunk = base + share * (knots - base)
        if segment_clearances(collision, shrunk).min() >= least_m:
            return shrunk
    return base.copy()


def three_phase_at(model: SpaceRobotModel, q_start: np.ndarray, q_goal: np.ndarray, times: np.ndarray) -> np.ndarray:
    """:func:`rn_gym.control.planning.ptp_planner.three_phase_knots`, kept for the last episodes asked
    (about a second of CPU each: a reactionless fold integrated), so that scoring several
    generators on the same episodes integrates each episode's fold once."""
    arrays = (np.asarray(q_start, dtype=float), np.asarray(q_goal, dtype=float), np.asarray(times, dtype=float))
    return _three_phase(model, *(a.tobytes() for a in arrays)).copy()


@functools.lru_cache(maxsize=256)
def _three_phase(model: SpaceRobotModel, q_start: bytes, q_goal: bytes, times: bytes) -> np.ndarray:
    start, goal, at = (np.frombuffer(b) for b in (q_start, q_goal, times))
    return three_phase_knots(model, start, goal, at)


def plan_loops(
    model: SpaceRobotModel, q_start: np.ndarray, q_goal: np.ndarray, knots: np.ndarray, times: np.ndarray
) -> np.ndarray:
    """A plan's loops: its knots (rad, at ``times``, s) minus the three-phase path of its start and
    goal at the same times (:func:`rn_gym.control.planning.ptp_planner.three_phase_knots`, about a second
    of CPU: a reactionless fold integrated)."""
    return np.asarray(knots) - three_phase_at(model, q_start, q_goal, times)


def fit_generator(
    q_starts: np.ndarray,
    q_goals: np.ndarray,
    loops: np.ndarray,
    times: np.ndarray,
    kind: str = "linear",
    ridge: float = 1.0,
    about: dict[str, Any] | None = None,
) -> PlanGenerator:
    """Ridge regression (penalty ``ridge`` on the standardised features) of the plans' loops
    (plans x knots x joints, rad, at knot times ``times``: :func:`plan_loops`) on their starts
    and goals."""
    if len(q_starts) < 2:
        raise ValueError(f"a generator needs at least 2 plans, got {len(q_starts)}")
    inputs = generator_inputs(q_starts, q_goals)
    center, scale = inputs.mean(axis=0), inputs.std(axis=0)
    scale = np.where(scale > 0.0, scale, 1.0)
    flat = np.asarray(loops).reshape(len(inputs), -1)
    mean_loops = flat.mean(axis=0)
    a = features((inputs - center) / scale, kind)
    weights = np.linalg.solve(a.T @ a + ridge * np.eye(a.shape[1]), a.T @ (flat - mean_loops))
    return PlanGenerator(
        np.asarray(times, dtype=float), center, scale, mean_loops, weights, kind, {"ridge": ridge, **(about or {})}
    )
