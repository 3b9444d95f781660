"""The interface every analytic controller of rn-gym offers.

A controller turns the robot's state and the task's reference into joint-velocity commands
(rad/s) from the *analytic model* only. The same controller serves the simulator directly
(`rn-gym reproduce`) and, through an adaptor that fills :class:`ControlInput` from env
observations, SB3-style ``predict``.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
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


class Controller(ABC):
    """An analytic joint-velocity controller.

    ``last_fallback`` is ``None`` after a regular step, or a short text naming the guarded
    inverse that switched to its documented fallback (damped least squares or stop).
    """

    name: str = "controller"

    def __init__(self) -> None:
        self.last_fallback: str | None = None

    def reset(self, inp: ControlInput) -> None:  # noqa: B027 - stateless controllers need nothing
        """Start a new task from the state and reference at t = 0; stateful controllers
        (planners, sign-keeping null-space followers) override this."""

    @abstractmethod
    def command(self, inp: ControlInput) -> np.ndarray:
        """Joint-velocity command (rad/s), within the joint speed limits."""
