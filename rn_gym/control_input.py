"""What a controller may read at one control step: the interface between tasks and controllers."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class ControlInput:
    """What a controller may read at one control step.

    Attributes:
        t: time since the start of the task (s).
        q: joint angles (rad), joint 1 first.
        qdot: joint rates (rad/s).
        orientation_error_base: Inspect: rotation vector (rad) taking the current tool attitude
            to the reference attitude, in the current base frame.
        angular_velocity_ref_base: Inspect: reference tool angular velocity (rad/s), current
            base frame.
        q_goal: PTP: goal joint angles (rad).
    """

    t: float
    q: np.ndarray
    qdot: np.ndarray
    orientation_error_base: np.ndarray | None = None
    angular_velocity_ref_base: np.ndarray | None = None
    q_goal: np.ndarray | None = None
