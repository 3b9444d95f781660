"""The generated plan tracked: a path tracker whose plan is the generator's path, as
:class:`rn_gym.baselines.OptimizedPTP` tracks the optimiser's."""

from __future__ import annotations

import functools
import time
from typing import Any

import numpy as np

from rn_gym.agents.plan_generator.generator import PlanGenerator
from rn_gym.baselines.optimized_ptp import TRACKING_GAIN
from rn_gym.baselines.ptp import PathTracker
from rn_gym.control.planning.joint_paths import JointPath
from rn_gym.control.planning.ptp_planner import knot_path
from rn_gym.physics.collision_model import CollisionModel
from rn_gym.physics.model import SpaceRobotModel
from rn_gym.physics.params import RobotParams
from rn_gym.policies import ControllerPolicy


class GeneratedPTP(PathTracker):
    """PTP along the generator's path (nothing optimised: a matrix product, the three-phase path
    and, where the generator has a ``guard_m``, the clearance guard that pushes its knots out),
    tracked with joint feedback of ``gain`` and held at the goal with ``settle_gain`` (default:
    the expert's whose plans the generator learned)."""

    name = "generated_ptp"
    task = "ptp"

    def __init__(
        self,
        model: SpaceRobotModel,
        generator: PlanGenerator,
        gain: float = TRACKING_GAIN,
        settle_gain: float | None = None,
    ) -> None:
        settle = generator.about.get("settle_gain") if settle_gain is None else settle_gain
        super().__init__(model, float(generator.times[-1]), gain, settle)
        self.generator = generator
        self.guard = collision_model(model) if generator.about.get("guard_m") is not None else None
        self.plan_info: dict[str, Any] = {}

    def plan(self, q_start: np.ndarray, q_goal: np.ndarray) -> list[JointPath]:
        started = time.process_time()
        knots = self.generator.knots(self.model, q_start, q_goal, self.guard)
        self.plan_info = {"plan_cpu_s": time.process_time() - started}
        return [knot_path(self.generator.times, knots)]


def generator_policy(generator: PlanGenerator, env: Any) -> ControllerPolicy:
    """The generator tracked on ``env``'s nominal model, acting through SB3's ``predict`` (in
    ``joint_velocity`` mode, as the controllers do)."""
    layout, robot = env.unwrapped.layout, env.unwrapped.robot_params
    model = nominal_model(robot)
    return ControllerPolicy(lambda: GeneratedPTP(model, generator), layout)


@functools.lru_cache(maxsize=8)
def nominal_model(robot: RobotParams) -> SpaceRobotModel:
    """One analytic model per robot, so that generated paths share their three-phase paths
    (:func:`~rn_gym.agents.plan_generator.generator.three_phase_at`) across policies."""
    return SpaceRobotModel(robot)


@functools.lru_cache(maxsize=8)
def collision_model(model: SpaceRobotModel) -> CollisionModel:
    """One collision model (coal) per analytic model: building one reads the URDF's geometry."""
    return CollisionModel(model)
