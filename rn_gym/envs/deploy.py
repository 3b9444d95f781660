"""Deployment from the stowed configuration (paper 4.2): unfold joints 1-4, keep the base still."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from rn_gym.control.references import FreeReference
from rn_gym.control.scenarios import paper_scenarios
from rn_gym.envs.env import SpaceRobotEnv
from rn_gym.envs.task import ATTITUDE_TOLERANCE_DEG, Task, TaskReading, jittered, rejection_sample
from rn_gym.physics.params import ARM_JOINTS
from rn_gym.physics.robot_state import RobotState

DEPLOYED_GAIN_M = 1.0  # "deployed": the tool is this much farther from the base centre than stowed
STOWED_SPREAD_DEG = 5.0  # random starts: the stowed pose plus uniform +-5 deg on joints 1-4


class DeployTask(Task):
    """Unfold the arm until the tool distance from the base centre has grown by 1 m."""

    name = "deploy"
    duration = paper_scenarios().deploy.duration
    actuated_joints = ARM_JOINTS
    observation_fields = (("tool_distance_gain", 1, 10.0),)
    error_key = "tool_distance_gain_m"
    ends_on_goal = True
    attitude_gate_deg = ATTITUDE_TOLERANCE_DEG

    def sample(self, rng: np.random.Generator, paper: bool, is_clear: Callable[[np.ndarray], bool]) -> np.ndarray:
        q_stowed = paper_scenarios().deploy.q_stowed
        if paper:
            return q_stowed
        return rejection_sample(
            lambda: jittered(q_stowed, rng, STOWED_SPREAD_DEG, ARM_JOINTS), is_clear, "stowed configuration"
        )

    def begin(self, state: RobotState) -> None:
        self.reference = FreeReference()
        self.tool_distance_start_m = state.tool_distance_m

    def read(self, state: RobotState, time_up: bool) -> TaskReading:
        gain_m = state.tool_distance_m - self.tool_distance_start_m
        return TaskReading(
            np.array([gain_m]),
            error=gain_m,
            cost=max(0.0, 1.0 - gain_m / DEPLOYED_GAIN_M),
            goal_met=gain_m >= DEPLOYED_GAIN_M,
        )


class DeployEnv(SpaceRobotEnv):
    """Reactionless deployment from the stowed configuration (``rn_gym/Deploy-v1``).

    ## Description
    The arm starts folded against the satellite (ETS-VII style) and must unfold with joints 1-4
    while the wrist is held and the base must not rotate (paper section 4.2). With the wrist
    fixed, ``M~wm`` restricted to joints 1-4 has a 1-D null space: the reactionless path is fixed
    by the start alone, so the goal is "deployed" (the tool 1 m farther from the base centre than
    at the start), not a point.

    ## Action Space
    ``Box(-1, 1, (4,), float32)``: joint-velocity commands for joints 1-4 as fractions of the
    joint speed limits (1 rad/s); joints 5-7 are held at rest. Out-of-range values are clipped to
    [-1, 1]; NaN, inf or a wrong shape raise ``ValueError``. ``action_mode="null_space"``
    executes, re-evaluated at every physics substep on the nominal model at the measured
    configuration, ``P a + M~wmA^+ h``: ``a`` (the action times the speed limits) projected onto
    the (1-D) reaction null space of joints 1-4 (eq. 4, ``M~wmA`` the columns of joints 1-4) plus
    the rates of joints 1-4 that hand the measured angular momentum ``h = M~w w_base + M~wm qdot``
    (measured base and joint rates) to the arm, so the base rate is held at zero; the command is
    not scaled down except, as a whole vector, to the speed limits. ``"residual"`` adds
    ``residual_scale`` times the action (unprojected) to the ``rns_deploy`` controller's.

    ## Observation Space
    ``Box(-high, high, (29,), float32)`` (values clipped to the bounds, reached only in a
    crash), in this order: sin and cos of the joint angles (7 + 7),
    joint rates over their limits (7), base attitude deviation as a rotation vector in the initial
    base frame over 0.05 deg (3), base angular velocity in the base frame over 0.05 deg/s (3), the
    fraction of the episode's time left (1) and the tool distance gain (m, 1).
    ``env.unwrapped.layout`` names the slices.

    ## Rewards
    ``reward = reward_task + reward_attitude + reward_action``, each in ``info``:
    ``reward_task = -task_weight * max(0, 1 - gain / 1 m)``,
    ``reward_attitude = -attitude_weight * |base deviation| / 0.05 deg``,
    ``reward_action = -action_weight * mean(action**2)``.
    A failure ending (contact, or base deviation above ``max_base_deviation_deg``) charges the
    episode's remaining steps as well, the task term at its full cost (at least 1: the task
    failed throughout) and the attitude term at the last deviation: a crash never pays.

    ## Starting State
    Base at rest, unrotated, at the origin; joints at rest. ``options={"scenario": "paper"}``:
    the stowed configuration ``[330, -135, 90, 100, 180, 180, 0]`` deg. Otherwise (``"random"``,
    the default) joints 1-4 of that pose plus uniform +-5 deg, rejected below 2 cm clearance.

    ## Episode End
    Terminates when deployed (tool distance gain >= 1 m), on contact (arm-base or arm-arm) or
    when the base deviation exceeds ``max_base_deviation_deg``; truncates after 30 s
    (``30 * control_hz`` steps, 600 at 20 Hz). ``info["is_success"]``: deployed, no contact and
    peak base deviation <= 0.05 deg.

    ## Arguments
    ``gym.make(id, **kwargs)`` with any of (the same for every rn-gym env):

    %ARGUMENTS%

    ## Version History
    - v1: ``null_space`` actions re-projected at every physics substep, with the arm absorbing the
      measured total angular momentum (v0 projected once per control step, and the held command
      leaked reaction as the arm moved on: the peak base deviation before contact under seeded
      uniform random actions in [-1, 1], over 20 episodes, fell from 0.58 to 0.009 deg).
    - v0: initial release.
    """

    task_class = DeployTask
