"""Reactionless deployment from the stowed configuration (paper 4.2).

Joints 1-4 move, the wrist is fixed. ``M~wm`` restricted to joints 1-4 (``M~wmD``, 3x4) has a
1-D null space, so the reactionless joint velocity is unique up to scale and sign: the path is
fixed by the stowed configuration alone. The follower keeps the sign consistent from step to
step (``n . n_prev > 0``), picks the first sign that takes the tool away from the base centre,
and stops for good when the tool distance stops growing (its maximum along the path) or when
``M~wmD`` nears a rank drop (no single null direction: the documented fallback is a stop).

Speed profile: the fastest joint's rate ramps up on a quintic over ``ramp_s``, and near the
maximum tool distance it is proportional to the tool's outward rate ``r`` (m per rad of the
fastest joint) below ``r_slow``, so the arm creeps to the maximum and stops from a crawl
(below ``STOP_FRACTION`` of ``joint_speed``). The default speed, 0.1 rad/s (deployment in
about 20 s), is chosen for accuracy: on the simulator the residual reaction grows faster than
linearly with speed (the command is held between control steps while the null space turns;
at 100 Hz control: 0.0015 deg at 0.1 rad/s, 0.006 deg at 0.25, 0.026 deg at 0.5).
"""

from __future__ import annotations

import numpy as np

from rn_gym.baselines.controller import Controller
from rn_gym.control.control_input import ControlInput
from rn_gym.control.reaction_null_space import INERTIA_GUARD, null_space_direction
from rn_gym.control.time_scaling import quintic
from rn_gym.physics.model import SpaceRobotModel
from rn_gym.physics.params import ARM_JOINTS
from rn_gym.validation import check_positive

STOP_FRACTION = 0.02  # stop once the speed profile is below this fraction of joint_speed


class RNSDeploy(Controller):
    """Follow the 1-D reaction null space of joints 1-4 outward at ``joint_speed`` (rad/s, the
    fastest joint's rate), until the tool is farthest from the base centre."""

    name = "rns_deploy"
    task = "deploy"
    expert = True

    def __init__(
        self, model: SpaceRobotModel, joint_speed: float = 0.1, ramp_s: float = 1.0, r_slow: float = 0.3
    ) -> None:
        super().__init__(model)
        limit = min(model.params.joint_velocity_limit[j] for j in ARM_JOINTS)
        if not 0.0 < joint_speed <= limit:
            raise ValueError(f"joint_speed must be in (0, {limit}] rad/s, got {joint_speed}")
        self.joint_speed = joint_speed
        self.ramp_s = check_positive(ramp_s, "ramp_s")
        self.r_slow = check_positive(r_slow, "r_slow")
        self._direction_prev: np.ndarray | None = None
        self.stopped: str | None = None

    def reset(self, inp: ControlInput) -> None:
        self._direction_prev = None
        self.stopped = None
        self.last_fallback = None

    def command(self, inp: ControlInput) -> np.ndarray:
        qdot = np.zeros(self.model.dof)
        if self.stopped is None:
            direction = self._direction(inp.q)
            if direction is not None:
                qdot[list(ARM_JOINTS)] = direction * self._speed(inp.t, inp.q, direction)
        return qdot

    def _speed(self, t: float, q: np.ndarray, direction: np.ndarray) -> float:
        """Rate along ``direction`` from the speed profile; stops at the maximum tool distance."""
        per_rad = 1.0 / np.max(np.abs(direction))  # direction's scale giving 1 rad/s on the fastest joint
        approach = self._tool_distance_rate(q, direction) * per_rad / self.r_slow
        if approach < STOP_FRACTION:
            self.stopped = "maximum tool distance reached"
            return 0.0
        return self.joint_speed * per_rad * min(quintic(t, self.ramp_s)[0], approach)

    def _direction(self, q: np.ndarray) -> np.ndarray | None:
        """The null-space direction with a consistent sign, ``None`` once stopped."""
        _, m_wm = self.model.interference_inertia(q)
        direction, sigma_min = null_space_direction(m_wm[:, list(ARM_JOINTS)])
        if direction is None:
            self.stopped = self.last_fallback = (
                f"M~wmD sigma_min {sigma_min:.3g} < {INERTIA_GUARD.threshold:g} {INERTIA_GUARD.unit}: stop"
            )
            return None
        reference = self._direction_prev
        if reference is None:  # first step: the sign that takes the tool away from the base
            reference = direction * self._tool_distance_rate(q, direction)
        if direction @ reference < 0:
            direction = -direction
        self._direction_prev = direction
        return direction

    def _tool_distance_rate(self, q: np.ndarray, direction: np.ndarray) -> float:
        """d|p_tool|/dt (m per unit rate along ``direction``), tool position from the base CoM."""
        p_tool_base, _ = self.model.tool_pose(q)
        jv, _ = self.model.tool_jacobian(q)
        return float(p_tool_base @ jv[:, list(ARM_JOINTS)] @ direction / np.linalg.norm(p_tool_base))
