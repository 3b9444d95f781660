"""The generator fitted on the planner's cost: the mean cost's gradient is the cost's, chained
through the generator's linear map, the fit lowers the cost it is given, and the study refits
its best regression on the cost."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from rn_gym.agents.plan_generator.amortized import MeanPathCost, TrainingEpisodes, fit_on_cost, training_episodes
from rn_gym.agents.plan_generator.generator import FEATURES, fit_generator, three_phase_at
from rn_gym.agents.plan_generator.study import (
    COST_MARGINS_M,
    GUARD_M,
    RIDGES,
    Variant,
    best_row,
    regression_variants,
    unguarded_and_cost_variants,
)
from rn_gym.control.planning.path_optimization import PathCost
from rn_gym.control.scenarios import paper_scenarios
from rn_gym.envs.choices import RANDOM_SCENARIO
from rn_gym.physics.model import SpaceRobotModel
from rn_gym.physics.params import ARM_JOINTS

TIMES = np.linspace(0.0, 20.0, 11)
COST = PathCost(margin=0.05, beta=3.0, smoothness_weight=3.0)


@pytest.fixture(scope="module")
def model() -> SpaceRobotModel:
    return SpaceRobotModel()


@pytest.fixture(scope="module")
def episodes(model: SpaceRobotModel) -> TrainingEpisodes:
    """Three episodes near the paper's PTP case, with their three-phase paths."""
    scenario, rng = paper_scenarios().ptp, np.random.default_rng(0)
    jitter = np.zeros((2, 3, 7))
    jitter[..., list(ARM_JOINTS)] = rng.uniform(-0.1, 0.1, (2, 3, len(ARM_JOINTS)))
    starts, goals = scenario.q_start + jitter[0], scenario.q_goal + jitter[1]
    paths = np.array([three_phase_at(model, a, b, TIMES) for a, b in zip(starts, goals, strict=True)])
    return TrainingEpisodes(np.arange(3), starts, goals, paths)


def _start(episodes: TrainingEpisodes) -> np.ndarray:
    """A generator of small loops on joints 1 and 2, fitted on the episodes."""
    window = np.sin(np.pi * TIMES / TIMES[-1])
    loops = np.zeros((3, len(TIMES), 7))
    loops[:, :, 0], loops[:, :, 1] = 0.2 * np.sin(2 * np.pi * TIMES / TIMES[-1]) * window, 0.2 * window
    return fit_generator(episodes.q_starts, episodes.q_goals, loops, TIMES, ridge=1.0)


def test_the_mean_cost_gradient_matches_finite_differences(model: SpaceRobotModel, episodes: TrainingEpisodes) -> None:
    generator = _start(episodes)
    mean_cost = MeanPathCost(generator, episodes, model, COST)
    flat = np.vstack([generator.mean_loops[None], generator.weights]).ravel()
    value, grad = mean_cost(flat)
    direction = np.random.default_rng(1).normal(size=flat.size) * 1e-2
    h = 1e-4
    finite = (mean_cost(flat + h * direction)[0] - mean_cost(flat - h * direction)[0]) / (2 * h)
    assert value > 0.0
    assert grad @ direction == pytest.approx(finite, rel=1e-4)


def test_the_fit_lowers_the_mean_cost_and_keeps_the_map(model: SpaceRobotModel, episodes: TrainingEpisodes) -> None:
    generator = _start(episodes)
    fitted, history = fit_on_cost(generator, episodes, model, COST, iterations=5, about={"fitted": "cost"})
    assert history[-1] < history[0]
    assert fitted.about == {**generator.about, "fitted": "cost"}
    assert np.array_equal(fitted.center, generator.center) and fitted.weights.shape == generator.weights.shape
    mean_cost = MeanPathCost(generator, episodes, model, COST)
    assert mean_cost(np.vstack([fitted.mean_loops[None], fitted.weights]).ravel())[0] == pytest.approx(history[-1])


def test_the_study_refits_its_best_regression_on_the_cost_and_keeps_the_best() -> None:
    regressions = regression_variants(100)
    assert len(regressions) == len(FEATURES) * len(RIDGES) and all(v.guard_m == GUARD_M for v in regressions)
    scored = [
        {"kind": v.kind, "ridge": v.ridge, "plans": v.size, "guard_m": v.guard_m, "cost_margin_m": None,
         "success": 1.0, "mean_peak_deg": 2.0 + abs(np.log10(v.ridge) - (v.kind == "linear"))}
        for v in regressions
    ]  # fmt: skip
    later = unguarded_and_cost_variants(scored)
    assert later[0] == Variant("linear", 10.0, 100, guard_m=None)  # the best regression, unguarded
    refits = [(v.kind, v.ridge, v.cost_margin_m) for v in later[1:]]
    best_of_each = (("linear", 10.0), ("quadratic", 1.0))
    assert refits == [(kind, ridge, margin) for kind, ridge in best_of_each for margin in COST_MARGINS_M]
    assert len({v.name for v in regressions + later}) == len(regressions) + len(later)
    rows = [
        {"success": 0.9, "mean_peak_deg": 1.5, "name": "a"},
        {"success": 1.0, "mean_peak_deg": 2.0, "name": "b"},
        {"success": 1.0, "mean_peak_deg": 1.8, "name": "c"},
    ]
    assert best_row(rows)["name"] == "c"  # the most successes, then the least mean peak


def test_training_episodes_are_the_envs_with_their_three_phase_paths() -> None:
    """Training episodes need no plan: the env's start and goal, and the three-phase path between."""
    episodes = training_episodes(2, 3_000_000, TIMES)
    env = gym.make("rn_gym/PTP-v1")
    try:
        env.reset(seed=3_000_001, options={"scenario": RANDOM_SCENARIO})
        goal = env.unwrapped.task.q_goal  # type: ignore[attr-defined]
    finally:
        env.close()
    assert list(episodes.seeds) == [3_000_000, 3_000_001] and episodes.three_phase.shape == (2, len(TIMES), 7)
    np.testing.assert_allclose(episodes.q_goals[1], goal, atol=1e-6)  # decoded from the observation
    np.testing.assert_array_equal(episodes.three_phase[:, 0], episodes.q_starts)
    np.testing.assert_array_equal(episodes.three_phase[:, -1], episodes.q_goals)
    joined = episodes.first(1).joined(episodes)
    assert list(joined.seeds) == [3_000_000, 3_000_000, 3_000_001] and len(joined.three_phase) == 3
