"""The Gymnasium environments: registration, API checks, spaces, reward and info, seeding,
model error, termination, bad input, action modes, rendering and resources."""

from __future__ import annotations

import gc
import os
import subprocess
import sys
import tempfile
import warnings
from pathlib import Path

import gymnasium as gym
import numpy as np
import psutil
import pybullet as p
import pytest
from gymnasium.utils.env_checker import check_env as gym_check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env
from stable_baselines3.common.vec_env import SubprocVecEnv

import rn_gym
from rn_gym.envs import InspectEnv
from rn_gym.envs.model_error import perturbed_robot
from rn_gym.physics.params import DEFAULT_ROBOT, satisfies_triangle_inequality

SIZES = {"rn_gym/Inspect-v1": (34, 7, 200), "rn_gym/Deploy-v1": (29, 4, 600), "rn_gym/PTP-v1": (35, 7, 600)}
INFO_KEYS = {
    "is_success",
    "base_deviation_deg",
    "base_deviation_deg_xyz",
    "peak_base_deviation_deg",
    "collision",
    "reward_task",
    "reward_attitude",
    "reward_action",
}
PAPER = {"scenario": "paper"}


@pytest.fixture(params=rn_gym.ENV_IDS)
def env_id(request: pytest.FixtureRequest) -> str:
    return request.param


def rollout(env: gym.Env, seed: int, n_steps: int, action_seed: int = 0) -> list[tuple[np.ndarray, float, dict]]:
    """Observations, rewards and infos of random actions from ``reset(seed=seed)``, stopping at the end."""
    obs, info = env.reset(seed=seed)
    rng = np.random.default_rng(action_seed)
    out = [(obs, 0.0, info)]
    for _ in range(n_steps):
        obs, reward, terminated, truncated, info = env.step(rng.uniform(-0.3, 0.3, env.action_space.shape))
        out.append((obs, reward, info))
        if terminated or truncated:
            break
    return out


def test_registration_lists_the_three_envs() -> None:
    assert rn_gym.ENV_IDS == ["rn_gym/Inspect-v1", "rn_gym/Deploy-v1", "rn_gym/PTP-v1"]
    assert all(gym.spec(env_id).max_episode_steps is None for env_id in rn_gym.ENV_IDS)


TASK_SECONDS = {"rn_gym/Inspect-v1": 10.0, "rn_gym/Deploy-v1": 30.0, "rn_gym/PTP-v1": 30.0}  # the paper's durations


@pytest.mark.parametrize("control_hz", [10, 20, 40, 60])
def test_an_episode_lasts_the_task_duration_at_any_control_rate(env_id: str, control_hz: int) -> None:
    """Held still, every env runs one full task duration and truncates there, at any rate."""
    with gym.make(env_id, control_hz=control_hz) as env:
        env.reset(seed=0)
        steps, done, zero = 0, False, np.zeros(env.action_space.shape, np.float32)
        while not done:
            _, _, terminated, truncated, info = env.step(zero)
            steps += 1
            done = terminated or truncated
    assert truncated and not terminated and not info["collision"]
    assert steps == round(TASK_SECONDS[env_id] * control_hz)


def test_max_episode_steps_passed_to_make_is_honoured(env_id: str) -> None:
    with gym.make(env_id, max_episode_steps=5) as env:
        env.reset(seed=0)
        ends = [env.step(np.zeros(env.action_space.shape, np.float32))[3] for _ in range(5)]
    assert ends == [False] * 4 + [True]


def test_make_with_module_prefix_needs_no_import() -> None:
    code = "import gymnasium as gym; env = gym.make('rn_gym:rn_gym/Inspect-v1'); env.reset(seed=0); env.close()"
    subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, timeout=120)


def test_gymnasium_and_sb3_checkers_pass(env_id: str) -> None:
    with gym.make(env_id, render_mode="rgb_array", width=64, height=48) as env, warnings.catch_warnings():
        warnings.simplefilter("error")  # a checker's warning fails the test
        gym_check_env(env.unwrapped)
        sb3_check_env(env.unwrapped, warn=True)


def test_spaces(env_id: str) -> None:
    n_obs, n_act, _ = SIZES[env_id]
    with gym.make(env_id) as env:
        assert env.observation_space.shape == (n_obs,) and env.observation_space.dtype == np.float32
        assert env.action_space.shape == (n_act,) and env.action_space.dtype == np.float32
        assert np.all(env.action_space.low == -1) and np.all(env.action_space.high == 1)
        assert np.all(np.isfinite(env.observation_space.high))
        assert env.unwrapped.layout.size == n_obs


