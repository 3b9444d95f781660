"""The screens that accept or turn down a random episode's draws: PTP's lazily integrated fold
screen against its whole-fold definition, draw by draw."""

from __future__ import annotations

from collections.abc import Callable, Iterator

import gymnasium as gym
import numpy as np
import pytest

from rn_gym.control.planning.joint_paths import FOLD_Q4, FoldIntegration, reactionless_fold
from rn_gym.control.reaction_null_space import FOLD_SPLIT
from rn_gym.control.scenarios import paper_scenarios
from rn_gym.envs.paper_tasks.ptp import FOLD_SCREEN_STEP_S, MIN_SIGMA_FOLD, SPREAD_DEG, PTPTask
from rn_gym.envs.paper_tasks.task import jittered
from rn_gym.physics.params import ARM_JOINTS


def whole_fold_is_clear(task: PTPTask, q: np.ndarray, is_clear: Callable[[np.ndarray], bool]) -> bool:
    """The screen's definition: the whole fold integrated, then every sample checked."""
    fold = reactionless_fold(task.model, q, FOLD_Q4, task.duration / 3, step=FOLD_SCREEN_STEP_S)
    dependent = list(FOLD_SPLIT.dependent)
    return all(
        np.linalg.svd(task.model.interference_inertia(q_k)[1][:, dependent], compute_uv=False)[-1] >= MIN_SIGMA_FOLD
        and is_clear(q_k)
        for q_k in fold.q
    )


@pytest.fixture(scope="module")
def ptp_env() -> Iterator[gym.Env]:
    with gym.make("rn_gym/PTP-v1") as env:
        env.reset(seed=0)
        yield env


def test_the_fold_integrated_sample_by_sample_is_the_whole_fold_with_its_coupling(ptp_env: gym.Env) -> None:
    model, q = ptp_env.unwrapped.model, paper_scenarios().ptp.q_start
    whole = reactionless_fold(model, q, FOLD_Q4, 10.0, step=FOLD_SCREEN_STEP_S)
    lazy = FoldIntegration(model, q, FOLD_Q4, 10.0, step=FOLD_SCREEN_STEP_S)
    for k in range(len(whole.t)):
        lazy.advance(k + 1)
        assert lazy.samples == k + 1
        np.testing.assert_array_equal(lazy.q[k], whole.q[k])
        np.testing.assert_array_equal(lazy.qdot[k], whole.qdot[k])
        np.testing.assert_array_equal(lazy.m_wm[k], model.interference_inertia(whole.q[k])[1])


def test_the_ptp_screen_takes_and_turns_down_the_draws_its_definition_does(ptp_env: gym.Env) -> None:
    """60 draws of the random starts' distribution, some taken and some turned down, each judged
    by the lazy screen as by the whole fold."""
    task, rng = ptp_env.unwrapped.task, np.random.default_rng(7)
    is_clear = ptp_env.unwrapped._is_clear
    verdicts = []
    for _ in range(60):
        q = jittered(paper_scenarios().ptp.q_start, rng, SPREAD_DEG, ARM_JOINTS)
        verdicts.append(task.fold_is_clear(q, is_clear))
        assert verdicts[-1] == whole_fold_is_clear(task, q, is_clear)
    assert 0 < sum(verdicts) < len(verdicts)
