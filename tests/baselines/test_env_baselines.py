"""The analytic controllers acting through the envs at their defaults (240 Hz physics, 20 Hz
control), scored by the envs' own success table, by SB3's evaluate_policy and by ours."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3.common.evaluation import evaluate_policy
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.vec_env import DummyVecEnv

import rn_gym
from rn_gym.agents.scoring.model_error_comparison import markdown_table, model_error_study
from rn_gym.baselines import CONTROLLERS, controllers_for, expert_for
from rn_gym.control.references import AttitudeReference, GoalReference
from rn_gym.control.scenarios import paper_scenarios
from rn_gym.envs import task_of
from rn_gym.envs.paper_tasks.task import SUCCESS_ERROR_DEG
from rn_gym.evaluation.episodes import EpisodeMetrics, evaluate, run_policy_episode
from rn_gym.evaluation.paper.scenario_runner import common_metrics, run_scenario
from rn_gym.evaluation.paper_bounds import (
    CONVENTIONAL_MIN_PEAK_DEG,
    PER_AXIS_MIN_DEG,
    REACTIONLESS_PEAK_DEG,
    THREE_PHASE_PER_AXIS_MAX,
    THREE_PHASE_TO_INTERPOLATION_MAX,
)
from rn_gym.physics.model import SpaceRobotModel
from rn_gym.physics.simulator import FreeFloatingSimulator
from rn_gym.policies import ControllerPolicy
from tests.readme_blocks import check_block

PAPER = {"scenario": "paper"}
ENV_OF_CONTROLLER = {name: env_id for env_id in rn_gym.ENV_IDS for name in controllers_for(task_of(env_id))}
EXPERTS = [(env_id, expert_for(task_of(env_id))) for env_id in rn_gym.ENV_IDS]


def paper_episode(env_id: str, controller: str) -> EpisodeMetrics:
    with gym.make(env_id) as env:
        return run_policy_episode(ControllerPolicy.for_env(controller, env), env, 0, PAPER)


@pytest.fixture(scope="module")
def paper_runs() -> dict[str, EpisodeMetrics]:
    return {name: paper_episode(env_id, name) for name, env_id in ENV_OF_CONTROLLER.items()}


@pytest.fixture(scope="module")
def scenario_runner_figures() -> dict[str, float]:
    """The conventional controllers' figures from the scenario runner of ``rn-gym reproduce``, at
    its own settings (1 kHz physics, 100 Hz control)."""
    model, scenarios = SpaceRobotModel.default(), paper_scenarios()
    inspect, ptp = scenarios.inspect, scenarios.ptp
    with FreeFloatingSimulator(physics_hz=1000.0) as sim:
        sim.reset(inspect.q_start)
        reference = AttitudeReference(sim.tool_pose()[1], inspect.axis_base, inspect.angle, inspect.duration)
        conventional = run_scenario(
            sim, CONTROLLERS["conventional"](model), reference, inspect.q_start, inspect.duration
        )
        interpolation = run_scenario(
            sim, CONTROLLERS["joint_interpolation"](model), GoalReference(ptp.q_goal), ptp.q_start, ptp.duration
        )
    return {
        "conventional": common_metrics(conventional)["peak_base_deviation_deg"],
        "joint_interpolation": common_metrics(interpolation)["peak_base_deviation_deg"],
    }


@pytest.mark.parametrize("name", ["rns_inspection", "rns_deploy"])
def test_reactionless_controllers_keep_the_base_within_the_bound(paper_runs: dict, name: str) -> None:
    run = paper_runs[name]
    assert run.success and not run.collision
    assert run.peak_base_deviation_deg <= REACTIONLESS_PEAK_DEG
    assert max(run.peak_base_deviation_deg_xyz) <= REACTIONLESS_PEAK_DEG


def test_extended_jacobian_succeeds_on_the_paper_case(paper_runs: dict) -> None:
    assert paper_runs["extended_jacobian"].success


def test_three_phase_ptp_meets_the_ratios(paper_runs: dict) -> None:
    three_phase, interpolation = paper_runs["three_phase"], paper_runs["joint_interpolation"]
    assert three_phase.success and interpolation.success
    assert three_phase.final_task_error <= SUCCESS_ERROR_DEG
    ratio = three_phase.peak_base_deviation_deg / interpolation.peak_base_deviation_deg
    assert ratio <= THREE_PHASE_TO_INTERPOLATION_MAX
    compared = 0
    for ours, theirs in zip(
        three_phase.peak_base_deviation_deg_xyz, interpolation.peak_base_deviation_deg_xyz, strict=True
    ):
        if theirs > PER_AXIS_MIN_DEG:
            assert ours <= THREE_PHASE_PER_AXIS_MAX * theirs
            compared += 1
    assert compared >= 1


@pytest.mark.parametrize("name", ["conventional", "joint_interpolation"])
def test_conventional_controllers_match_the_scenario_runner(
    paper_runs: dict, scenario_runner_figures: dict, name: str
) -> None:
    assert paper_runs[name].peak_base_deviation_deg == pytest.approx(scenario_runner_figures[name], rel=0.10)


def test_conventional_inspection_fails_the_attitude_gate(paper_runs: dict) -> None:
    run = paper_runs["conventional"]
    assert run.final_task_error <= SUCCESS_ERROR_DEG and run.peak_base_deviation_deg > CONVENTIONAL_MIN_PEAK_DEG
    assert not run.success


def test_sb3_evaluate_policy_scores_a_controller_as_our_evaluator_does() -> None:
    """SB3's evaluate_policy on two envs seeded 7 and 8 (one episode each) gives the returns and
    lengths of our evaluator's episodes seeded 7 and 8."""
    vec = DummyVecEnv([lambda: Monitor(gym.make("rn_gym/Inspect-v1"))] * 2)
    try:
        vec.seed(7)
        rewards, lengths = evaluate_policy(
            ControllerPolicy.for_env("rns_inspection", vec), vec, n_eval_episodes=2, return_episode_rewards=True
        )
    finally:
        vec.close()
    with gym.make("rn_gym/Inspect-v1") as env:
        ours = evaluate(ControllerPolicy.for_env("rns_inspection", env), env, 2, seed=7)
    assert rewards == pytest.approx([e.episode_return for e in ours.episodes], abs=5e-7)  # Monitor rounds to 1e-6
    assert lengths == [e.length for e in ours.episodes]