def test_reward_terms_sum_exactly_and_info_keys_never_change(env_id: str) -> None:
    with gym.make(env_id) as env:
        steps = rollout(env, seed=3, n_steps=60)
        error_key = env.unwrapped.task.error_key
    keys = INFO_KEYS | {error_key}
    for obs, reward, info in steps:
        assert set(info) == keys
        assert info["reward_task"] + info["reward_attitude"] + info["reward_action"] == reward
        assert np.shape(info["base_deviation_deg_xyz"]) == (3,)
        assert obs.dtype == np.float32
    assert steps[0][2]["reward_task"] == 0.0
    assert any(reward != 0.0 for _, reward, _ in steps[1:])


@pytest.mark.parametrize("model_error", [0.0, 0.2])
def test_same_seed_same_trajectory(env_id: str, model_error: float) -> None:
    with gym.make(env_id, model_error=model_error) as env_a, gym.make(env_id, model_error=model_error) as env_b:
        first, second = rollout(env_a, 11, 40), rollout(env_b, 11, 40)
        other = rollout(env_b, 12, 40)
    assert len(first) == len(second)
    for (obs_a, reward_a, _), (obs_b, reward_b, _) in zip(first, second, strict=True):
        np.testing.assert_array_equal(obs_a, obs_b)
        assert reward_a == reward_b
    assert not np.array_equal(first[0][0], other[0][0])


def test_reset_without_seed_does_not_reseed() -> None:
    with gym.make("rn_gym/PTP-v1", model_error=0.2) as env:
        starts = [env.reset(seed=5)[0], env.reset()[0], env.reset()[0]]
        robots = env.unwrapped.sim.params
        again = [env.reset(seed=5)[0], env.reset()[0], env.reset()[0]]
        assert env.unwrapped.sim.params == robots
    assert not np.array_equal(starts[1], starts[2])
    for a, b in zip(starts, again, strict=True):
        np.testing.assert_array_equal(a, b)


def test_model_error_perturbs_the_simulated_robot_only() -> None:
    with gym.make("rn_gym/Inspect-v1", model_error=0.2) as env:
        robots = []
        for seed in range(3):
            env.reset(seed=seed, options=PAPER)
            robots.append(env.unwrapped.sim.params)
        assert env.unwrapped.model.params == DEFAULT_ROBOT
    assert len(set(robots)) == 3 and DEFAULT_ROBOT not in robots
    for robot in robots:
        scale = [a.mass / b.mass for a, b in zip(robot.links, DEFAULT_ROBOT.links, strict=True)]
        assert all(0.8 <= s <= 1.2 for s in scale) and robot.joints == DEFAULT_ROBOT.joints


@pytest.mark.parametrize("model_error", [0.2, 0.5, 0.9])
def test_perturbed_inertias_satisfy_the_triangle_inequality(model_error: float) -> None:
    rng = np.random.default_rng(0)
    for _ in range(200):
        robot = perturbed_robot(DEFAULT_ROBOT, model_error, rng)
        for link in (robot.base, *robot.links):
            assert link.mass > 0 and satisfies_triangle_inequality(link.inertia_diag)
            assert all(isinstance(x, float) for x in (link.mass, *link.inertia_diag, *link.com_xyz))


def test_model_error_leaves_no_temporary_urdf() -> None:
    before = set(Path(tempfile.gettempdir()).glob("rn_gym*"))
    with gym.make("rn_gym/Deploy-v1", model_error=0.3) as env:
        for seed in range(5):
            env.reset(seed=seed)
    assert set(Path(tempfile.gettempdir()).glob("rn_gym*")) == before


def test_subproc_vec_env_with_two_workers(env_id: str) -> None:
    vec = SubprocVecEnv([lambda: gym.make(f"rn_gym:{env_id}")] * 2)  # the workers import rn_gym
    try:
        vec.seed(0)
        obs = vec.reset()
        for _ in range(5):
            obs, rewards, _, infos = vec.step(np.stack([vec.action_space.sample() for _ in range(2)]))
        assert obs.shape == (2, SIZES[env_id][0]) and rewards.shape == (2,) and len(infos) == 2
    finally:
        vec.close()


def test_close_twice_is_harmless() -> None:
    env = gym.make("rn_gym/Inspect-v1")
    env.reset(seed=0)
    env.close()
    env.close()


