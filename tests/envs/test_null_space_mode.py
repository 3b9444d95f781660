"""The ``null_space`` action mode: at every physics substep the action is re-projected into the
reaction null space of the env's analytic model at the measured configuration, and the arm takes
up the measured angular momentum, so random actions hardly turn the base; and they are executed
at full size, not damped.

The base figures are the peak deviation before the first contact over 20 episodes seeded 0..19,
each with its own seeded uniform random actions, over the first ``STEPS`` control steps of each
episode (3 s at 20 Hz), to keep this file fast: whole episodes (up to 600 steps) take minutes in
this mode. Measured over whole episodes the peaks also stay within these bounds (0.008, 0.009 and
0.025 deg for actions in [-1, 1], at most 0.008 deg in [-0.5, 0.5])."""

from __future__ import annotations

import functools
from contextlib import nullcontext
from unittest import mock

import gymnasium as gym
import numpy as np
import pytest

import rn_gym
import rn_gym.envs.action_modes as action_modes
from rn_gym.control.reaction_null_space import null_space_joint_rates, reaction_null_space_projector
from rn_gym.control.scenarios import paper_scenarios
from rn_gym.physics.model import SpaceRobotModel
from rn_gym.physics.params import ARM_JOINTS
from rn_gym.physics.simulator import FreeFloatingSimulator
from tests.readme_blocks import check_block

INSPECT, DEPLOY, PTP = rn_gym.ENV_IDS
STEPS = 60
EPISODES = 20
MIN_CONTACT_FREE_STEPS = 20  # shorter episodes (an early contact) are left out, and counted
MIN_EPISODES_KEPT = 10

BOUNDS_DEG = [  # (env, action range, model_error, bound on the peak base deviation)
    (INSPECT, 1.0, 0.0, 0.015),
    (DEPLOY, 1.0, 0.0, 0.015),
    (PTP, 1.0, 0.0, 0.04),
    (INSPECT, 0.5, 0.0, 0.01),
    (DEPLOY, 0.5, 0.0, 0.01),
    (PTP, 0.5, 0.0, 0.01),
    (INSPECT, 0.5, 0.2, 0.01),
]


def peak_before_contact(env: gym.Env, seed: int, amplitude: float) -> tuple[float, int]:
    """The peak base deviation (deg) over the contact-free steps of one episode of uniform random
    actions in [-amplitude, amplitude], and the number of those steps."""
    env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    peak, steps = 0.0, 0
    while steps < STEPS:
        action = rng.uniform(-amplitude, amplitude, env.action_space.shape).astype(np.float32)
        _, _, terminated, truncated, info = env.step(action)
        if info["collision"]:
            break
        peak, steps = max(peak, info["base_deviation_deg"]), steps + 1
        if terminated or truncated:
            break
    return peak, steps


@functools.cache
def worst_peak(
    env_id: str, amplitude: float, model_error: float = 0.0, absorb_momentum: bool = True
) -> tuple[float, int]:
    """The worst :func:`peak_before_contact` over the episodes kept, and how many were kept.
    ``absorb_momentum=False`` runs the mode with the projection alone, no momentum correction."""
    without_correction = functools.partial(null_space_joint_rates, absorb_momentum=False)
    patch = (
        nullcontext()
        if absorb_momentum
        else mock.patch.object(action_modes, "null_space_joint_rates", without_correction)
    )
    with patch, gym.make(env_id, action_mode="null_space", model_error=model_error) as env:
        runs = [peak_before_contact(env, seed, amplitude) for seed in range(EPISODES)]
    kept = [peak for peak, steps in runs if steps >= MIN_CONTACT_FREE_STEPS]
    return max(kept, default=np.inf), len(kept)


@pytest.mark.parametrize(("env_id", "amplitude", "model_error", "bound_deg"), BOUNDS_DEG)
def test_random_actions_hardly_turn_the_base(
    env_id: str, amplitude: float, model_error: float, bound_deg: float
) -> None:
    peak_deg, kept = worst_peak(env_id, amplitude, model_error)
    assert kept >= MIN_EPISODES_KEPT, f"only {kept} of {EPISODES} episodes ran {MIN_CONTACT_FREE_STEPS} steps"
    assert peak_deg <= bound_deg


def test_the_momentum_correction_is_what_keeps_the_base_still() -> None:
    """The projection alone, re-evaluated at every substep, leaves pybullet's momentum errors in
    the base: several times the deviation of the mode with the correction."""
    with_correction_deg, _ = worst_peak(INSPECT, 1.0)
    without_correction_deg, kept = worst_peak(INSPECT, 1.0, absorb_momentum=False)
    assert kept >= MIN_EPISODES_KEPT
    assert without_correction_deg > 3.0 * with_correction_deg


