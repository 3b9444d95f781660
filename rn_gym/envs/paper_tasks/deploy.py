"""Deployment from the stowed configuration (paper 4.2): unfold joints 1-4, keep the base still."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from rn_gym.control.references import FreeReference
from rn_gym.control.scenarios import paper_scenarios
from rn_gym.envs.paper_tasks.task import ATTITUDE_TOLERANCE_DEG, Task, TaskReading, jittered, rejection_sample
from rn_gym.envs.space_robot_env import SpaceRobotEnv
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
    cost_formula = "max(0, 1 - gain / 1 m)"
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
    joint speed limits (1 rad/s); joints 5-7 are held at rest.
    %ACTION_MODES%

    ## Observation Space
    %OBSERVATION% and the tool distance gain (m, 1). ``env.unwrapped.layout`` names the slices.

    ## Rewards
    %REWARDS%

    ## Starting State
    %START% the stowed configuration ``[330, -135, 90, 100, 180, 180, 0]`` deg. Otherwise (``"random"``,
    the default) joints 1-4 of that pose plus uniform +-5 deg, rejected below 2 cm clearance.

    ## Episode End
    Terminates when deployed (tool distance gain >= 1 m), %ENDS%
    ``info["is_success"]``: deployed, no contact and peak base deviation <= 0.05 deg.

    ## Arguments
    %ARGUMENTS%

    ## Version History
    %VERSION_HISTORY%
    """

    task_class = DeployTask
    null_space_peaks_deg = (0.58, 0.009)
