"""Trajectory optimisation of a point-to-point joint path for the least peak base rotation.

The path is piecewise linear through ``N + 1`` knots at equal times over the plan's duration
(joint rates constant over each of ``N`` segments), from the start to the goal, both fixed; the
``N - 1`` interior knots are the variables. The cost is

    softmax_beta(deviation angles at the knots, deg)
    + clearance_weight * sum max(0, margin - distance)^2     (every watched pair, at every knot
                                                             and segment midpoint; coal, m)
    + speed_weight * sum max(0, |q_{k+1} - q_k| - v_max h)^2  (rad)
    + length_weight * sum |q_{k+1} - q_k|^2                   (rad^2)
    + smoothness_weight * sum |q_{k+1} - 2 q_k + q_{k-1}|^2    (rad^2: corners a tracker cuts)

with ``softmax_beta(x) = log(sum exp(beta x)) / beta``, a smooth upper bound of the largest
deviation that tends to it as ``beta`` grows (the optimiser sharpens ``beta`` stage by stage).
The deviation is the exact rotation angle of the composed base attitude
(:mod:`rn_gym.control.planning.path_reaction`), not a sum of angles. Solved by L-BFGS-B with analytic
gradients, within the joint position limits.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rn_gym.control.planning.path_reaction import (
    BaseRateMap,
    angle_gradient_per_increment,
    compose,
    increment_gradients,
)
from rn_gym.physics.collision_model import CollisionModel


@dataclass(frozen=True)
class PathCost:
    """The cost's weights and shape (see the module's docstring for the formula)."""

    margin: float = 0.02  # clearance kept from every watched pair (m)
    beta: float = 3.0  # sharpness of the soft maximum (1/deg)
    clearance_weight: float = 1e5  # deg per m^2 of clearance missing
    speed_weight: float = 1e4  # deg per rad^2 of a segment beyond the speed limit
    length_weight: float = 1e-4  # deg per rad^2 of segment length
    smoothness_weight: float = 0.0  # deg per rad^2 of change between consecutive segments
    midpoints: bool = True  # clearance watched at segment midpoints too, not only at the knots
    dense_segments: frozenset[int] = frozenset()  # segments watched at every DENSE_SHARES point


@dataclass(frozen=True)
class PathProblem:
    """One plan's data: start and goal (rad), ``segments`` over ``duration`` s, the per-joint
    speed limit (rad/s) and the joint position limit (rad, symmetric)."""

    q_start: np.ndarray
    q_goal: np.ndarray
    duration: float
    segments: int
    velocity_limit: np.ndarray
    position_limit: float

    @property
    def step(self) -> float:
        """Duration of one segment (s)."""
        return self.duration / self.segments

    def knots(self, interior: np.ndarray) -> np.ndarray:
        """All ``N + 1`` knots from the flat interior variables."""
        return np.vstack([self.q_start, interior.reshape(self.segments - 1, -1), self.q_goal])


def soft_maximum(values: np.ndarray, beta: float) -> tuple[float, np.ndarray]:
    """``log(sum exp(beta x)) / beta`` and its gradient (the softmax weights)."""
    shifted = beta * (values - values.max())
    weights = np.exp(shifted)
    total = weights.sum()
    return float(values.max() + np.log(total) / beta), weights / total


class PathObjective:
    """The cost of :mod:`this module <rn_gym.control.planning.path_optimization>` and its gradient."""

    def __init__(self, problem: PathProblem, rate_map: BaseRateMap, collision: CollisionModel, cost: PathCost) -> None:
        self.problem, self.rate_map, self.collision, self.cost = problem, rate_map, collision, cost

    def __call__(self, interior: np.ndarray) -> tuple[float, np.ndarray]:
        knots = self.problem.knots(interior)
        grad = np.zeros_like(knots)
        value = self._rotation_term(knots, grad) + self._clearance_term(knots, grad) + self._motion_term(knots, grad)
        return value, grad[1:-1].ravel()

    def _rotation_term(self, knots: np.ndarray, grad: np.ndarray) -> float:
        increments, from_start, from_end = increment_gradients(self.rate_map, knots)
        rotation = compose(increments)
        angles_deg = np.degrees(rotation.angles_rad)
        value, weights = soft_maximum(angles_deg, self.cost.beta)
        per_increment = angle_gradient_per_increment(rotation, np.degrees(weights))
        grad[:-1] += np.einsum("ki,kij->kj", per_increment, from_start)
        grad[1:] += np.einsum("ki,kij->kj", per_increment, from_end)
        return value

    def _clearance_term(self, knots: np.ndarray, grad: np.ndarray) -> float:
        value, margin, weight = 0.0, self.cost.margin, self.cost.clearance_weight
        for k, share, q in clearance_samples(knots, self.cost.midpoints, self.cost.dense_segments):
            for close in self.collision.close_pairs(q, margin):
                missing = margin - close.distance
                value += weight * missing**2
                pull = -2.0 * weight * missing * close.gradient
                grad[k] += (1.0 - share) * pull
                if share:
                    grad[k + 1] += share * pull
        return value

    def _motion_term(self, knots: np.ndarray, grad: np.ndarray) -> float:
        deltas = np.diff(knots, axis=0)
        excess = np.maximum(np.abs(deltas) - self.problem.velocity_limit * self.problem.step, 0.0)
        per_delta = 2.0 * self.cost.speed_weight * excess * np.sign(deltas) + 2.0 * self.cost.length_weight * deltas
        grad[1:] += per_delta
        grad[:-1] -= per_delta
        corners = np.diff(deltas, axis=0)
        per_corner = 2.0 * self.cost.smoothness_weight * corners
        grad[2:] += per_corner
        grad[1:-1] -= 2.0 * per_corner
        grad[:-2] += per_corner
        return float(
            self.cost.speed_weight * np.sum(excess**2)
            + self.cost.length_weight * np.sum(deltas**2)
            + self.cost.smoothness_weight * np.sum(corners**2)
        )


DENSE_SHARES = np.linspace(0.0, 1.0, 9)[:-1]
"""Where along a segment its clearance is checked densely (shares of the way to the next knot)."""


def clearance_samples(
    knots: np.ndarray, midpoints: bool, dense_segments: frozenset[int] = frozenset()
) -> list[tuple[int, float, np.ndarray]]:
    """Where clearance is watched: every knot; with ``midpoints`` every segment's midpoint; and
    every :data:`DENSE_SHARES` point of the ``dense_segments``; as (segment, share of the way to
    the next knot, configuration)."""
    samples = [(k, 0.0, q) for k, q in enumerate(knots)]
    shares = {k: DENSE_SHARES[1:] for k in dense_segments}
    if midpoints:
        shares = {k: shares.get(k, np.array([0.5])) for k in range(len(knots) - 1)}
    samples += [(k, share, knots[k] + share * (knots[k + 1] - knots[k])) for k, row in shares.items() for share in row]
    return samples


def segment_clearances(collision: CollisionModel, knots: np.ndarray) -> np.ndarray:
    """Each segment's smallest clearance (m) over its :data:`DENSE_SHARES` points, the end
    knot's included: (N,)."""
    deltas = np.diff(knots, axis=0)
    return np.array(
        [
            min(collision.clearance(q) for q in [*(knots[k] + np.outer(DENSE_SHARES, deltas[k])), knots[k + 1]])
            for k in range(len(deltas))
        ]
    )


def optimize_path(
    problem: PathProblem,
    seed_knots: np.ndarray,
    rate_map: BaseRateMap,
    collision: CollisionModel,
    stages: tuple[PathCost, ...],
    max_iterations: int,
) -> np.ndarray:
    """The knots L-BFGS-B reaches from ``seed_knots``, one run per stage (each from the last)."""
    from scipy.optimize import minimize  # here, not at the top: half a second no env needs before a plan

    lower = -problem.position_limit * np.ones((problem.segments - 1) * len(problem.q_start))
    bounds = list(zip(lower, -lower, strict=True))
    interior = np.clip(seed_knots[1:-1].ravel(), lower, -lower)
    for cost in stages:
        objective = PathObjective(problem, rate_map, collision, cost)
        result = minimize(
            objective, interior, jac=True, method="L-BFGS-B", bounds=bounds, options={"maxiter": max_iterations}
        )
        interior = result.x

    return problem.knots(interior)