@pytest.mark.parametrize("actuated", [tuple(range(7)), ARM_JOINTS], ids=["all joints", "joints 1-4"])
def test_the_command_hands_the_measured_momentum_to_the_arm(actuated: tuple[int, ...]) -> None:
    """At a measured state with momentum, the command leaves a base rate of zero on the model;
    without the correction it is the bare projection, reactionless; joints not actuated stay 0."""
    model = SpaceRobotModel.default()
    rng = np.random.default_rng(0)
    q = paper_scenarios().deploy.q_stowed if len(actuated) == 4 else paper_scenarios().inspect.q_start
    qdot, w_base, rates = rng.uniform(-0.05, 0.05, 7), rng.uniform(-1e-3, 1e-3, 3), rng.uniform(-1, 1, len(actuated))
    m_w, m_wm = model.interference_inertia(q)
    momentum = m_w @ w_base + m_wm @ qdot
    corrected = np.array(null_space_joint_rates(model, actuated, rates)(q, qdot, w_base))
    projected = np.array(null_space_joint_rates(model, actuated, rates, absorb_momentum=False)(q, qdot, w_base))
    projector, inverse = reaction_null_space_projector(m_wm[:, list(actuated)])
    assert inverse.fallback is None
    np.testing.assert_allclose(projected[list(actuated)], projector @ rates, atol=1e-12)
    assert np.abs(m_wm @ projected).max() < 1e-9
    base_rate_left = np.linalg.solve(m_w, momentum - m_wm @ corrected)
    assert np.abs(base_rate_left).max() < 1e-9 * np.abs(w_base).max()
    idle = [j for j in range(7) if j not in actuated]
    assert not corrected[idle].any() and not projected[idle].any()


@pytest.mark.parametrize("env_id", rn_gym.ENV_IDS)
def test_actions_are_executed_at_full_size(env_id: str) -> None:
    """The arm travels as far as the same actions, projected at the start of each step, take it
    in ``joint_velocity`` mode: the mode does not damp actions."""
    travel = {}
    for mode in ("null_space", "joint_velocity"):
        with gym.make(env_id, action_mode=mode) as env:
            env.reset(seed=0)
            sim, model, actuated = env.unwrapped.sim, env.unwrapped.model, list(env.unwrapped.task.actuated_joints)
            rng = np.random.default_rng(0)
            q_before, travel[mode] = sim.joint_states()[0], 0.0
            for _ in range(40):
                action = rng.uniform(-1.0, 1.0, env.action_space.shape)
                if mode == "joint_velocity":
                    m_wm = model.interference_inertia(q_before)[1]
                    action = reaction_null_space_projector(m_wm[:, actuated])[0] @ action
                *_, info = env.step(action.astype(np.float32))
                q_after = sim.joint_states()[0]
                travel[mode] += float(np.abs(q_after - q_before).sum())
                q_before = q_after
                assert not info["collision"]
    assert travel["null_space"] > 0.95 * travel["joint_velocity"]


def test_a_constant_reactionless_action_is_executed_at_full_size() -> None:
    with gym.make(INSPECT, action_mode="null_space") as env:
        env.reset(seed=0, options={"scenario": "paper"})
        sim, model = env.unwrapped.sim, env.unwrapped.model
        q_before = sim.joint_states()[0]
        projector, _ = reaction_null_space_projector(model.interference_inertia(q_before)[1])
        action = projector @ np.random.default_rng(0).normal(size=7)
        action *= 0.5 / np.abs(action).max()
        steps = 5
        for _ in range(steps):
            env.step(action.astype(np.float32))
        q_after, qdot = sim.joint_states()
    rates = action * sim.velocity_limit
    travel_expected = np.abs(rates).sum() * steps * env.unwrapped.control_dt
    assert np.abs(q_after - q_before).sum() == pytest.approx(travel_expected, rel=0.01)
    assert np.linalg.norm(qdot) == pytest.approx(np.linalg.norm(rates), rel=0.01)


def test_a_callable_command_is_evaluated_at_every_substep() -> None:
    """``FreeFloatingSimulator.step`` takes ``command(q, qdot, w_base) -> qdot``: asked once per
    substep with the state measured there (Python floats), it drives the servo as the same array would, speed
    limit included."""
    q = paper_scenarios().inspect.q_start
    qdot = np.array([0.3, -0.2, 0.1, 0.2, -0.1, 0.3, 0.2])
    calls: list[float] = []

    def command(q_measured: list[float], qdot_measured: list[float], w_base: list[float]) -> np.ndarray:
        assert len(q_measured) == len(qdot_measured) == 7 and len(w_base) == 3
        calls.append(q_measured[0])
        return 5.0 * qdot

    with FreeFloatingSimulator(physics_hz=240.0) as by_array, FreeFloatingSimulator(physics_hz=240.0) as by_call:
        for sim in (by_array, by_call):
            sim.reset(q)
        by_array.step(5.0 * qdot, 12)
        by_call.step(command, 12)
        assert len(calls) == 12 and len(set(calls)) == 12  # asked at every substep, the arm moving
        assert by_call.last_command_scale == by_array.last_command_scale == pytest.approx(1.0 / 1.5)
        np.testing.assert_allclose(by_call.joint_states()[1], by_array.joint_states()[1], atol=1e-9)
        np.testing.assert_allclose(by_call.joint_states()[0], by_array.joint_states()[0], atol=1e-9)


def test_readme_shows_these_figures() -> None:
    """The README's table of the mode, from the same measurements as the bounds above (to 5%:
    rounding that follows memory layout can move a chaotic episode's last digits)."""
    rows = ["| env | actions in | model_error | worst peak (deg) | bound (deg) |", "|---|---|---|---|---|"]
    for env_id, amplitude, model_error, bound_deg in BOUNDS_DEG:
        peak_deg, _ = worst_peak(env_id, amplitude, model_error)
        rows.append(
            f"| {env_id} | [-{amplitude:g}, {amplitude:g}] | {model_error:g} | {peak_deg:.2g} | {bound_deg:g} |"
        )
    peak_deg, _ = worst_peak(INSPECT, 1.0, absorb_momentum=False)
    rows.append(f"| {INSPECT}, projection alone (no momentum correction) | [-1, 1] | 0 | {peak_deg:.2g} | - |")
    check_block("null-space-mode", "\n".join(rows), page="docs/site/envs/index.md", rel=0.05)
