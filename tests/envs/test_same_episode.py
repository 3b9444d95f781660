"""Same episode, same numbers, whatever ran before: a perturbed episode (``model_error``) after
other envs, robots and rebuilds in the process is the episode a fresh process runs, bit for bit."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np

import rn_gym  # noqa: F401 - registers the envs
from rn_gym.envs.model_error import perturbed_robot
from rn_gym.physics.params import DEFAULT_ROBOT
from rn_gym.physics.simulator import FreeFloatingSimulator
from tests.physics.test_model import pybullet_joint_space_inertia

ENV_ID, KWARGS, SEED, STEPS = "rn_gym/Inspect-v1", {"model_error": 0.2, "action_mode": "null_space"}, 7, 40

ROOT = Path(__file__).resolve().parents[2]


def _episode(env: gym.Env, seed: int, steps: int) -> np.ndarray:
    """The observations of an episode of ``env`` under fixed random actions."""
    actions = np.random.default_rng(0).uniform(-1, 1, (steps, *env.action_space.shape)).astype(np.float32)
    return np.array([env.reset(seed=seed)[0], *(env.step(action)[0] for action in actions)])


def episode_bytes() -> bytes:
    """The episode under test, in a new env: what the fresh process writes."""
    with gym.make(ENV_ID, **KWARGS) as env:
        return _episode(env, SEED, STEPS).tobytes()


def _other_work() -> None:
    """Other envs, another robot, other perturbed episodes: what a process runs before."""
    for env_id, kwargs in (
        ("rn_gym/Deploy-v1", {"model_error": 0.3}),
        ("rn_gym/PTP-v1", {"robot": {"base": {"mass": 5000.0}}}),
        (ENV_ID, {"model_error": 0.2}),
    ):
        with gym.make(env_id, **kwargs) as env:
            for seed in (1, 2, 3):
                _episode(env, seed, 5)


def test_a_perturbed_episode_is_the_same_after_other_work_as_in_a_fresh_process() -> None:
    """Measured before the fix: 5 of 12 such rounds drifted (from the 4th digit on)."""
    code = (
        "import sys; from tests.envs.test_same_episode import episode_bytes; sys.stdout.buffer.write(episode_bytes())"
    )
    fresh = subprocess.run([sys.executable, "-c", code], capture_output=True, check=True, timeout=120, cwd=ROOT).stdout
    for _ in range(6):
        _other_work()
        with gym.make(ENV_ID, **KWARGS) as env:
            for seed in (1, 2, 3):  # other robots rebuilt in this env's world first
                _episode(env, seed, 20)
            assert _episode(env, SEED, STEPS).tobytes() == fresh


def test_a_rebuilt_robot_gets_its_own_mass_matrix() -> None:
    """pybullet keys ``calculateMassMatrix``'s inverse-dynamics tree on the body's address: a
    robot rebuilt where another lived must not be served the other's (measured: from about the
    30th rebuild on, most were, until each rebuild got a world of its own); nor may the servo's
    own H*."""
    rng = np.random.default_rng(1)
    with FreeFloatingSimulator(DEFAULT_ROBOT, 240.0) as sim:
        for _ in range(60):
            params = perturbed_robot(DEFAULT_ROBOT, 0.2, rng)
            sim.rebuild(params)
            with FreeFloatingSimulator(params, 240.0) as fresh:
                np.testing.assert_array_equal(pybullet_joint_space_inertia(sim), pybullet_joint_space_inertia(fresh))
                np.testing.assert_array_equal(sim.joint_space_inertia(), fresh.joint_space_inertia())
