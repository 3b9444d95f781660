"""The observation vector's layout: where each quantity sits, and how it is scaled."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rn_gym.envs.paper_tasks.task import ATTITUDE_TOLERANCE_DEG, Task

COMMON_OBSERVATION_FIELDS: tuple[tuple[str, int, float], ...] = (
    ("joint_sin", 7, 1.0),
    ("joint_cos", 7, 1.0),
    ("joint_velocity", 7, 10.0),  # over the speed limits
    ("base_deviation", 3, 180.0 / ATTITUDE_TOLERANCE_DEG),  # a rotation vector is at most 180 deg
    ("base_angular_velocity", 3, 180.0 / ATTITUDE_TOLERANCE_DEG),  # 180 deg/s
    ("time_left", 1, 1.0),
)
"""Name, size and bound of the observation's fields every task shares (the task's follow)."""


def observation_fields(task: type[Task]) -> tuple[tuple[str, int, float], ...]:
    """Name, size and bound of every field of ``task``'s observation, in order."""
    return (*COMMON_OBSERVATION_FIELDS, *task.observation_fields)


def observation_size(task: type[Task]) -> int:
    """The length of ``task``'s observation vector."""
    return sum(size for _, size, _ in observation_fields(task))


@dataclass(frozen=True)
class ObservationLayout:
    """Where each quantity sits in the observation vector, and what a decoder needs to undo the
    scaling: joint angles as sin and cos, joint rates over ``velocity_limit``, base deviation over
    the ETS-VII tolerance, base rate over the tolerance per second, time left over ``duration``;
    each action is held for ``control_dt`` s. ``task`` names the task (``Task.name``)."""

    task: str
    slices: dict[str, slice]
    high: np.ndarray  # the observation space is Box(-high, high); observations are clipped to it
    duration: float
    control_dt: float
    velocity_limit: np.ndarray
    actuated_joints: tuple[int, ...]

    @classmethod
    def of(cls, task: type[Task], control_dt: float, velocity_limit: np.ndarray) -> ObservationLayout:
        fields = observation_fields(task)
        starts = np.cumsum([0] + [size for _, size, _ in fields])
        slices = {name: slice(int(a), int(a + size)) for (name, size, _), a in zip(fields, starts, strict=False)}
        high = np.concatenate([np.full(size, bound) for _, size, bound in fields]).astype(np.float32)
        return cls(task.name, slices, high, task.duration, control_dt, velocity_limit, task.actuated_joints)

    @property
    def size(self) -> int:
        return len(self.high)