def test_create_step_close_cycles_leak_no_connection_and_no_memory() -> None:
    process = psutil.Process(os.getpid())

    def cycle(i: int) -> int:
        env = gym.make(rn_gym.ENV_IDS[i % 3])
        env.reset(seed=i)
        env.step(env.action_space.sample())
        client_id = env.unwrapped.sim._cid
        env.close()
        assert not p.isConnected(client_id)
        return client_id

    for i in range(20):  # warm-up: caches, allocator pools
        cycle(i)
    gc.collect()
    rss_before, fds_before = process.memory_info().rss, process.num_fds()
    client_ids = {cycle(i) for i in range(200)}
    gc.collect()
    assert len(client_ids) <= 2  # pybullet hands freed client ids out again
    assert process.num_fds() <= fds_before
    assert process.memory_info().rss - rss_before < 20e6


def test_driving_into_the_base_is_detected_and_terminates() -> None:
    with gym.make("rn_gym/Deploy-v1") as env:
        env.reset(seed=0, options=PAPER)
        action = np.array([0.0, -0.5, 0.0, 0.0], np.float32)  # joint 2 folds the arm further onto the base
        for _ in range(40):
            _, _, terminated, truncated, info = env.step(action)
            if terminated or truncated:
                break
        assert terminated and info["collision"] and not info["is_success"]


def test_contact_of_a_pose_is_detected_without_stepping() -> None:
    with gym.make("rn_gym/Deploy-v1") as env:
        env.reset(seed=0, options=PAPER)
        sim = env.unwrapped.sim
        q, _ = sim.joint_states()
        q[1] -= 0.5
        sim.reset(q)
        assert sim.detect_contact()


def test_base_deviation_above_the_limit_terminates() -> None:
    with gym.make("rn_gym/PTP-v1", max_base_deviation_deg=0.5) as env:
        env.reset(seed=0, options=PAPER)
        for _ in range(100):
            _, _, terminated, _, info = env.step(np.array([1, 0, 0, 0, 0, 0, 0], np.float32))
            if terminated:
                break
        assert terminated and info["base_deviation_deg"] > 0.5 and not info["collision"]


def test_inspect_truncates_at_its_duration() -> None:
    with gym.make("rn_gym/Inspect-v1") as env:
        env.reset(seed=0, options=PAPER)
        zero = np.zeros(7, np.float32)
        ends = [env.step(zero)[2:4] for _ in range(200)]
    assert ends[-1] == (False, True) and not any(any(end) for end in ends[:-1])


def test_out_of_range_actions_are_clipped() -> None:
    with gym.make("rn_gym/PTP-v1") as env_a, gym.make("rn_gym/PTP-v1") as env_b:
        env_a.reset(seed=0)
        env_b.reset(seed=0)
        big = np.array([5, -5, 0.5, 3, -1, 0, 2], np.float32)
        obs_a = env_a.step(big)[0]
        obs_b = env_b.step(np.clip(big, -1, 1))[0]
    np.testing.assert_array_equal(obs_a, obs_b)


@pytest.mark.parametrize("action", [np.full(7, np.nan), np.full(7, np.inf), np.zeros(6), np.zeros((7, 1)), "fast"])
def test_bad_actions_raise_before_reaching_the_simulator(action: object) -> None:
    with gym.make("rn_gym/Inspect-v1") as env:
        env.reset(seed=0)
        q_before, _ = env.unwrapped.sim.joint_states()
        with pytest.raises(ValueError, match="action"):
            env.unwrapped.step(action)
        np.testing.assert_array_equal(env.unwrapped.sim.joint_states()[0], q_before)


