"""The env's action modes: how an action (in [-1, 1] per actuated joint, clipped) becomes the
joint-rate command the simulator's servo executes over one control step.

- ``joint_velocity``: the action times the speed limits, held for the step.
- ``null_space`` (the held mode): the same rates re-evaluated at every physics substep by eq. (4)
  handing the measured angular momentum to the arm,
  :func:`~rn_gym.control.reaction_null_space.null_space_joint_rates`, on the env's analytic model.
- ``residual``: ``residual_scale`` times those rates, unprojected, plus the action of an expert
  controller asked at the middle of the hold. The expert is given to the mode: by default a fresh
  one per episode of the task's expert in :mod:`rn_gym.baselines`.
"""

from __future__ import annotations

import functools
from abc import ABC, abstractmethod
from collections.abc import Callable
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from rn_gym.baselines import CONTROLLERS, Controller, ThreePhasePTP, expert_for, make_controller
from rn_gym.control.reaction_null_space import null_space_joint_rates
from rn_gym.envs.paper_tasks.task import Task
from rn_gym.physics.model import SpaceRobotModel
from rn_gym.physics.robot_state import RobotState
from rn_gym.physics.simulator import JointRateCommand
from rn_gym.validation import check_vector


@dataclass(frozen=True)
class Actuation:
    """What an action mode reads of its env: the analytic model (nominal robot), the task (its
    actuated joints and its reference), the joints' speed limits (rad/s, all joints) and the
    control step (s)."""

    model: SpaceRobotModel
    task: Task
    velocity_limit: np.ndarray
    control_dt: float


class ActionMode(ABC):
    """One action mode of an env, bound to the env's :class:`Actuation`."""

    name: ClassVar[str]  # the env's ``action_mode`` argument

    def __init__(self, actuation: Actuation) -> None:
        self.actuation = actuation
        self.actuated = list(actuation.task.actuated_joints)
        self.velocity_limit_actuated = actuation.velocity_limit[self.actuated]

    @classmethod
    def for_env(cls, actuation: Actuation, residual_scale: float) -> ActionMode:
        """The mode for an env's arguments (``residual_scale`` is the residual mode's alone)."""
        return cls(actuation)

    def begin(self, state: RobotState) -> None:  # noqa: B027 - a mode without episode state keeps nothing
        """Start an episode at ``state``, after the task's ``begin``."""

    @abstractmethod
    def command(self, action: np.ndarray, state: RobotState) -> list[float] | JointRateCommand:
        """Joint rates (rad/s, all joints) for the checked and clipped ``action`` at ``state``:
        finite rates held for the control step, or a command the simulator re-evaluates at
        every physics substep (what :meth:`FreeFloatingSimulator.servo` takes, unchecked)."""

    def held(self, rates: np.ndarray) -> list[float]:
        """The actuated joints' ``rates`` as the all-joint rates held for the step (others 0)."""
        qdot = np.zeros(self.actuation.model.dof)
        qdot.put(self.actuated, rates)  # ndarray.put: a fifth of the cost of qdot[list] = rates
        return qdot.tolist()


class JointVelocityMode(ActionMode):
    """The action times the speed limits, held for the control step."""

    name = "joint_velocity"

    def command(self, action: np.ndarray, state: RobotState) -> list[float]:
        return self.held(action * self.velocity_limit_actuated)


class NullSpaceMode(ActionMode):
    """The held mode: at every physics substep, ``P a + M~wmA^+ h`` at the measured state (eq. 4),
    so the base rate is held at zero."""

    name = "null_space"

    def command(self, action: np.ndarray, state: RobotState) -> JointRateCommand:
        return null_space_joint_rates(self.actuation.model, self.actuated, action * self.velocity_limit_actuated)


ExpertFactory = Callable[[], Controller]
"""Makes the residual mode's expert controller, a fresh one per episode."""


def task_expert(actuation: Actuation) -> ExpertFactory:
    """The task's expert controller (``rn_gym.baselines.expert_for``) on the analytic model. A
    three-phase PTP expert plans each phase as the episode reaches it (the same commands): the
    mode's reset then costs what a plain reset costs, and an episode that ends early plans less."""
    task, name = actuation.task, expert_for(actuation.task.name)
    options = {"plan_as_reached": True} if issubclass(CONTROLLERS[name], ThreePhasePTP) else {}
    return functools.partial(make_controller, name, actuation.model, task.name, task.duration, **options)


class ResidualMode(ActionMode):
    """``scale`` times the action's rates, unprojected, plus the expert's action asked at the
    middle of the hold."""

    name = "residual"

    def __init__(self, actuation: Actuation, scale: float, expert: ExpertFactory) -> None:
        super().__init__(actuation)
        self.scale, self.expert = scale, expert
        self._controller: Controller | None = None

    @classmethod
    def for_env(cls, actuation: Actuation, residual_scale: float) -> ActionMode:
        return cls(actuation, residual_scale, task_expert(actuation))

    def begin(self, state: RobotState) -> None:
        """A fresh expert for the episode, reset at the start ``state``."""
        self._controller = self.expert()
        self._controller.reset(self.actuation.task.control_input(state))

    def command(self, action: np.ndarray, state: RobotState) -> list[float]:
        """The rates, checked: the expert's are a controller's output, not the env's own."""
        rates = self.scale * (action * self.velocity_limit_actuated)
        rates = rates + self.expert_action(state) * self.velocity_limit_actuated
        return self.held(check_vector(rates, len(self.actuated), "the residual mode's joint rates"))

    def expert_action(self, state: RobotState) -> np.ndarray:
        """The expert controller's action at ``state``, asked at the middle of the hold."""
        if self._controller is None:
            raise RuntimeError("the residual mode has no expert before begin()")
        inp = self.actuation.task.control_input(state).at_midpoint(self.actuation.control_dt)
        return np.clip(self._controller.command(inp)[self.actuated] / self.velocity_limit_actuated, -1.0, 1.0)


ACTION_MODES: dict[str, type[ActionMode]] = {
    mode.name: mode for mode in (JointVelocityMode, NullSpaceMode, ResidualMode)
}
"""The env's action modes by name (its ``action_mode`` argument); the first is the default."""

DEFAULT_ACTION_MODE = JointVelocityMode.name
