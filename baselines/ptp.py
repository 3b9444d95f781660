"""Point-to-point controllers (paper 4.3): a joint path planned at reset, tracked with feedback.

- :class:`JointInterpolation`: quintic joint-space interpolation from start to goal, the
  paper's conventional case.
- :class:`ThreePhasePTP`: partial reactionless control. Phase 1 folds the arm reactionlessly
  (joint 4 independent on a quintic to ``q4_fold``, joints 1-3 compensating by eq. 5, wrist
  fixed); phase 2 moves in joint space between the two folded configurations; phase 3 unfolds
  along the stored time-reverse of the reactionless fold *from the goal*, so it ends on the goal.

Both track ``qdot = qdot_ref(t) + gain (q_ref(t) - q)`` (``gain`` = :data:`K_JOINT` by default);
the feedforward is the planned rate, the feedback removes the servo's small tracking error so the
goal is reached. Once the plan is over, ``settle_gain`` holds the goal.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from rn_gym.baselines.controller import Controller
from rn_gym.control.control_input import ControlInput
from rn_gym.control.planning.joint_paths import (
    FOLD_Q4,
    Phase,
    phase_at,
    quintic_path,
    three_phase_path,
    three_phase_path_as_reached,
)
from rn_gym.physics.limits import scale_to_limit
from rn_gym.physics.model import SpaceRobotModel
from rn_gym.validation import check_positive

K_JOINT = 2.0
"""Joint-space feedback gain (1/s) of the path trackers."""

PHASES = ("fold", "transfer", "unfold")  # the phases of ThreePhasePTP, in order


class PathTracker(Controller):
    """Tracks the phases planned by :meth:`plan` with joint feedback of ``gain`` (1/s), within
    the speed limits, and holds the goal with ``settle_gain`` (default: ``gain``) once the plan
    is over. A step reports the fallback met while planning its phase, if any."""

    def __init__(
        self, model: SpaceRobotModel, duration: float = 30.0, gain: float = K_JOINT, settle_gain: float | None = None
    ) -> None:
        super().__init__(model)
        self.duration = check_positive(duration, "duration")
        self.gain = check_positive(gain, "gain")
        self.settle_gain = self.gain if settle_gain is None else check_positive(settle_gain, "settle_gain")
        self.velocity_limit = np.array(model.params.joint_velocity_limit, dtype=float)
        self.phases: Sequence[Phase] = []

    def reset(self, inp: ControlInput) -> None:
        if inp.q_goal is None:
            raise ValueError(f"{self.name} needs q_goal in its ControlInput")
        self.phases = self.plan(np.asarray(inp.q, dtype=float), np.asarray(inp.q_goal, dtype=float))

    def plan(self, q_start: np.ndarray, q_goal: np.ndarray) -> Sequence[Phase]:
        """The phases, consecutive in time from 0 to ``duration``."""
        return [quintic_path(q_start, q_goal, 0.0, self.duration)]

    @property
    def phase_ends(self) -> list[float]:
        """End time (s) of each phase."""
        return [float(path.t[-1]) for path in self.phases]

    def command(self, inp: ControlInput) -> np.ndarray:
        if not self.phases:
            raise RuntimeError(f"{self.name}: call reset() before command()")
        path = phase_at(self.phases, inp.t)
        self.last_fallback = path.fallback
        q_ref, qdot_ref = path.at(inp.t)
        gain = self.settle_gain if inp.t >= self.phase_ends[-1] else self.gain
        return scale_to_limit(qdot_ref + gain * (q_ref - inp.q), self.velocity_limit)[0]


class JointInterpolation(PathTracker):
    """Conventional PTP: quintic joint-space interpolation from start to goal (paper 4.3)."""

    name = "joint_interpolation"
    task = "ptp"


class ThreePhasePTP(PathTracker):
    """PTP with partial reactionless control: reactionless fold, joint-space transfer between
    the folded configurations, reactionless unfold (the time-reverse of folding from the goal).

    Args:
        q4_fold: joint 4's angle in the folded configurations (rad); 0 folds link 4 back
            along link 3 for our geometry.
        phase_durations: fold, transfer and unfold durations (s); the paper's 10 s each.
        gain: the joint feedback gain (1/s) along the plan.
        settle_gain: the gain that holds the goal once the plan is over (default: ``gain``).
        plan_as_reached: plan each phase as the episode reaches it
            (:func:`~rn_gym.control.planning.joint_paths.three_phase_path_as_reached`: the same commands,
            a reset that plans nothing; ``last_fallback`` then names the fold's fallbacks met
            so far), not all at reset.
    """

    name = "three_phase"
    task = "ptp"
    expert = True

    def __init__(
        self,
        model: SpaceRobotModel,
        duration: float = 30.0,
        q4_fold: float = FOLD_Q4,
        phase_durations: tuple[float, float, float] | None = None,
        gain: float = K_JOINT,
        settle_gain: float | None = None,
        plan_as_reached: bool = False,
    ) -> None:
        super().__init__(model, duration, gain, settle_gain)
        self.plan_as_reached = plan_as_reached
        if not np.isfinite(q4_fold):
            raise ValueError(f"q4_fold must be finite, got {q4_fold}")
        self.q4_fold = float(q4_fold)
        durations = (duration / 3,) * 3 if phase_durations is None else tuple(phase_durations)
        if len(durations) != len(PHASES):
            raise ValueError(f"phase_durations needs the {', '.join(PHASES)} durations, got {durations}")
        self.phase_durations = tuple(
            check_positive(d, f"{phase} duration") for phase, d in zip(PHASES, durations, strict=True)
        )
        if not np.isclose(sum(self.phase_durations), duration):
            raise ValueError(f"phase durations {self.phase_durations} do not add up to {duration} s")

    def plan(self, q_start: np.ndarray, q_goal: np.ndarray) -> Sequence[Phase]:
        if self.plan_as_reached:
            return three_phase_path_as_reached(self.model, q_start, q_goal, self.q4_fold, self.phase_durations)
        return three_phase_path(self.model, q_start, q_goal, self.q4_fold, self.phase_durations)