@pytest.mark.parametrize(
    "options", [{"start": "paper"}, {"scenario": "papr"}, {"scenario": "paper", "seed": 1}, "paper"]
)
def test_bad_reset_options_raise(options: dict) -> None:
    with gym.make("rn_gym/Inspect-v1") as env, pytest.raises(ValueError, match="option"):
        env.reset(seed=0, options=options)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"physics_hz": 0.0}, "physics_hz must be a finite number > 0"),
        ({"physics_hz": -240.0}, "physics_hz must be a finite number > 0"),
        ({"control_hz": 0.0}, "control_hz must be a finite number > 0"),
        ({"control_hz": -20.0}, "control_hz must be a finite number > 0"),
        ({"control_hz": 7.0}, r"physics_hz \(240.0\) must be a whole multiple of control_hz \(7.0\)"),
        ({"physics_hz": 240.0, "control_hz": 480.0}, "must be a whole multiple of control_hz"),
        ({"physics_hz": float("nan")}, "physics_hz must be a finite number"),
        ({"task_weight": -1.0}, "task_weight must be a finite number >= 0"),
        ({"attitude_weight": -0.1}, "attitude_weight must be a finite number >= 0"),
        ({"action_weight": -0.01}, "action_weight must be a finite number >= 0"),
        ({"residual_scale": -0.2}, "residual_scale must be a finite number >= 0"),
        ({"max_base_deviation_deg": 0.0}, "max_base_deviation_deg must be a finite number > 0"),
        ({"max_base_deviation_deg": -1.0}, "max_base_deviation_deg must be a finite number > 0"),
        ({"model_error": -0.1}, "model_error must be a finite number >= 0"),
        ({"model_error": 1.0}, r"model_error must be in \[0, 1\)"),
        ({"action_mode": "torque"}, "action_mode must be one of"),
        ({"render_mode": "human"}, "render_mode must be one of"),
        ({"camera": "wrist"}, "camera must be one of"),
        ({"width": 0}, "width must be a finite number > 0"),
        ({"physics_hz": "240"}, "physics_hz must be a finite number, got '240'"),
        ({"task_weight": None}, "task_weight must be a finite number, got None"),
        ({"model_error": True}, "model_error must be a finite number, got True"),
        ({"robot": [1, 2]}, "robot must be a mapping"),
    ],
)
def test_bad_constructor_arguments_raise(kwargs: dict, match: str) -> None:
    """Each bad argument is refused with a message naming it (not just any ValueError)."""
    with pytest.raises(ValueError, match=match):
        InspectEnv(**kwargs)  # not gym.make: it wraps render_mode="human" itself


def test_null_space_actions_hardly_move_the_base() -> None:
    peaks = {}
    for mode in ("joint_velocity", "null_space"):
        with gym.make("rn_gym/Inspect-v1", action_mode=mode) as env:
            peaks[mode] = rollout(env, seed=0, n_steps=40)[-1][2]["peak_base_deviation_deg"]
    assert peaks["joint_velocity"] > 0.05 and peaks["null_space"] < 0.001 * peaks["joint_velocity"]


def test_residual_mode_with_zero_action_is_the_analytic_controller() -> None:
    with gym.make("rn_gym/Inspect-v1", action_mode="residual") as env:
        env.reset(seed=0, options=PAPER)
        for _ in range(200):
            _, _, _, truncated, info = env.step(np.zeros(7, np.float32))
    assert truncated and info["is_success"] and info["peak_base_deviation_deg"] < 0.005


@pytest.mark.parametrize("camera", ["external", "hand"])
def test_rgb_array_rendering_headless(camera: str) -> None:
    with gym.make("rn_gym/Inspect-v1", render_mode="rgb_array", camera=camera, width=64, height=48) as env:
        env.reset(seed=0, options=PAPER)
        image = env.render()
    assert image.shape == (48, 64, 3) and image.dtype == np.uint8 and image.std() > 1.0


def test_no_render_mode_renders_nothing() -> None:
    with gym.make("rn_gym/Inspect-v1") as env:
        env.reset(seed=0)
        assert env.unwrapped.render() is None


def test_crashing_never_pays_more_than_holding_still() -> None:
    """All reward terms are costs: a failure ending must not end them early, or agents learn to
    crash. It is charged as the task failed (full cost 1) for every remaining step."""
    runs = {}
    with gym.make("rn_gym/Deploy-v1") as env:
        for name, action in (("crash", [0.0, -0.5, 0.0, 0.0]), ("hold", [0.0, 0.0, 0.0, 0.0])):
            env.reset(seed=0, options=PAPER)
            episode_return, done, steps = 0.0, False, 0
            while not done:
                _, reward, terminated, truncated, info = env.step(np.array(action, np.float32))
                episode_return += reward
                steps += 1
                assert reward == info["reward_task"] + info["reward_attitude"] + info["reward_action"]
                done = terminated or truncated
            runs[name] = (episode_return, steps, info)
    crash_return, crash_steps, crash_info = runs["crash"]
    steps_per_episode = runs["hold"][1]  # holding still runs the whole episode
    assert steps_per_episode == 600 and crash_info["collision"] and not runs["hold"][2]["collision"]
    assert crash_info["reward_task"] <= -(steps_per_episode - crash_steps)
    assert crash_return < runs["hold"][0]
