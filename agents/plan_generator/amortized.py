"""The generator fitted on the planner's own cost: optimisation amortised over training episodes.

A regression of plans' loops (:func:`~rn_gym.agents.plan_generator.generator.fit_generator`)
predicts them well on average, but the base rotation is a path integral that a small error in
the loops spoils. Fitted on the cost instead, the generator's weights minimise the mean over
training episodes of the very cost the planner minimises for one episode
(:class:`rn_gym.control.planning.path_optimization.PathObjective`: a soft maximum of the exact base
deviation, the clearance margin on the robot's own geometry, the speed limits, smoothness) at
the generated path, by L-BFGS-B with the cost's analytic gradients chained through the linear
map ``loops = mean_loops + features @ weights``. The regression is its start; its training
episodes need no plan, only their three-phase paths. What is optimised is the map, once: a
generated path is still a matrix product, and nothing is optimised per episode.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from threadpoolctl import threadpool_limits

from rn_gym.agents.plan_generator.generator import PlanGenerator, features, generator_inputs, three_phase_at
from rn_gym.control.planning.path_optimization import PathCost, PathObjective, PathProblem
from rn_gym.control.planning.path_reaction import BaseRateMap
from rn_gym.evaluation.ptp_study import parallel_rows, planned_episode
from rn_gym.physics.collision_model import CollisionModel
from rn_gym.physics.model import SpaceRobotModel
from rn_gym.util.progress import progress_bar


@dataclass(frozen=True)
class TrainingEpisodes:
    """Episodes to fit on: starts and goals (rad, episodes x joints) and their three-phase paths
    at the generator's knot times (rad, episodes x knots x joints)."""

    seeds: np.ndarray
    q_starts: np.ndarray
    q_goals: np.ndarray
    three_phase: np.ndarray

    def first(self, n: int) -> TrainingEpisodes:
        """The first ``n`` episodes."""
        return TrainingEpisodes(self.seeds[:n], self.q_starts[:n], self.q_goals[:n], self.three_phase[:n])

    def joined(self, more: TrainingEpisodes) -> TrainingEpisodes:
        """These episodes, then ``more``."""
        names = ("seeds", "q_starts", "q_goals", "three_phase")
        return TrainingEpisodes(*(np.concatenate([getattr(self, n), getattr(more, n)]) for n in names))


def training_episodes(n_episodes: int, seed: int, times: np.ndarray, jobs: int = 1) -> TrainingEpisodes:
    """The PTP env's random episodes seeded ``seed`` on, their starts and goals as a controller
    decodes them from the first observation, with their three-phase paths at ``times`` (about a
    second of CPU each), ``jobs`` processes at a time."""
    tasks = [(s, np.asarray(times, dtype=float)) for s in range(seed, seed + n_episodes)]
    rows = parallel_rows(_episode_row, tasks, jobs, "training episodes") if tasks else []
    starts, goals, paths = (
        np.array([row[name] for row in rows]).reshape(-1, *shape)
        for name, shape in (("q_start", (7,)), ("q_goal", (7,)), ("three_phase", (len(times), 7)))
    )
    return TrainingEpisodes(np.arange(seed, seed + n_episodes), starts, goals, paths)


def _episode_row(task: tuple[int, np.ndarray]) -> list[dict[str, Any]]:
    seed, times = task
    controller = planned_episode("joint_interpolation", seed, {}, {}).controllers[0]  # its plan: start and goal
    path = controller.phases[0]  # type: ignore[attr-defined]
    three_phase = three_phase_at(controller.model, path.q[0], path.q[-1], times)
    return [{"q_start": path.q[0], "q_goal": path.q[-1], "three_phase": three_phase}]


class MeanPathCost:
    """The mean over ``episodes`` of the planner's path cost at the generated paths, and its
    gradient, as functions of the generator's parameters ``[mean_loops; weights]`` (flat)."""

    def __init__(
        self, generator: PlanGenerator, episodes: TrainingEpisodes, model: SpaceRobotModel, cost: PathCost
    ) -> None:
        times = generator.times
        rate_map, collision = BaseRateMap(model), CollisionModel(model)
        velocity_limit = np.array(model.params.joint_velocity_limit, dtype=float)
        position_limit = float(model.params.joint_position_limit)
        self.objectives = [
            PathObjective(
                PathProblem(start, goal, float(times[-1]), len(times) - 1, velocity_limit, position_limit),
                rate_map,
                collision,
                cost,
            )
            for start, goal in zip(episodes.q_starts, episodes.q_goals, strict=True)
        ]
        z = (generator_inputs(episodes.q_starts, episodes.q_goals) - generator.center) / generator.scale
        self.features = features(z, generator.kind)  # episodes x features
        self.three_phase = episodes.three_phase
        self.shape = (1 + self.features.shape[1], generator.mean_loops.size)

    def __call__(self, flat: np.ndarray) -> tuple[float, np.ndarray]:
        parameters = flat.reshape(self.shape)
        n = len(self.objectives)
        loops = (parameters[0] + self.features @ parameters[1:]).reshape(self.three_phase.shape)
        value, grad = 0.0, np.zeros(self.shape)
        for objective, phi, path, own in zip(self.objectives, self.features, self.three_phase, loops, strict=True):
            cost, interior_grad = objective((path + own)[1:-1].ravel())
            per_loop = np.zeros_like(path)
            per_loop[1:-1] = interior_grad.reshape(len(path) - 2, -1)  # the ends are the start and goal
            value += cost / n
            grad[0] += per_loop.ravel() / n
            grad[1:] += np.outer(phi, per_loop.ravel()) / n
        return value, grad.ravel()


def fit_on_cost(
    generator: PlanGenerator,
    episodes: TrainingEpisodes,
    model: SpaceRobotModel,
    cost: PathCost,
    iterations: int,
    about: dict[str, Any] | None = None,
) -> tuple[PlanGenerator, Sequence[float]]:
    """``generator`` refitted by L-BFGS-B (``iterations`` at most) on the mean path cost over
    ``episodes`` (:class:`MeanPathCost`), and the mean cost at each iteration."""
    from scipy.optimize import minimize  # here, not at the top: half a second an import needs

    mean_cost = MeanPathCost(generator, episodes, model, cost)
    start = np.vstack([generator.mean_loops[None], generator.weights]).ravel()
    history = [mean_cost(start)[0]]
    with progress_bar(total=iterations, desc="fit on the cost", unit="iteration") as bar:

        def record(intermediate_result: Any) -> None:  # scipy passes the result by this name
            history.append(float(intermediate_result.fun))
            bar.update(1)

        with threadpool_limits(limits=1, user_api="blas"):
            result = minimize(
                mean_cost, start, jac=True, method="L-BFGS-B", callback=record, options={"maxiter": iterations}
            )
    parameters = result.x.reshape(mean_cost.shape)
    fitted = dataclasses.replace(
        generator, mean_loops=parameters[0], weights=parameters[1:], about={**generator.about, **(about or {})}
    )
    return fitted, history
