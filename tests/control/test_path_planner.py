"""The optimised PTP planner: its momentum map against the model, its gradients against finite
differences, its collision geometry against pybullet, and one short plan tracked end to end."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from rn_gym.baselines import OptimizedPTP, ThreePhasePTP
from rn_gym.control.control_input import ControlInput
from rn_gym.control.planning.path_optimization import (
    DENSE_SHARES,
    PathCost,
    PathObjective,
    PathProblem,
    clearance_samples,
    segment_clearances,
)
from rn_gym.control.planning.path_reaction import (
    BaseRateMap,
    compose,
    path_rotation,
    right_jacobian,
    rotation_angle_axis,
    so3_exp,
)
from rn_gym.control.planning.plan_cache import cached_plan, plan_key
from rn_gym.control.planning.ptp_planner import PlannedPath, PlannerOptions, PTPPlanner
from rn_gym.control.references import GoalReference
from rn_gym.control.scenarios import paper_scenarios
from rn_gym.evaluation.paper.scenario_runner import common_metrics, run_scenario
from rn_gym.physics.collision_model import CollisionModel
from rn_gym.physics.model import SpaceRobotModel
from rn_gym.physics.simulator import FreeFloatingSimulator


@pytest.fixture(scope="module")
def rate_map(model: SpaceRobotModel) -> BaseRateMap:
    return BaseRateMap(model)


@pytest.fixture(scope="module")
def collision(model: SpaceRobotModel) -> CollisionModel:
    return CollisionModel(model)


def test_base_rate_map_is_eq3_of_the_model(
    model: SpaceRobotModel, rate_map: BaseRateMap, rng: np.random.Generator
) -> None:
    qs = rng.uniform(-np.pi, np.pi, (20, 7))
    qdots = rng.uniform(-1.0, 1.0, (20, 7))
    maps, rates, _ = rate_map.rates_and_derivatives(qs, qdots)
    for q, qdot, g, w in zip(qs, qdots, maps, rates, strict=True):
        m_w, m_wm = model.interference_inertia(q)
        expected = -np.linalg.solve(m_w, m_wm)
        np.testing.assert_allclose(g, expected, rtol=0, atol=1e-10)
        np.testing.assert_allclose(w, model.base_angular_velocity(q, qdot), rtol=0, atol=1e-10)


def test_base_rate_derivative_matches_finite_differences(
    model: SpaceRobotModel, rate_map: BaseRateMap, rng: np.random.Generator
) -> None:
    step = 1e-6
    for _ in range(5):
        q, qdot = rng.uniform(-np.pi, np.pi, 7), rng.uniform(-1.0, 1.0, 7)
        _, _, derivative = rate_map.rates_and_derivatives(q[None], qdot[None])
        numeric = np.column_stack(
            [
                (model.base_angular_velocity(q + step * e, qdot) - model.base_angular_velocity(q - step * e, qdot))
                / (2 * step)
                for e in np.eye(7)
            ]
        )
        # central differences are exact to O(step^2) ~ 1e-12 plus rounding ~ 1e-16 / step
        np.testing.assert_allclose(derivative[0], numeric, rtol=0, atol=1e-8)


def test_so3_tools(rng: np.random.Generator) -> None:
    phi = rng.normal(size=(10, 3))
    rotations = so3_exp(phi)
    np.testing.assert_allclose(
        rotations @ rotations.transpose(0, 2, 1), np.broadcast_to(np.eye(3), (10, 3, 3)), atol=1e-12
    )
    angles, _ = rotation_angle_axis(rotations)
    wrapped = np.linalg.norm(phi, axis=1) % (2 * np.pi)
    expected = np.where(wrapped > np.pi, 2 * np.pi - wrapped, wrapped)
    np.testing.assert_allclose(angles, expected, atol=1e-10)
    # Exp(phi + d) = Exp(phi) Exp(Jr(phi) d) + O(|d|^2)
    d = 1e-6 * rng.normal(size=(10, 3))
    first_order = rotations @ so3_exp(np.einsum("kij,kj->ki", right_jacobian(phi), d))
    assert np.abs(so3_exp(phi + d) - first_order).max() < 1e-10
    # composition is the exact product, not a sum of angles
    path = compose(phi[:3])
    np.testing.assert_allclose(path.rotations[-1], rotations[0] @ rotations[1] @ rotations[2], atol=1e-12)


def test_path_cost_gradient_matches_finite_differences(rate_map: BaseRateMap, collision: CollisionModel) -> None:
    scenario = paper_scenarios().ptp
    segments = 8
    problem = PathProblem(scenario.q_start, scenario.q_goal, 4.0, segments, np.ones(7), 4 * np.pi)
    share = np.linspace(0.0, 1.0, segments + 1)[:, None]
    wiggle = 0.3 * np.sin(np.pi * share) * np.array([1.0, -0.5, 0.7, 0.2, 0.4, -0.3, 0.1])
    knots = scenario.q_start + share * (scenario.q_goal - scenario.q_start) + wiggle
    # a margin this large makes the clearance term active; speed and length are active at 4 s
    objective = PathObjective(problem, rate_map, collision, PathCost(margin=0.4, beta=3.0, smoothness_weight=0.5))
    x = knots[1:-1].ravel()
    value, grad = objective(x)
    assert value > 0 and np.abs(grad).max() > 0
    step = 1e-6
    numeric = np.array([(objective(x + step * e)[0] - objective(x - step * e)[0]) / (2 * step) for e in np.eye(len(x))])
    np.testing.assert_allclose(grad, numeric, rtol=1e-5, atol=1e-5 * np.abs(numeric).max())


def test_collision_geometry_agrees_with_pybullet(model: SpaceRobotModel, collision: CollisionModel) -> None:
    """coal on pinocchio's geometry and pybullet's closest points measure the same boxes: along
    the paper's three-phase path they agree to a millimetre (pybullet's convex margin)."""
    scenario = paper_scenarios().ptp
    phases = ThreePhasePTP(model).plan(scenario.q_start, scenario.q_goal)
    with FreeFloatingSimulator(physics_hz=240.0) as sim:
        for q in np.vstack([phase.q[::100] for phase in phases]):
            sim.reset(q)
            assert abs(sim.clearance() - collision.clearance(q)) < 1e-3


def test_clearance_gradient_matches_finite_differences(collision: CollisionModel, rng: np.random.Generator) -> None:
    """At a generic configuration (boxes whose nearest features are a point and a face, not two
    parallel faces, where the distance has a kink) the gradient is the derivative."""
    q = paper_scenarios().ptp.q_start + rng.uniform(-0.1, 0.1, 7)
    step = 1e-7
    for close in collision.close_pairs(q, 0.3):

        def distance(x: np.ndarray, pair: tuple[int, int] = close.pair) -> float:
            return next(c.distance for c in collision.close_pairs(x, 1.0) if c.pair == pair)

        numeric = np.array([(distance(q + step * e) - distance(q - step * e)) / (2 * step) for e in np.eye(7)])
        np.testing.assert_allclose(close.gradient, numeric, atol=1e-6)


SHORT_OPTIONS = {"segments": 20, "settle_s": 1.0, "iterations": 100, "betas": (3.0, 10.0), "smoothness_weight": 0.1}


def short_case() -> tuple[np.ndarray, np.ndarray, float]:
    """A small goal offset from the paper's start, reached in a few seconds."""
    q_start = paper_scenarios().ptp.q_start
    return q_start, q_start + np.radians([25.0, -10.0, 15.0, 20.0, 0.0, 0.0, 0.0]), 8.0


