"""The paper's analytic controllers (installed as ``rn_gym.baselines``).

``CONTROLLERS`` maps each controller's name to its class; every class is built as
``CONTROLLERS[name](model, **options)`` with a :class:`rn_gym.model.SpaceRobotModel`.
"""

from rn_gym.baselines.attitude import ConventionalWrist, ExtendedJacobian, RNSInspection
from rn_gym.baselines.controller import Controller
from rn_gym.baselines.deploy import RNSDeploy
from rn_gym.baselines.ptp import JointInterpolation, ThreePhasePTP
from rn_gym.control_input import ControlInput

CONTROLLERS: dict[str, type[Controller]] = {
    cls.name: cls
    for cls in (ConventionalWrist, ExtendedJacobian, RNSInspection, RNSDeploy, JointInterpolation, ThreePhasePTP)
}

__all__ = ["CONTROLLERS", "ControlInput", "Controller", "ConventionalWrist", "ExtendedJacobian",
           "JointInterpolation", "RNSDeploy", "RNSInspection", "ThreePhasePTP"]
