"""Hand-camera inspection (paper 4.1): turn the tool about a fixed axis, keep the base still."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from rn_gym.control.reaction_null_space import INSPECTION_SPLIT, inspection_rates
from rn_gym.control.references import AttitudeReference
from rn_gym.control.scenarios import paper_scenarios
from rn_gym.envs.paper_tasks.task import (
    ATTITUDE_TOLERANCE_DEG,
    SUCCESS_ERROR_DEG,
    Task,
    TaskReading,
    jittered,
    rejection_sample,
)
from rn_gym.envs.space_robot_env import SpaceRobotEnv
from rn_gym.physics.robot_state import RobotState

START_SPREAD_DEG = 10.0  # random starts: the paper's start plus uniform +-10 deg per joint
ANGLE_RANGE_RAD = (np.pi / 2, np.pi)  # random rotation angles
MIN_AXIS_TO_JOINT7_DEG = 20.0  # random axes keep away from joint 7's own axis (a trivial task)
MIN_SIGMA_INSPECTION = 0.2  # random axes keep eq. (8)'s 3x3 matrix this far from singular
MIN_SIGMA_COMPENSATION = 2.0  # ... and M~wmD (N m s) this far
ROLLOUT_STEPS = 20  # kinematic rollout of eq. (8) that screens random axes


class InspectTask(Task):
    """The tool follows ``R_ref(t) = exp(axis * angle * s(t)) R_tool(0)`` (world = initial base
    frame), ``s`` a quintic over the duration: the reference of ``rn-gym reproduce``."""

    name = "inspect"
    duration = paper_scenarios().inspect.duration
    actuated_joints = tuple(range(7))
    observation_fields = (("orientation_error_base", 3, np.pi), ("angular_velocity_ref_base", 3, np.pi))
    error_key = "orientation_error_deg"
    cost_formula = "|orientation error| / pi"
    ends_on_goal = False
    attitude_gate_deg = ATTITUDE_TOLERANCE_DEG

    def sample(self, rng: np.random.Generator, paper: bool, is_clear: Callable[[np.ndarray], bool]) -> np.ndarray:
        scenario = paper_scenarios().inspect
        if paper:
            self.axis_world, self.angle = scenario.axis_base, scenario.angle
            return scenario.q_start

        def draw() -> tuple[np.ndarray, np.ndarray, float]:
            axis = rng.normal(size=3)
            return (
                jittered(scenario.q_start, rng, START_SPREAD_DEG, self.actuated_joints),
                axis / np.linalg.norm(axis),
                float(rng.uniform(*ANGLE_RANGE_RAD)),
            )

        q_start, self.axis_world, self.angle = rejection_sample(
            draw, lambda d: is_clear(d[0]) and self.law_is_regular(*d), "inspection start and axis"
        )
        return q_start

    def law_is_regular(self, q_start: np.ndarray, axis_world: np.ndarray, angle: float) -> bool:
        """Whether eq. (8) stays regular along the motion, screened by a kinematic rollout on the
        nominal model (base held, constant rate), and the axis is not joint 7's own."""
        _, tool_rotation = self.model.tool_pose(q_start)
        if np.degrees(np.arccos(min(1.0, abs(axis_world @ tool_rotation[:, 2])))) < MIN_AXIS_TO_JOINT7_DEG:
            return False
        q, dt = np.array(q_start, dtype=float), self.duration / ROLLOUT_STEPS
        w_base = axis_world * angle / self.duration
        for _ in range(ROLLOUT_STEPS):
            m_wm = self.model.arm_interference_inertia(q)
            _, jw = self.model.tool_jacobian(q)
            qdot, (inverse_d, inverse_i) = inspection_rates(jw, m_wm, INSPECTION_SPLIT, w_base)
            if inverse_d.sigma_min < MIN_SIGMA_COMPENSATION or inverse_i.sigma_min < MIN_SIGMA_INSPECTION:
                return False
            q += qdot * dt
        return True

    def begin(self, state: RobotState) -> None:
        self.attitude = AttitudeReference(state.tool_rotation_world, self.axis_world, self.angle, self.duration)
        self.reference = self.attitude

    def read(self, state: RobotState, time_up: bool) -> TaskReading:
        tracking, error_rad = self.attitude.tracking_base(state.t, state.tool_rotation_world, state.base_rotation_world)
        return TaskReading(
            tracking,
            error=math.degrees(error_rad),
            cost=error_rad / np.pi,
            goal_met=time_up and math.degrees(error_rad) <= SUCCESS_ERROR_DEG,
        )


class InspectEnv(SpaceRobotEnv):
    """Hand-camera inspection with a reactionless arm (``rn_gym/Inspect-v1``).

    ## Description
    The free-floating satellite's 7-DOF arm turns its hand camera about a fixed axis while the
    base must not rotate (paper section 4.1): the end effector rotates by ``angle`` about
    ``axis`` (fixed in the initial base frame) on a quintic time scaling over 10 s. The paper's
    case is pi rad from ``q = [90, -20, 180, 110, 0, 20, 0]`` deg about ``(0, cos 30, -sin 30)``.
    Any reaction of the arm turns the satellite: ETS-VII tolerated about 0.05 deg.

    ## Action Space
    ``Box(-1, 1, (7,), float32)``: joint-velocity commands for joints 1-7 as fractions of the
    joint speed limits (1 rad/s), held for one control step by the joint servo.
    %ACTION_MODES%

    ## Observation Space
    %OBSERVATION%, the orientation error (rotation vector taking the tool's attitude to the
    reference, rad, current base frame, 3) and the reference tool angular velocity (rad/s, current
    base frame, 3). ``env.unwrapped.layout`` names the slices.

    ## Rewards
    %REWARDS%

    ## Starting State
    %START% the paper's case. Otherwise (``"random"``, the default) the start is the paper's plus uniform
    +-10 deg on every joint, the axis uniform on the sphere and the angle uniform in
    [pi/2, pi]; draws are rejected when the clearance is below 2 cm, the axis lies within 20 deg
    of joint 7's axis, or the inspection law (eq. 8) nears a singularity along the motion.

    ## Episode End
    Terminates %ENDS%
    ``info["is_success"]`` at the last step: orientation error <= 1 deg and peak base deviation <= 0.05 deg.

    ## Arguments
    %ARGUMENTS%

    ## Version History
    %VERSION_HISTORY%
    """

    task_class = InspectTask
    null_space_peaks_deg = (0.22, 0.008)
