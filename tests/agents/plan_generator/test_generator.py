"""The learned plan generator: its regression recovers a map it can represent, its paths start
and end on the episode's start and goal, it saves and loads whole, and a bad file is named."""

from __future__ import annotations

import csv
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

from rn_gym.agents.plan_generator.generator import (
    PlanGenerator,
    features,
    fit_generator,
    generator_inputs,
    guarded_knots,
    plan_loops,
)
from rn_gym.agents.pretrained import pretrained_file
from rn_gym.agents.scoring.resolver import resolve_policy
from rn_gym.control.planning.path_optimization import segment_clearances
from rn_gym.control.scenarios import paper_scenarios
from rn_gym.envs.choices import RANDOM_SCENARIO
from rn_gym.evaluation.episodes import EVALUATION_SEED, evaluate
from rn_gym.evaluation.paper_bounds import LEARNED_PTP_MIN_SUCCESS, LEARNED_PTP_TO_OPTIMIZED_MAX
from rn_gym.physics.collision_model import CollisionModel
from rn_gym.physics.model import SpaceRobotModel
from rn_gym.physics.params import ARM_JOINTS
from rn_gym.policies import ControllerPolicy

TIMES = np.linspace(0.0, 12.0, 9)


@pytest.fixture(scope="module")
def model() -> SpaceRobotModel:
    return SpaceRobotModel()