def test_policy_refuses_bad_observations_and_unknown_controllers() -> None:
    with gym.make("rn_gym/Deploy-v1") as env:
        policy = ControllerPolicy.for_env("rns_deploy", env)
        with pytest.raises(ValueError, match="observation"):
            policy.predict(np.zeros(34, np.float32))
        with pytest.raises(ValueError, match="unknown controller"):
            ControllerPolicy.for_env("pid", env)
        with pytest.raises(ValueError, match="serves the inspect task, not deploy"):
            ControllerPolicy.for_env("rns_inspection", env)


def test_evaluate_refuses_zero_episodes() -> None:
    with gym.make("rn_gym/Deploy-v1") as env, pytest.raises(ValueError, match="n_episodes"):
        evaluate(ControllerPolicy.for_env("rns_deploy", env), env, 0)


@pytest.mark.parametrize(("env_id", "name"), EXPERTS)
def test_reactionless_controllers_succeed_on_random_episodes(env_id: str, name: str) -> None:
    """Each task's expert succeeds on every random episode: 20 on Inspect and Deploy, 10 on PTP
    (30 s episodes; the shipped-agents table has the experts on 50 test episodes)."""
    with gym.make(env_id) as env:
        result = evaluate(ControllerPolicy.for_env(name, env), env, 10 if name == "three_phase" else 20, seed=100)
    assert result.success_rate == 1.0


@pytest.fixture(scope="module")
def model_error_rows() -> list[dict]:
    """`rn-gym model-error` at its defaults (model_error 0.2, 20 perturbed robots)."""
    return model_error_study(model_error=0.2, n_episodes=20)


def test_readme_shows_the_model_error_study(model_error_rows: list[dict]) -> None:
    """Exactly: an episode's figures do not depend on what ran before it in the process
    (``tests/envs/test_same_episode.py``)."""
    check_block("model-error", markdown_table(model_error_rows), page="docs/site/model-error.md")


def test_model_error_multiplies_the_reactionless_base_deviation(model_error_rows: list[dict]) -> None:
    """The nominal reactionless controllers leave a reaction at the integrator's level; the
    model's errors leave one at the level of the mismatch, 20x and more (the README's column)."""
    growth = {
        row["controller"]: row["mean_peak_base_deviation_deg"] / row["nominal_peak_base_deviation_deg"]
        for row in model_error_rows
    }
    assert all(growth[name] >= 20.0 for name in ("rns_inspection", "extended_jacobian", "rns_deploy"))
    assert all(growth[name] <= 1.1 for name in ("conventional", "three_phase", "joint_interpolation"))
