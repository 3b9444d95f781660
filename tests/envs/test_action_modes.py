"""The action modes as objects: the residual mode adds the action to the expert it is given, and
the env docstrings' shared sections are all filled."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import rn_gym
from rn_gym.baselines import ControlInput, Controller
from rn_gym.envs import InspectEnv
from rn_gym.envs.action_modes import ACTION_MODES, Actuation, ResidualMode
from rn_gym.envs.docstrings import fill_shared_sections
from rn_gym.envs.paper_tasks.inspect import InspectTask

EXPERT_RATES = np.array([0.3, -2.0, 0.1, 0.0, 0.5, -0.4, 0.2])  # rad/s: joint 2 beyond its limit


class ConstantRates(Controller):
    """An expert that asks the same rates at every step."""

    name, task = "constant", "inspect"

    def command(self, inp: ControlInput) -> np.ndarray:
        return EXPERT_RATES


def test_the_residual_mode_adds_the_action_to_the_expert_it_is_given() -> None:
    with gym.make(rn_gym.ENV_IDS[0]) as env:
        env.reset(seed=0)
        unwrapped = env.unwrapped
        actuation = Actuation(unwrapped.model, unwrapped.task, unwrapped.sim.velocity_limit, unwrapped.control_dt)
        mode = ResidualMode(actuation, 0.2, lambda: ConstantRates(unwrapped.model))
        state = unwrapped.robot_state
        mode.begin(state)
        action = np.linspace(-1.0, 1.0, 7)
        limit = unwrapped.sim.velocity_limit
        expected = 0.2 * (action * limit) + np.clip(EXPERT_RATES / limit, -1.0, 1.0) * limit
        np.testing.assert_array_equal(mode.command(action, state), expected)


def test_every_action_mode_is_named_as_the_env_argument() -> None:
    for name, mode in ACTION_MODES.items():
        with gym.make(rn_gym.ENV_IDS[0], action_mode=name) as env:
            assert type(env.unwrapped._action_mode) is mode and env.unwrapped.action_mode == name


def test_an_unknown_docstring_placeholder_fails() -> None:
    assert "%" not in (InspectEnv.__doc__ or "")
    with pytest.raises(ValueError, match="%OBSERVATIONS%"):
        fill_shared_sections("%OBSERVATIONS%", InspectTask, 20.0, (0.2, 0.01))
