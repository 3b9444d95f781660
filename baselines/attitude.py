"""End-effector attitude controllers of the inspection task (paper 4.1).

All three resolve the commanded tool angular velocity ``w_cmd = w_ref + K_ATTITUDE * e`` (the
reference rate plus a small feedback on the orientation error ``e``, both in the current base
frame) into joint rates; they differ in which joints move and whether the reaction is cancelled:

- :class:`ConventionalWrist`: wrist-only resolved rate, joints 1-4 fixed, no reactionless
  constraint (the paper's comparison). It uses the free-floating generalized Jacobian so the
  tool tracks its inertial reference while the base turns.
- :class:`ExtendedJacobian`: eq. (7), all 7 joints, zero reaction; moves the wrist a lot.
- :class:`RNSInspection`: eq. (8), wrist independent, joints 1-4 dependent (eq. 5).
"""

from __future__ import annotations

from abc import abstractmethod

import numpy as np

from rn_gym.baselines.controller import Controller
from rn_gym.control.control_input import ControlInput
from rn_gym.control.reaction_null_space import (
    INSPECTION_SPLIT,
    JACOBIAN_GUARD,
    GuardedInverse,
    JointSplit,
    extended_jacobian_rates,
    fallback_text,
    guarded_pinv,
    inspection_rates,
)
from rn_gym.physics.limits import scale_to_limit
from rn_gym.physics.model import SpaceRobotModel
from rn_gym.physics.params import WRIST_JOINTS

K_ATTITUDE = 5.0
"""Attitude feedback gain (1/s) on the orientation error, so tracking error does not drift."""


class AttitudeController(Controller):
    """Shared part of the inspection controllers: feedback, speed limit, fallback report."""

    def __init__(self, model: SpaceRobotModel) -> None:
        super().__init__(model)
        self.velocity_limit = np.array(model.params.joint_velocity_limit, dtype=float)

    def command(self, inp: ControlInput) -> np.ndarray:
        if inp.angular_velocity_ref_base is None or inp.orientation_error_base is None:
            raise ValueError(f"{self.name} needs the inspection reference in its ControlInput")
        w_cmd_base = inp.angular_velocity_ref_base + K_ATTITUDE * inp.orientation_error_base
        qdot, inverses = self.rates(inp.q, w_cmd_base)
        self.last_fallback = fallback_text(*inverses)
        return scale_to_limit(qdot, self.velocity_limit)[0]

    @abstractmethod
    def rates(self, q: np.ndarray, w_cmd_base: np.ndarray) -> tuple[np.ndarray, tuple[GuardedInverse, ...]]:
        """Joint rates giving the tool angular velocity ``w_cmd_base``, and the inverses used."""


class ConventionalWrist(AttitudeController):
    """Wrist-only resolved-rate attitude control without reaction compensation (paper 4.1)."""

    name = "conventional"
    task = "inspect"

    def rates(self, q: np.ndarray, w_cmd_base: np.ndarray) -> tuple[np.ndarray, tuple[GuardedInverse, ...]]:
        _, jw_star = self.model.generalized_jacobian(q)
        inverse = guarded_pinv(jw_star[:, list(WRIST_JOINTS)], "wrist Jw*", JACOBIAN_GUARD)
        qdot = np.zeros(self.model.dof)
        qdot[list(WRIST_JOINTS)] = inverse.matrix @ w_cmd_base
        return qdot, (inverse,)


class ExtendedJacobian(AttitudeController):
    """Eq. (7): reactionless attitude control with the extended Jacobian ``[Jw; M~wm]``."""

    name = "extended_jacobian"
    task = "inspect"

    def rates(self, q: np.ndarray, w_cmd_base: np.ndarray) -> tuple[np.ndarray, tuple[GuardedInverse, ...]]:
        _, m_wm = self.model.interference_inertia(q)
        _, jw = self.model.tool_jacobian(q)
        qdot, inverse = extended_jacobian_rates(jw, m_wm, w_cmd_base)
        return qdot, (inverse,)


class RNSInspection(AttitudeController):
    """Eq. (8): the wrist turns the camera, joints 1-4 cancel the reaction (eq. 5)."""

    name = "rns_inspection"
    task = "inspect"
    expert = True

    def __init__(self, model: SpaceRobotModel, split: JointSplit = INSPECTION_SPLIT) -> None:
        super().__init__(model)
        if len(split.independent) != 3:
            raise ValueError(f"eq. (8) inverts a 3x3 matrix: 3 independent joints, got {split.independent}")
        self.split = split

    def rates(self, q: np.ndarray, w_cmd_base: np.ndarray) -> tuple[np.ndarray, tuple[GuardedInverse, ...]]:
        _, m_wm = self.model.interference_inertia(q)
        _, jw = self.model.tool_jacobian(q)
        return inspection_rates(jw, m_wm, self.split, w_cmd_base)