def _episodes(n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """Starts and goals: the paper's, their arm joints moved by up to 10 deg."""
    scenario, rng = paper_scenarios().ptp, np.random.default_rng(seed)
    jitter = np.zeros((2, n, 7))
    jitter[..., list(ARM_JOINTS)] = rng.uniform(-0.17, 0.17, (2, n, len(ARM_JOINTS)))
    return scenario.q_start + jitter[0], scenario.q_goal + jitter[1]


def _loops(starts: np.ndarray, goals: np.ndarray, map_: np.ndarray) -> np.ndarray:
    """Loops exactly linear in the inputs, ``inputs @ map_``, windowed to vanish at the ends."""
    window = np.sin(np.pi * TIMES / TIMES[-1])[:, None]
    return (generator_inputs(starts, goals) @ map_).reshape(len(starts), len(TIMES), 7) * window


def test_the_regression_recovers_loops_linear_in_the_inputs() -> None:
    map_ = np.random.default_rng(1).normal(0.0, 0.05, (8, len(TIMES) * 7))
    starts, goals = _episodes(16, seed=2)
    generator = fit_generator(starts, goals, _loops(starts, goals, map_), TIMES, ridge=1e-9)
    (start,), (goal,) = _episodes(1, seed=3)
    np.testing.assert_allclose(generator.loops(start, goal), _loops(start[None], goal[None], map_)[0], atol=1e-8)


def test_a_generated_path_is_the_three_phase_path_plus_its_loops(model: SpaceRobotModel) -> None:
    starts, goals = _episodes(6, seed=4)
    generator = fit_generator(
        starts[:5], goals[:5], _loops(starts[:5], goals[:5], np.full((8, len(TIMES) * 7), 0.3)), TIMES
    )
    generated = generator.knots(model, starts[5], goals[5])
    assert np.array_equal(generated[0], starts[5]) and np.array_equal(generated[-1], goals[5])
    loops = plan_loops(model, starts[5], goals[5], generated, TIMES)
    np.testing.assert_allclose(loops, generator.loops(starts[5], goals[5]), atol=1e-12)
    assert np.abs(loops).max() > 0.1  # it does loop


def test_the_quadratic_features_are_every_product_once() -> None:
    z = np.arange(1.0, 9.0)
    quadratic = features(z, "quadratic")
    assert quadratic.shape == (8 + 1 + 36,) and quadratic[8] == 1.0
    assert sorted(quadratic[9:]) == sorted(z[i] * z[j] for i in range(8) for j in range(i, 8))
    with pytest.raises(ValueError, match="features must be one of"):
        features(z, "cubic")


def test_a_generator_saves_and_loads_whole(tmp_path: Path) -> None:
    starts, goals = _episodes(5, seed=5)
    loops = _loops(starts, goals, np.full((8, len(TIMES) * 7), 0.1))
    generator = fit_generator(starts, goals, loops, TIMES, kind="quadratic", about={"settle_gain": 8.0})
    generator.save(tmp_path / "generator.npz")
    assert [p.name for p in tmp_path.iterdir()] == ["generator.npz"]
    loaded = PlanGenerator.load(tmp_path / "generator.npz")
    assert loaded.kind == "quadratic" and loaded.about == {"ridge": 1.0, "settle_gain": 8.0}
    np.testing.assert_array_equal(loaded.loops(starts[0], goals[0]), generator.loops(starts[0], goals[0]))


def test_a_file_that_is_no_generator_is_named(tmp_path: Path) -> None:
    path = tmp_path / "other.npz"
    np.savez(path, weights=np.zeros(3))
    with pytest.raises(ValueError, match=r"other\.npz is not a plan generator"):
        PlanGenerator.load(path)


def test_a_generator_needs_two_plans() -> None:
    starts, goals = _episodes(1, seed=6)
    with pytest.raises(ValueError, match="at least 2 plans"):
        fit_generator(starts, goals, np.zeros((1, len(TIMES), 7)), TIMES)


def test_the_guard_pushes_a_path_out_of_contact(model: SpaceRobotModel) -> None:
    """Loops that fold the arm into the base are pushed out until every segment keeps the guard's
    clearance, on the robot's own geometry; a path already clear is left as it is."""
    collision = CollisionModel(model)
    scenario = paper_scenarios().ptp
    base = np.linspace(scenario.q_start, scenario.q_start, len(TIMES))
    window = np.sin(np.pi * TIMES / TIMES[-1])[:, None]
    into_base = window * np.array([0.0, 1.5, 0.0, 2.0, 0.0, 0.0, 0.0])
    assert segment_clearances(collision, base + into_base).min() < 0.0
    guarded = guarded_knots(collision, base, into_base, 0.02)
    assert segment_clearances(collision, guarded).min() >= 0.02
    assert np.abs(guarded - base).max() > 0.3  # pushed out, not dropped
    small = 0.05 * window * np.ones(7)
    np.testing.assert_array_equal(guarded_knots(collision, base, small, 0.02), base + small)


def test_a_generator_file_is_a_policy_of_the_ptp_env(tmp_path: Path) -> None:
    """``generator:<file>`` is tracked through the PTP env by the one evaluator: a generator of no
    loops is the three-phase path, so it reaches the goal and turns the base as the paper's PTP
    does; another task's env refuses it."""
    starts, goals = _episodes(3, seed=7)
    times = np.linspace(0.0, 25.0, 26)
    fit_generator(starts, goals, np.zeros((3, len(times), 7)), times, about={"settle_gain": 8.0}).save(
        tmp_path / "g.npz"
    )
    env = gym.make("rn_gym/PTP-v1")
    try:
        policy = resolve_policy(f"generator:{tmp_path / 'g.npz'}", "rn_gym/PTP-v1").build(env)
        generated = evaluate(policy, env, 1, EVALUATION_SEED, {"scenario": RANDOM_SCENARIO}).episodes[0]
        three_phase = ControllerPolicy.for_env("three_phase", env)
        reference = evaluate(three_phase, env, 1, EVALUATION_SEED, {"scenario": RANDOM_SCENARIO}).episodes[0]
    finally:
        env.close()
    assert generated.success and not generated.collision
    assert generated.peak_base_deviation_deg == pytest.approx(reference.peak_base_deviation_deg, rel=0.1)
    with pytest.raises(ValueError, match="plans PTP motions, not inspect"):
        resolve_policy(f"generator:{tmp_path / 'g.npz'}", "rn_gym/Inspect-v1")


RESULTS = Path(__file__).resolve().parents[3] / "docs" / "results" / "optimized_ptp"


def test_the_shipped_generator_is_the_studys_best_and_meets_the_learned_bound_on_the_test_episodes() -> None:
    """``pretrained:ptp`` is the generator study's best, and its committed test-episode rows (scored
    beside the planner by ``rn-gym ptp-study episodes --policy generator:...``) meet the project's
    bound for a learned PTP policy: success, the planner's mean peak within the bound."""
    shipped, kept = pretrained_file("ptp"), RESULTS / "agent" / "generator" / "generator.npz"
    assert shipped.read_bytes() == kept.read_bytes()
    with (RESULTS / "episodes" / "test_episodes.csv").open() as file:
        rows = list(csv.DictReader(file))
    learned = [r for r in rows if r["controller"].startswith("generator:")]
    planner = [r for r in rows if r["controller"] == "optimized_ptp"]
    assert len(learned) == len(planner) == 50
    assert np.mean([r["success"] == "True" for r in learned]) >= LEARNED_PTP_MIN_SUCCESS
    mean_peak = [np.mean([float(r["peak_base_deviation_deg"]) for r in own]) for own in (learned, planner)]
    assert mean_peak[0] <= LEARNED_PTP_TO_OPTIMIZED_MAX * mean_peak[1]
