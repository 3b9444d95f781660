"""The paper's analytic controllers (installed as ``rn_gym.baselines``).

``CONTROLLERS`` maps each controller's name to its class; every class is built as
``CONTROLLERS[name](model, **options)`` with a :class:`rn_gym.physics.model.SpaceRobotModel`,
or by :func:`make_controller`, which plans the path trackers over a given task duration. Each
class declares the task it serves: :func:`controllers_for` and :func:`expert_for` read it.
"""

from typing import Any

from rn_gym.baselines.attitude import ConventionalWrist, ExtendedJacobian, RNSInspection
from rn_gym.baselines.controller import Controller
from rn_gym.baselines.deploy import RNSDeploy
from rn_gym.baselines.optimized_ptp import OptimizedPTP
from rn_gym.baselines.ptp import JointInterpolation, PathTracker, ThreePhasePTP
from rn_gym.control.control_input import ControlInput
from rn_gym.physics.model import SpaceRobotModel

CONTROLLERS: dict[str, type[Controller]] = {
    cls.name: cls
    for cls in (
        RNSInspection,
        ExtendedJacobian,
        ConventionalWrist,
        RNSDeploy,
        ThreePhasePTP,
        OptimizedPTP,
        JointInterpolation,
    )
}

TASKS: tuple[str, ...] = tuple(dict.fromkeys(cls.task for cls in CONTROLLERS.values()))
"""The tasks the controllers serve, in order of :data:`CONTROLLERS`."""


def controllers_for(task: str) -> tuple[str, ...]:
    """The names of the controllers of ``task``, its expert first."""
    if task not in TASKS:
        raise ValueError(f"unknown task {task!r}; known: {list(TASKS)}")
    names = [name for name, cls in CONTROLLERS.items() if cls.task == task]
    return tuple(sorted(names, key=lambda name: not CONTROLLERS[name].expert))


def expert_for(task: str) -> str:
    """The name of ``task``'s expert: its best analytic controller."""
    return controllers_for(task)[0]


def check_controller_task(name: str, task: str) -> type[Controller]:
    """The class of controller ``name`` if it serves ``task``; ``ValueError`` naming the problem."""
    if name not in CONTROLLERS:
        raise ValueError(f"unknown controller {name!r}; known: {sorted(CONTROLLERS)}")
    cls = CONTROLLERS[name]
    if cls.task != task:
        raise ValueError(
            f"controller {name!r} serves the {cls.task} task, not {task}; "
            f"the {task} controllers are {list(controllers_for(task))}"
        )
    return cls


def make_controller(name: str, model: SpaceRobotModel, task: str, duration: float, **options: Any) -> Controller:
    """Controller ``name`` of ``task`` on ``model``; path trackers plan over ``duration`` (s)."""
    cls = check_controller_task(name, task)
    if issubclass(cls, PathTracker):
        options = {"duration": duration, **options}
    return cls(model, **options)


__all__ = [
    "CONTROLLERS",
    "TASKS",
    "ControlInput",
    "Controller",
    "ConventionalWrist",
    "ExtendedJacobian",
    "JointInterpolation",
    "OptimizedPTP",
    "RNSDeploy",
    "RNSInspection",
    "ThreePhasePTP",
    "check_controller_task",
    "controllers_for",
    "expert_for",
    "make_controller",
]
