"""A task of the paper (inspection, deployment, point-to-point): its episodes, observation, error
and success, read from the simulated robot's :class:`~rn_gym.physics.robot_state.RobotState`."""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable
from dataclasses import dataclass
from typing import ClassVar, TypeVar

import numpy as np

from rn_gym.control.control_input import ControlInput
from rn_gym.control.references import Reference
from rn_gym.physics.model import SpaceRobotModel
from rn_gym.physics.robot_state import RobotState

ATTITUDE_TOLERANCE_DEG = 0.05
"""ETS-VII's attitude tolerance (deg): the unit of the base-deviation observation and the
attitude gate of success where a task has one."""

SUCCESS_ERROR_DEG = 1.0
"""The task error (deg) that counts as reaching the goal: inspection's orientation error at the
end, the point-to-point's worst joint."""

FULL_TASK_COST = 1.0
"""A task's cost when it fails (each task scales its cost so that 1 is a failed task)."""

MIN_START_CLEARANCE_M = 0.02
"""Sampled starts and goals keep at least this clearance between non-adjacent parts (m)."""

MAX_DRAWS = 200
"""Rejection sampling gives up after this many draws."""

_T = TypeVar("_T")


def jittered(q: np.ndarray, rng: np.random.Generator, spread_deg: float, joints: tuple[int, ...]) -> np.ndarray:
    """``q`` with uniform noise of +-``spread_deg`` on ``joints``."""
    q_new = np.array(q, dtype=float)
    q_new[list(joints)] += np.radians(spread_deg) * rng.uniform(-1.0, 1.0, len(joints))
    return q_new


def rejection_sample(draw: Callable[[], _T], accept: Callable[[_T], bool], what: str) -> _T:
    """The first of ``draw()``'s samples that ``accept`` takes (deterministic given the rng)."""
    for _ in range(MAX_DRAWS):
        sample = draw()
        if accept(sample):
            return sample
    raise RuntimeError(f"no acceptable {what} in {MAX_DRAWS} draws")


@dataclass(frozen=True)
class TaskReading:
    """What a task reads from one state.

    Attributes:
        observation: the task part of the observation (the sizes of ``observation_fields``).
        error: the task error (or progress) in natural units, reported as ``info[error_key]``.
        cost: dimensionless task cost >= 0 (0 at the goal): the reward's task term is -weight * cost.
        goal_met: whether the task's goal holds.
    """

    observation: np.ndarray
    error: float
    cost: float
    goal_met: bool


class Task(ABC):
    """One of the paper's tasks: its episode distribution, observation, error and success.

    Class attributes describe the task; instance state (goal, reference) is set by :meth:`sample`
    and :meth:`begin` at each reset. ``name`` is the task a controller of ``rn_gym.baselines``
    declares it serves.
    """

    name: ClassVar[str]  # "inspect", "deploy" or "ptp"
    duration: ClassVar[float]  # s, the episode's length
    actuated_joints: ClassVar[tuple[int, ...]]  # 0-based joints the action drives; others held
    observation_fields: ClassVar[tuple[tuple[str, int, float], ...]]  # task part: name, size, bound
    error_key: ClassVar[str]  # info key of the task error in natural units
    cost_formula: ClassVar[str]  # the task cost of read(), as the env docstrings write it
    ends_on_goal: ClassVar[bool]  # the goal is an end state: the episode terminates on it
    attitude_gate_deg: ClassVar[float | None]  # success needs the peak base deviation below this

    def __init__(self, model: SpaceRobotModel) -> None:
        self.model = model
        self.reference: Reference | None = None

    @abstractmethod
    def sample(self, rng: np.random.Generator, paper: bool, is_clear: Callable[[np.ndarray], bool]) -> np.ndarray:
        """Draw the episode (the paper's when ``paper``) and return the start joint angles."""

    @abstractmethod
    def begin(self, state: RobotState) -> None:
        """Set the episode's reference (what a controller is told) from the start state."""

    @abstractmethod
    def read(self, state: RobotState, time_up: bool) -> TaskReading:
        """The task's view of ``state`` (``time_up``: the episode's duration has elapsed)."""

    def control_input(self, state: RobotState) -> ControlInput:
        """What an analytic controller may read at ``state``: the reference of :meth:`begin`."""
        if self.reference is None:
            raise RuntimeError("the task has no reference before begin()")
        return self.reference.control_input(state)
