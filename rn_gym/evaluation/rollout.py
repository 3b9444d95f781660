"""One episode of a policy on an env, stepped in one place; what is kept of it is up to its observers.

:func:`rollout` resets the env with a seed, asks the policy (SB3's ``predict``) at every
observation but the last and steps the env until the episode ends. Each :class:`Observer` is told
of the reset and of every step, and keeps what its purpose needs: the episode's statistics
(:class:`~rn_gym.evaluation.episodes.EpisodeStatistics`), its trajectory
(:class:`~rn_gym.evaluation.trajectory.TrajectoryRecorder`), frames for a video, the expert's
labels for a dataset. Mixtures of an expert and a learner (DAgger's rounds, noisy demonstrations)
are policies (:class:`ExpertMixture`), not variants of the loop.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any, Protocol

import gymnasium as gym
import numpy as np

if TYPE_CHECKING:
    from rn_gym.evaluation.episodes import Predictor


class Observer(Protocol):
    """What listens to a rollout: told of the reset, then of every step."""

    def on_reset(self, env: gym.Env, observation: np.ndarray, info: dict[str, Any]) -> None: ...

    def on_step(self, env: gym.Env, step: Step) -> None: ...


class Step:
    """One step of a rollout: the action executed and what the env returned for it."""

    __slots__ = ("action", "info", "observation", "reward", "terminated", "truncated")

    def __init__(
        self,
        action: np.ndarray,
        observation: np.ndarray,
        reward: float,
        terminated: bool,
        truncated: bool,
        info: dict[str, Any],
    ) -> None:
        self.action, self.observation, self.reward = action, observation, reward
        self.terminated, self.truncated, self.info = terminated, truncated, info

    @property
    def done(self) -> bool:
        return bool(self.terminated or self.truncated)


def rollout(
    policy: Predictor,
    env: gym.Env,
    seed: int | None,
    observers: Sequence[Observer] = (),
    options: dict[str, Any] | None = None,
    deterministic: bool = True,
) -> int:
    """Reset ``env`` with ``seed`` and ``options``, step ``policy`` to the episode's end, telling
    ``observers`` of the reset and of each step; returns the number of steps."""
    obs, info = env.reset(seed=seed, options=options)
    for observer in observers:
        observer.on_reset(env, obs, info)
    steps, done = 0, False
    while not done:
        action, _ = policy.predict(obs, deterministic=deterministic)
        obs, reward, terminated, truncated, info = env.step(action)
        step = Step(action, obs, float(reward), bool(terminated), bool(truncated), info)
        for observer in observers:
            observer.on_step(env, step)
        steps, done = steps + 1, step.done
    return steps


class ExpertMixture:
    """A policy mixing an analytic expert and a learner, with the expert asked once at every
    observation (:meth:`label`) whoever acts.

    At each step the expert acts with probability ``beta`` (always when ``learner`` is ``None``),
    with Gaussian noise of standard deviation ``noise`` added to what is executed (clipped to
    [-1, 1]); otherwise the learner acts (deterministic). The executed action is float32."""

    def __init__(
        self,
        expert: Predictor,
        learner: Predictor | None = None,
        beta: float = 1.0,
        noise: float = 0.0,
        rng: np.random.Generator | None = None,
    ) -> None:
        self.expert, self.learner, self.beta, self.noise = expert, learner, beta, noise
        self.rng = np.random.default_rng() if rng is None else rng
        self._labelled: tuple[np.ndarray, np.ndarray] | None = None

    def label(self, observation: np.ndarray) -> np.ndarray:
        """The expert's action at ``observation`` (asked once per observation)."""
        if self._labelled is None or self._labelled[0] is not observation:
            self._labelled = (observation, self.expert.predict(observation)[0])
        return self._labelled[1]

    def predict(self, observation: np.ndarray, *_: Any, **__: Any) -> tuple[np.ndarray, None]:
        """The action executed at ``observation`` (SB3's signature; who acts is the mixture's draw)."""
        label = self.label(observation)
        if self.learner is None or self.rng.random() < self.beta:
            action = label
            if self.noise:
                action = np.clip(label + self.noise * self.rng.standard_normal(label.shape), -1.0, 1.0)
        else:
            action, _ = self.learner.predict(observation, deterministic=True)
        return np.asarray(action, np.float32), None
