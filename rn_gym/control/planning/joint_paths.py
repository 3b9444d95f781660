"""Joint paths planned on the analytic model: quintic joint-space lines and the reactionless fold
of paper 4.3 (joint 4 independent, joints 1-3 compensating by eq. 5, wrist fixed), and the
paper's three-phase PTP path built of them, planned whole or as a tracker reaches each phase."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Protocol, TypeVar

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
        return _interpolate(self.t, self.q, t), _interpolate(self.t, self.qdot, t)

    def reversed(self, t_start: float) -> JointPath:
        """The same path run backwards, starting at ``t_start``."""
        return JointPath(_reversed_times(self.t, t_start), self.q[::-1], -self.qdot[::-1], self.fallback)


class Phase(Protocol):
    """What a path tracker reads of a planned phase: its sample times, its reference at a time,
    and the fallback met while planning it."""

    @property
    def t(self) -> np.ndarray: ...

    @property
    def fallback(self) -> str | None: ...

    def at(self, t: float) -> tuple[np.ndarray, np.ndarray]: ...


_P = TypeVar("_P", bound=Phase)


def _sample_times(duration: float, step: float) -> np.ndarray:
    """The sample times of a planned path over [0, duration], every ``step`` s."""
    return np.linspace(0.0, duration, round(duration / step) + 1)


def _reversed_times(t: np.ndarray, t_start: float) -> np.ndarray:
    """The times of a path sampled at ``t`` run backwards from ``t_start``."""
    return t_start + t[-1] - t[::-1]


def _interpolate(t: np.ndarray, values: np.ndarray, at: float) -> np.ndarray:
    """Each column of ``values`` (sampled at ``t``) linearly interpolated at ``at``."""
    return np.array([np.interp(at, t, column) for column in values.T])


def quintic_path(
    q_from: np.ndarray, q_to: np.ndarray, t_start: float, duration: float, step: float = PLAN_STEP_S
) -> JointPath:
    """Straight joint-space line with quintic time scaling, sampled every ``step`` s."""
    check_positive(duration, "duration")
    times = _sample_times(duration, step)
    scaling = np.array([quintic(t, duration) for t in times])
    delta = q_to - q_from
    return JointPath(times + t_start, q_from + np.outer(scaling[:, 0], delta), np.outer(scaling[:, 1], delta))


def reactionless_fold(
    model: SpaceRobotModel, q_from: np.ndarray, q4_fold: float, duration: float, step: float = PLAN_STEP_S
) -> JointPath:
    """Reactionless fold from ``q_from`` over [0, duration]: joint 4 on a quintic to
    ``q4_fold``, joints 1-3 by eq. (5), wrist fixed; integrated on the analytic model (RK4)."""
    return FoldIntegration(model, q_from, q4_fold, duration, step).path()


class FoldIntegration:
    """The RK4 integration of :func:`reactionless_fold`, run only as far as it is asked
    (:meth:`advance`): the samples it has are those the whole integration gives, bit for bit."""

    def __init__(
        self, model: SpaceRobotModel, q_from: np.ndarray, q4_fold: float, duration: float, step: float = PLAN_STEP_S
    ) -> None:
        check_positive(duration, "duration")
        self.model, self.duration = model, duration
        self.delta4 = q4_fold - q_from[FOLD_SPLIT.independent[0]]
        self.times = _sample_times(duration, step)
        self.q = np.empty((len(self.times), len(q_from)))
        self.qdot = np.empty_like(self.q)
        self.m_wm = np.empty((len(self.times), 3, len(q_from)))  # M~wm at each sample
        self.samples = 1  # the samples integrated so far
        self.fallbacks: set[str] = set()
        self.q[0] = q_from
        self._sample(0, 0.0)

    def rate(self, t: float, q: np.ndarray) -> np.ndarray:
        """Eq. (5)'s joint rates at ``q`` with joint 4 at its quintic's rate at ``t``."""
        return self._rate(t, self.model.arm_interference_inertia(q))

    def _rate(self, t: float, m_wm: np.ndarray) -> np.ndarray:
        """:meth:`rate` at a configuration whose ``M~wm`` is ``m_wm``."""
        qdot, inverse = partitioned_compensation(
            m_wm, FOLD_SPLIT, np.array([self.delta4 * quintic(t, self.duration)[1]])
        )
        if inverse.fallback:
            self.fallbacks.add(inverse.fallback.split(":")[0])
        return qdot

    def advance(self, samples: int) -> None:
        """Integrate until the first ``samples`` samples are there (all of them at most)."""
        times = self.times
        for i in range(self.samples - 1, min(samples, len(times)) - 1):
            t, h = times[i], times[i + 1] - times[i]
            q, k1 = self.q[i], self.qdot[i]
            k2 = self.rate(t + h / 2, q + h / 2 * k1)
            k3 = self.rate(t + h / 2, q + h / 2 * k2)
            k4 = self.rate(t + h, q + h * k3)
            self.q[i + 1] = q + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
            self._sample(i + 1, t + h)
            self.samples = i + 2

    def _sample(self, i: int, t: float) -> None:
        """The rates at sample ``i`` (time ``t``), whose angles are integrated, and its ``M~wm``."""
        self.m_wm[i] = self.model.arm_interference_inertia(self.q[i])
        self.qdot[i] = self._rate(t, self.m_wm[i])

    @property
    def fallback(self) -> str | None:
        """The fallbacks met so far, as :attr:`JointPath.fallback` words them."""
        if not self.fallbacks:
            return None
        return f"{', '.join(sorted(self.fallbacks))}: damped least squares while planning the fold"

    def path(self) -> JointPath:
        """The whole fold."""
        self.advance(len(self.times))
        return JointPath(self.times, self.q, self.qdot, self.fallback)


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


def phase_at(phases: Sequence[_P], t: float) -> _P:
    """The phase of consecutive ``phases`` that runs at time ``t`` (the last one after the end)."""
    return next((path for path in phases if t < path.t[-1]), phases[-1])


class GrowingFold:
    """A reactionless fold integrated as far as it is read: :meth:`at` integrates up to the
    samples around ``t`` and gives the values :func:`reactionless_fold`'s whole path gives
    there; ``fallback`` names the fallbacks met so far."""

    def __init__(self, fold: FoldIntegration) -> None:
        self.fold, self.t = fold, fold.times

    @property
    def fallback(self) -> str | None:
        return self.fold.fallback

    def at(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """(q_ref, qdot_ref) at ``t``: np.interp reads only the samples around ``t``, so the
        integrated ones give the whole path's values."""
        fold = self.fold
        fold.advance(int(np.searchsorted(self.t, t, side="right")) + 1)
        n = fold.samples
        return _interpolate(self.t[:n], fold.q[:n], t), _interpolate(self.t[:n], fold.qdot[:n], t)