def test_a_short_plan_is_tracked_without_contact_and_turns_the_base_less(
    model: SpaceRobotModel, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("RN_GYM_PLAN_CACHE", str(tmp_path))
    q_start, q_goal, duration = short_case()
    reference = GoalReference(q_goal)
    peaks = {}
    with FreeFloatingSimulator(physics_hz=1000.0) as sim:
        for controller in (OptimizedPTP(model, duration, **SHORT_OPTIONS), ThreePhasePTP(model, duration)):
            recording = run_scenario(sim, controller, reference, q_start, duration)
            metrics = common_metrics(recording)
            assert metrics["min_clearance_m"] > 0.01, controller.name  # pybullet's closest points
            assert metrics["final_task_error_deg"] < 1.0, controller.name
            peaks[controller.name] = metrics["peak_base_deviation_deg"]
    assert peaks["optimized_ptp"] < 0.6 * peaks["three_phase"], peaks  # measured: 0.93 against 2.30 deg
    assert len(list(tmp_path.glob("*.npz"))) == 1
    again = OptimizedPTP(model, duration, **SHORT_OPTIONS)
    again.reset(ControlInput(t=0.0, q=q_start, qdot=np.zeros(7), q_goal=q_goal))
    assert again.plan_info["cached"]


@pytest.mark.parametrize(
    ("goal_change", "duration", "message"),
    [
        ({0: 800.0}, 30.0, "outside the joint limits"),
        ({1: 90.0}, 30.0, "in collision"),
        ({0: 160.0}, 3.0, "duration is too short"),
    ],
)
def test_a_goal_no_plan_can_reach_is_refused_at_reset(
    model: SpaceRobotModel, goal_change: dict[int, float], duration: float, message: str
) -> None:
    q_start = paper_scenarios().ptp.q_start
    q_goal = q_start.copy()
    for joint, degrees in goal_change.items():
        q_goal[joint] = np.radians(degrees) if degrees > 360 else q_start[joint] + np.radians(degrees)
    controller = OptimizedPTP(model, duration, cache=False)
    with pytest.raises(ValueError, match=message):
        controller.reset(ControlInput(t=0.0, q=q_start, qdot=np.zeros(7), q_goal=q_goal))


def test_the_analytic_rotation_of_a_path_follows_its_shape_not_its_timing(rate_map: BaseRateMap) -> None:
    """Zero momentum makes the base rotation a function of the joint path's shape: the same
    path cut into twice as many segments gives the same rotation, to the midpoint rule's O(h^2)."""
    scenario = paper_scenarios().ptp
    share = np.linspace(0.0, 1.0, 41)[:, None]
    knots = scenario.q_start + share * (scenario.q_goal - scenario.q_start)
    halves = np.repeat(knots[:-1], 2, axis=0) + np.tile([[0.0], [0.5]], (40, 1)) * np.repeat(
        np.diff(knots, axis=0), 2, axis=0
    )
    finer = np.vstack([halves, knots[-1:]])
    coarse, fine = path_rotation(rate_map, knots), path_rotation(rate_map, finer)
    assert abs(coarse.peak_deg - fine.peak_deg) < 1e-3 * coarse.peak_deg


def test_a_segment_watched_densely_is_sampled_at_every_dense_share(collision: CollisionModel) -> None:
    scenario = paper_scenarios().ptp
    knots = scenario.q_start + np.linspace(0.0, 1.0, 4)[:, None] * (scenario.q_goal - scenario.q_start)
    plain = clearance_samples(knots, midpoints=True)
    dense = clearance_samples(knots, midpoints=True, dense_segments=frozenset({1}))
    assert len(plain) == 4 + 3 and len(dense) == len(plain) + len(DENSE_SHARES) - 2
    assert sorted(share for k, share, _ in dense if k == 1 and share) == pytest.approx(list(DENSE_SHARES[1:]))
    per_segment = segment_clearances(collision, knots)
    on_segment_1 = [collision.clearance(q) for k, _, q in dense if k == 1] + [collision.clearance(knots[2])]
    assert per_segment.shape == (3,) and per_segment[1] == pytest.approx(min(on_segment_1))


@pytest.mark.parametrize(
    ("options", "message"),
    [
        ({"segments": 1}, "segments"),
        ({"betas": ()}, "betas"),
        ({"margin": -0.01}, "margin"),
        ({"iterations": 0}, "iterations"),
        ({"pace": "fast"}, "pace must be one of even, uniform"),
    ],
)
def test_bad_planner_options_are_refused_when_the_controller_is_built(
    model: SpaceRobotModel, options: dict, message: str
) -> None:
    with pytest.raises(ValueError, match=message):
        OptimizedPTP(model, **options)


def test_a_cache_file_that_is_not_a_plan_is_planned_again(tmp_path: Path) -> None:
    (tmp_path / "key.npz").write_bytes(b"cut short")
    made = PlannedPath(np.array([0.0, 1.0]), np.zeros((2, 7)), 1.0, 0.02, 3.0)
    plan, hit = cached_plan("key", lambda: made, tmp_path)
    assert not hit and plan is made
    again, hit = cached_plan("key", lambda: made, tmp_path)
    assert hit and again.peak_deg == 1.0 and np.array_equal(again.knots, made.knots)


def test_a_warm_start_refines_the_reference_plans_loops(model: SpaceRobotModel) -> None:
    q_start, q_goal, duration = short_case()
    cold = PTPPlanner(model, PlannerOptions(**SHORT_OPTIONS)).plan(q_start, q_goal, duration)
    warm_options = PlannerOptions(**{**SHORT_OPTIONS, "betas": (10.0,), "warm_start": True})
    warm = PTPPlanner(model, warm_options, reference=lambda _: cold)
    plan_s = duration - warm_options.settle_s
    problem = PathProblem(q_start, q_goal, plan_s, warm_options.segments, warm.velocity_limit, warm.position_limit)
    (seed,) = warm.seeds(problem, duration)
    np.testing.assert_allclose(seed, cold.knots, atol=1e-12)  # the reference's own case: its loops on its path
    assert warm.plan(q_start, q_goal, duration).peak_deg <= cold.peak_deg * 1.01
    other_goal = q_goal + np.radians([-5.0, 5.0, 0.0, -5.0, 0.0, 0.0, 0.0])
    (other,) = warm.seeds(dataclasses.replace(problem, q_goal=other_goal), duration)
    np.testing.assert_allclose(other[[0, -1]], [q_start, other_goal], atol=1e-12)  # the loops vanish at the ends
    assert "warm_start" not in PlannerOptions().to_dict()  # the keys of cold plans made before it stay
    with pytest.raises(ValueError, match="reference"):
        PTPPlanner(model, warm_options)


def test_a_uniform_pace_puts_the_same_knots_at_equal_times(
    model: SpaceRobotModel, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("RN_GYM_PLAN_CACHE", str(tmp_path))
    q_start, q_goal, duration = short_case()
    paths = {pace: OptimizedPTP(model, duration, pace=pace, **SHORT_OPTIONS) for pace in ("even", "uniform")}
    plan, _ = paths["even"].planned(q_start, q_goal)
    (even,), (uniform,) = (tracker.plan(q_start, q_goal) for tracker in paths.values())
    equal_times = np.linspace(0.0, plan.times[-1], len(plan.knots))
    assert not np.allclose(plan.times, equal_times)  # the even pace retimes this plan
    for path, times in ((even, plan.times), (uniform, equal_times)):
        at_knots = np.array([path.q[np.argmin(np.abs(path.t - t))] for t in times])
        np.testing.assert_allclose(at_knots, plan.knots, atol=0.02)  # within one 0.01 s sample's motion
    assert len(list(tmp_path.glob("*.npz"))) == 1  # one plan serves both paces


def test_starts_a_rounding_apart_get_plans_of_their_own(model: SpaceRobotModel) -> None:
    """The optimiser's path depends on its inputs' last bits: a cached plan made from a start
    that differs in them must not serve another, or a result would depend on what ran first."""
    q_start, q_goal, duration = short_case()
    robot, options = model.params.to_dict(), PlannerOptions().to_dict()
    key = plan_key(q_start, q_goal, duration, robot, options)
    assert key == plan_key(q_start.copy(), q_goal.copy(), duration, robot, options)
    assert key != plan_key(np.nextafter(q_start, np.inf), q_goal, duration, robot, options)
