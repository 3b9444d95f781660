"""The interface every analytic controller of rn-gym offers.

A controller turns the robot's state and the task's reference into joint-velocity commands
(rad/s) from the *analytic model* only. The same controller serves the simulator directly
(`rn-gym reproduce`) and, through an adaptor that fills :class:`ControlInput` from env
observations, SB3-style ``predict``.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import ClassVar

import numpy as np

from rn_gym.control.control_input import ControlInput
from rn_gym.physics.model import SpaceRobotModel


class Controller(ABC):
    """An analytic joint-velocity controller.

    ``last_fallback`` is ``None`` after a regular step, or a short text naming the guarded
    inverse that switched to its documented fallback (damped least squares or stop).

    Each controller declares its ``name``, the ``task`` it serves (``"inspect"``, ``"deploy"``
    or ``"ptp"``, as the envs' ``Task.name``) and whether it is that task's ``expert``: the best
    analytic controller of the task, the one the ``residual`` action mode builds on.
    """

    name: ClassVar[str]
    task: ClassVar[str]
    expert: ClassVar[bool] = False

    def __init__(self, model: SpaceRobotModel) -> None:
        self.model = model
        self.last_fallback: str | None = None

    def reset(self, inp: ControlInput) -> None:  # noqa: B027 - stateless controllers need nothing
        """Start a new task from the state and reference at t = 0; stateful controllers
        (planners, sign-keeping null-space followers) override this."""

    @abstractmethod
    def command(self, inp: ControlInput) -> np.ndarray:
        """Joint-velocity command (rad/s), within the joint speed limits."""
