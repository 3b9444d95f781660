"""The observation vector's layout: where each quantity sits, and how it is scaled."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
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


@numba.njit(cache=True)
def write_observation(
    q: np.ndarray,
    qdot: np.ndarray,
    velocity_limit: np.ndarray,
    base_deviation_deg_xyz: np.ndarray,
    base_angular_velocity_base: np.ndarray,
    time_left: float,
    task_fields: np.ndarray,
    high: np.ndarray,
    out: np.ndarray,
) -> None:
    """The observation written into the float32 ``out``, clipped to ``[-high, high]``: the fields
    of :data:`COMMON_OBSERVATION_FIELDS` in their order and scaling (sin and cos of the joint
    angles, joint rates over ``velocity_limit``, base deviation over the ETS-VII tolerance, base
    rate in deg/s over it, ``time_left``), then ``task_fields``. Each value is made in float64 and
    rounded to float32 once, as NumPy's ufuncs and ``astype`` did; compiled (numba): one call at
    every env step where the ufuncs were ten, each costing more than its arithmetic."""
    k = 0
    n = q.size
    for i in range(n):
        out[k + i] = math.sin(q[i])
        out[k + n + i] = math.cos(q[i])
        out[k + 2 * n + i] = qdot[i] / velocity_limit[i]
    k += 3 * n
    for i in range(3):
        out[k + i] = base_deviation_deg_xyz[i] / ATTITUDE_TOLERANCE_DEG
        out[k + 3 + i] = base_angular_velocity_base[i] * (180.0 / math.pi) / ATTITUDE_TOLERANCE_DEG
    k += 6
    out[k] = time_left
    k += 1
    for i in range(task_fields.size):
        out[k + i] = task_fields[i]
    for i in range(out.size):  # NaN stays NaN, as with np.maximum and np.minimum
        if out[i] < -high[i]:
            out[i] = -high[i]
        elif out[i] > high[i]:
            out[i] = high[i]
