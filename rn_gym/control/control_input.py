"""What a controller may read at one control step: the interface between tasks and controllers."""

from __future__ import annotations

from dataclasses import dataclass, replace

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

    def at_midpoint(self, dt: float) -> ControlInput:
        """This input moved to the middle of a hold of ``dt`` s: ``t + dt/2`` and
        ``q + qdot dt/2`` (predicted from the rates), the reference left as sampled.

        A controller asked here gives the midpoint rule of its continuous law for a command
        held over ``dt``: the reaction the hold leaves drops from O(dt) to O(dt^2) (measured on
        the paper's deploy case at 20 Hz: 0.0071 deg asked at the sample, 0.0023 deg at the
        midpoint)."""
        return replace(self, t=self.t + 0.5 * dt, q=self.q + 0.5 * dt * self.qdot)
