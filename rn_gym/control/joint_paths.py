"""Joint paths planned on the analytic model: quintic joint-space lines and the reactionless fold
of paper 4.3 (joint 4 independent, joints 1-3 compensating by eq. 5, wrist fixed)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rn_gym.control.reaction_null_space import FOLD_SPLIT, partitioned_compensation
from rn_gym.control.time_scaling import quintic
from rn_gym.physics.model import SpaceRobotModel
from rn_gym.validation import check_positive

PLAN_STEP_S = 0.01  # sampling (and RK4) step of the planned paths (s)
FOLD_Q4 = 0.0  # the paper's folded configurations: joint 4 at 0 (link 4 back along link 3)


@dataclass(frozen=True)
class JointPath:
    """Sampled joint path: times (N,), angles (N, dof) and rates (N, dof), linearly
    interpolated, and the fallback met while planning it (``None``: none)."""

    t: np.ndarray
    q: np.ndarray
    qdot: np.ndarray
    fallback: str | None = None

    def at(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """(q_ref, qdot_ref) at time ``t``, held at the ends (where the planned rates are 0)."""
        return self._interp(self.q, t), self._interp(self.qdot, t)

    def _interp(self, values: np.ndarray, t: float) -> np.ndarray:
        return np.array([np.interp(t, self.t, column) for column in values.T])

    def reversed(self, t_start: float) -> JointPath:
        """The same path run backwards, starting at ``t_start``."""
        return JointPath(t_start + self.t[-1] - self.t[::-1], self.q[::-1], -self.qdot[::-1], self.fallback)


def quintic_path(
    q_from: np.ndarray, q_to: np.ndarray, t_start: float, duration: float, step: float = PLAN_STEP_S
) -> JointPath:
    """Straight joint-space line with quintic time scaling, sampled every ``step`` s."""
    check_positive(duration, "duration")
    times = np.linspace(0.0, duration, round(duration / step) + 1)
    scaling = np.array([quintic(t, duration) for t in times])
    delta = q_to - q_from
    return JointPath(times + t_start, q_from + np.outer(scaling[:, 0], delta), np.outer(scaling[:, 1], delta))


def reactionless_fold(
    model: SpaceRobotModel, q_from: np.ndarray, q4_fold: float, duration: float, step: float = PLAN_STEP_S
) -> JointPath:
    """Reactionless fold from ``q_from`` over [0, duration]: joint 4 on a quintic to
    ``q4_fold``, joints 1-3 by eq. (5), wrist fixed; integrated on the analytic model (RK4)."""
    check_positive(duration, "duration")
    j4 = FOLD_SPLIT.independent[0]
    delta4 = q4_fold - q_from[j4]
    fallbacks: set[str] = set()

    def rate(t: float, q: np.ndarray) -> np.ndarray:
        qdot, inverse = partitioned_compensation(
            model.arm_interference_inertia(q), FOLD_SPLIT, np.array([delta4 * quintic(t, duration)[1]])
        )
        if inverse.fallback:
            fallbacks.add(inverse.fallback.split(":")[0])
        return qdot

    times = np.linspace(0.0, duration, round(duration / step) + 1)
    qs, rates = [np.array(q_from, dtype=float)], [rate(0.0, q_from)]
    for t, h in zip(times[:-1], np.diff(times), strict=True):
        q, k1 = qs[-1], rates[-1]
        k2 = rate(t + h / 2, q + h / 2 * k1)
        k3 = rate(t + h / 2, q + h / 2 * k2)
        k4 = rate(t + h, q + h * k3)
        qs.append(q + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4))
        rates.append(rate(t + h, qs[-1]))
    fallback = f"{', '.join(sorted(fallbacks))}: damped least squares while planning the fold" if fallbacks else None
    return JointPath(times, np.array(qs), np.array(rates), fallback)


def three_phase_path(
    model: SpaceRobotModel,
    q_start: np.ndarray,
    q_goal: np.ndarray,
    q4_fold: float,
    durations: tuple[float, ...],
) -> list[JointPath]:
    """The paper's partial reactionless PTP (4.3) as three consecutive phases: the reactionless
    fold from the start, a quintic joint-space transfer between the folded configurations, and
    the time-reverse of the reactionless fold from the goal (so it ends on the goal);
    ``durations``: the three phases' (s)."""
    fold_s, transfer_s, unfold_s = durations
    fold = reactionless_fold(model, q_start, q4_fold, fold_s)
    goal_fold = reactionless_fold(model, q_goal, q4_fold, unfold_s)
    transfer = quintic_path(fold.q[-1], goal_fold.q[-1], fold_s, transfer_s)
    return [fold, transfer, goal_fold.reversed(fold_s + transfer_s)]


def phase_at(phases: list[JointPath], t: float) -> JointPath:
    """The phase of consecutive ``phases`` that runs at time ``t`` (the last one after the end)."""
    return next((path for path in phases if t < path.t[-1]), phases[-1])
