"""Point-to-point motion (paper 4.3): reach a goal configuration with as little reaction as possible."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from rn_gym.control.planning.joint_paths import FOLD_Q4, FoldIntegration
from rn_gym.control.reaction_null_space import FOLD_SPLIT
from rn_gym.control.references import GoalReference
from rn_gym.control.scenarios import paper_scenarios
from rn_gym.envs.paper_tasks.task import SUCCESS_ERROR_DEG, Task, TaskReading, jittered, rejection_sample
from rn_gym.envs.space_robot_env import SpaceRobotEnv
from rn_gym.physics.params import ARM_JOINTS
from rn_gym.physics.robot_state import RobotState

SPREAD_DEG = 20.0  # random starts and goals: the paper's plus uniform +-20 deg on joints 1-4
FOLD_SCREEN_STEP_S = 1.0  # coarse integration step of the fold that screens random starts and goals
MIN_SIGMA_FOLD = 2.0  # M~wmD of the fold (N m s) stays this far from singular (the paper's: 5.5 and 6.9)


class PTPTask(Task):
    """Reach ``q_goal``; the error is the worst joint's."""

    name = "ptp"
    duration = paper_scenarios().ptp.duration
    actuated_joints = tuple(range(7))
    observation_fields = (("joint_goal_error", 7, 8.0 * np.pi),)
    error_key = "joint_error_deg"
    cost_formula = "max_i |q_goal_i - q_i| / pi"
    ends_on_goal = True
    attitude_gate_deg = None  # base deviation is PTP's score, not its gate

    def sample(self, rng: np.random.Generator, paper: bool, is_clear: Callable[[np.ndarray], bool]) -> np.ndarray:
        scenario = paper_scenarios().ptp
        if paper:
            self.q_goal = scenario.q_goal
            return scenario.q_start

        def fold_is_clear(q: np.ndarray) -> bool:
            return self.fold_is_clear(q, is_clear)

        self.q_goal = rejection_sample(
            lambda: jittered(scenario.q_goal, rng, SPREAD_DEG, ARM_JOINTS), fold_is_clear, "PTP goal"
        )
        return rejection_sample(
            lambda: jittered(scenario.q_start, rng, SPREAD_DEG, ARM_JOINTS), fold_is_clear, "PTP start"
        )

    def fold_is_clear(self, q: np.ndarray, is_clear: Callable[[np.ndarray], bool]) -> bool:
        """Whether ``q`` and its reactionless fold (the paper's phase 1: joint 4 to ``FOLD_Q4``,
        joints 1-3 compensating by eq. 5, wrist fixed; coarsely integrated on the nominal model)
        keep the clearance, with ``M~wmD`` of joints 1-3 away from singular. The fold is
        integrated only as far as it stays clear: a draw is turned down at its first bad sample,
        the samples before it being those of the whole fold, bit for bit."""
        fold = FoldIntegration(self.model, q, FOLD_Q4, self.duration / 3, step=FOLD_SCREEN_STEP_S)
        dependent = list(FOLD_SPLIT.dependent)
        for k in range(len(fold.times)):
            fold.advance(k + 1)
            sigma_min = np.linalg.svd(fold.m_wm[k][:, dependent], compute_uv=False)[-1]
            if not (sigma_min >= MIN_SIGMA_FOLD and is_clear(fold.q[k])):
                return False
        return True

    def begin(self, state: RobotState) -> None:
        self.reference = GoalReference(self.q_goal)

    def read(self, state: RobotState, time_up: bool) -> TaskReading:
        goal_error = self.q_goal - state.q
        worst_rad = float(abs(goal_error).max())  # ndarray.max: np.max without its dispatch
        return TaskReading(
            goal_error,
            error=math.degrees(worst_rad),
            cost=worst_rad / np.pi,
            goal_met=math.degrees(worst_rad) <= SUCCESS_ERROR_DEG,
        )


class PTPEnv(SpaceRobotEnv):
    """Point-to-point motion with little base reaction (``rn_gym/PTP-v1``).

    ## Description
    Move all 7 joints from a start to a goal configuration (paper section 4.3). Any joint path
    reaches the goal; the base rotation it causes is the score. The paper's case goes from
    ``[140, -10, 0, -100, 180, 180, 0]`` to ``[300, -40, 0, -60, 180, 180, 0]`` deg in 30 s:
    joint interpolation turns the base by degrees, the three-phase partial reactionless motion
    (fold, transfer, unfold) by about half as much, and a planned path (``optimized_ptp``,
    beyond the paper: the joint path of least peak base rotation, with a clearance margin) by
    about a fifth of that.

    ## Action Space
    ``Box(-1, 1, (7,), float32)``: joint-velocity commands for joints 1-7 as fractions of the
    joint speed limits (1 rad/s).
    %ACTION_MODES%

    ## Observation Space
    %OBSERVATION% and the goal minus the current joint angles (rad, 7, not wrapped: the joints
    turn up to +-720 deg). ``env.unwrapped.layout`` names the slices.

    ## Rewards
    %REWARDS%

    ## Starting State
    %START% the paper's start and goal. Otherwise (``"random"``, the default) joints 1-4 of the paper's
    start and of its goal plus uniform +-20 deg each, each rejected unless it and its
    reactionless fold (joint 4 to 0 deg, joints 1-3 compensating, wrist fixed: the paper's
    folded configuration) keep 2 cm clearance and the compensating joints' ``M~wmD`` a
    smallest singular value of at least 2 N m s.

    ## Episode End
    Terminates when every joint is within 1 deg of the goal, %ENDS%
    ``info["is_success"]``: the goal reached without
    contact (the base deviation is the score, reported in ``info["peak_base_deviation_deg"]``,
    not a gate).

    ## Arguments
    %ARGUMENTS%

    ## Version History
    %VERSION_HISTORY%
    """

    task_class = PTPTask
    null_space_peaks_deg = (0.72, 0.025)