class DeferredPath:
    """A phase whose times are known at once and whose path is made when first read."""

    def __init__(self, t: np.ndarray, make: Callable[[], JointPath]) -> None:
        self.t, self._make = t, make
        self._path: JointPath | None = None

    def _whole(self) -> JointPath:
        if self._path is None:
            self._path = self._make()
        return self._path

    @property
    def fallback(self) -> str | None:
        return self._whole().fallback

    def at(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        return self._whole().at(t)


def three_phase_path_as_reached(
    model: SpaceRobotModel,
    q_start: np.ndarray,
    q_goal: np.ndarray,
    q4_fold: float,
    durations: tuple[float, ...],
) -> list[Phase]:
    """:func:`three_phase_path`'s phases with the same values, planned as a tracker reaches
    them: the fold integrated as far as it is read, the transfer and the unfold (which need both
    folds whole) made when first read. An episode that ends early never plans the rest, and a
    reset costs nothing of the plan; the fold's ``fallback`` names those met so far."""
    fold_s, transfer_s, unfold_s = durations
    fold = FoldIntegration(model, q_start, q4_fold, fold_s)
    goal_fold = FoldIntegration(model, q_goal, q4_fold, unfold_s)
    transfer = DeferredPath(
        _sample_times(transfer_s, PLAN_STEP_S) + fold_s,
        lambda: quintic_path(fold.path().q[-1], goal_fold.path().q[-1], fold_s, transfer_s),
    )
    unfold = DeferredPath(
        _reversed_times(goal_fold.times, fold_s + transfer_s), lambda: goal_fold.path().reversed(fold_s + transfer_s)
    )
    return [GrowingFold(fold), transfer, unfold]
