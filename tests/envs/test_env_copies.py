"""Env copies are refused: ``deepcopy`` and ``pickle`` of an env and of the wrappers ``gym.make``
puts around it, ``copy`` of the env, and each of them of its simulator raise ``TypeError`` naming the way to a second
env, and the original is left as it was, connected, stepping as it would have."""

from __future__ import annotations

import copy
import gc
import pickle
from collections.abc import Callable

import gymnasium as gym
import numpy as np
import pytest

import rn_gym  # noqa: F401 - registers the envs

COPIES: dict[str, Callable[[object], object]] = {
    "copy": copy.copy,
    "deepcopy": copy.deepcopy,
    "pickle": lambda env: pickle.loads(pickle.dumps(env)),
}


def _rollout(env: gym.Env, steps: int) -> np.ndarray:
    actions = np.random.default_rng(0).uniform(-1, 1, (steps, *env.action_space.shape)).astype(np.float32)
    return np.array([env.step(action)[0] for action in actions])


@pytest.mark.parametrize(
    ("how", "wrapped"),
    # a shallow copy of a wrapper shares the env, as Python's shallow copies do: not a copy of it
    [("deepcopy", True), ("pickle", True), *((how, False) for how in COPIES)],
)
def test_a_copy_is_refused_and_the_original_goes_on_untouched(how: str, wrapped: bool) -> None:
    kwargs = {"model_error": 0.1}
    with gym.make("rn_gym/Inspect-v1", **kwargs) as env, gym.make("rn_gym/Inspect-v1", **kwargs) as twin:
        env.reset(seed=3)
        twin.reset(seed=3)
        _rollout(env, 2)
        _rollout(twin, 2)
        target = env if wrapped else env.unwrapped
        with pytest.raises(TypeError, match=r"gym\.make\(env\.spec\)"):
            COPIES[how](target)
        gc.collect()  # a half-made copy dropped must not disconnect the original
        assert env.unwrapped.sim.client.isConnected()
        np.testing.assert_array_equal(_rollout(env, 3), _rollout(twin, 3))


@pytest.mark.parametrize("how", list(COPIES))
def test_a_simulator_copy_is_refused(how: str) -> None:
    with gym.make("rn_gym/Inspect-v1") as env:
        with pytest.raises(TypeError, match="cannot be copied or pickled"):
            COPIES[how](env.unwrapped.sim)
        gc.collect()
        assert env.unwrapped.sim.client.isConnected()


def test_the_way_named_makes_an_env_that_runs_the_same_episode() -> None:
    with gym.make("rn_gym/Inspect-v1", model_error=0.1) as env, gym.make(env.spec) as other:
        first = np.array([env.reset(seed=5)[0], *_rollout(env, 3)])
        second = np.array([other.reset(seed=5)[0], *_rollout(other, 3)])
    np.testing.assert_array_equal(first, second)
