"""Expert-labelled episodes: one collected with an analytic expert asked at every observation,
and the aggregate an imitation run fits its actor on (saved as ``dataset.npz`` in its run folder).

:func:`collect_episode` records everything a demonstration dataset keeps
(:class:`EpisodeRecord`: the observations, the executed actions, rewards, endings and infos, and
the expert's action at every observation, the last included); :class:`Dataset` keeps the pairs
an actor is regressed on (each observation before the last and the expert's action there).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from rn_gym.agents.training.run_folder import NPZ_ERRORS, write_whole
from rn_gym.evaluation.rollout import ExpertMixture, Step, rollout

DATASET = "dataset.npz"
"""The aggregated dataset of an imitation run, in its run folder."""


@dataclass
class EpisodeRecord:
    """One episode as Minari keeps it: ``observations`` and ``infos`` have one entry more than
    ``actions`` (the reset's); ``expert_actions[t]`` is the expert's action at ``observations[t]``."""

    seed: int | None
    observations: list[np.ndarray] = field(default_factory=list)
    actions: list[np.ndarray] = field(default_factory=list)
    rewards: list[float] = field(default_factory=list)
    terminations: list[bool] = field(default_factory=list)
    truncations: list[bool] = field(default_factory=list)
    infos: list[dict[str, Any]] = field(default_factory=list)
    expert_actions: list[np.ndarray] = field(default_factory=list)

    def __len__(self) -> int:
        return len(self.actions)

    @property
    def episode_return(self) -> float:
        return float(np.sum(self.rewards))

    def labelled(self) -> tuple[np.ndarray, np.ndarray]:
        """The observations that were acted on and the expert's action at each."""
        return np.array(self.observations[:-1]), np.array(self.expert_actions[:-1])


class EpisodeRecorder:
    """The observer that keeps an :class:`EpisodeRecord`, with ``policy``'s expert asked at every
    observation (the final one included)."""

    def __init__(self, policy: ExpertMixture, seed: int | None) -> None:
        self.policy, self.record = policy, EpisodeRecord(seed)

    def on_reset(self, env: gym.Env, observation: np.ndarray, info: dict[str, Any]) -> None:
        self._observed(observation, info)

    def on_step(self, env: gym.Env, step: Step) -> None:
        self.record.actions.append(step.action)
        self.record.rewards.append(step.reward)
        self.record.terminations.append(step.terminated)
        self.record.truncations.append(step.truncated)
        self._observed(step.observation, step.info)

    def _observed(self, observation: np.ndarray, info: dict[str, Any]) -> None:
        self.record.observations.append(observation)
        self.record.infos.append(info)
        self.record.expert_actions.append(self.policy.label(observation))


def collect_episode(env: gym.Env, policy: ExpertMixture, seed: int | None = None) -> EpisodeRecord:
    """One episode of ``policy``, reset with ``seed``, and its expert's action at each of its
    observations (one :func:`~rn_gym.evaluation.rollout.rollout` with an :class:`EpisodeRecorder`)."""
    recorder = EpisodeRecorder(policy, seed)
    rollout(policy, env, seed, [recorder])
    return recorder.record


def dataset_file(path: Path) -> Path:
    """``path``'s dataset: the file itself, or the ``dataset.npz`` of a run folder."""
    file = path / DATASET if path.is_dir() else path
    if not file.is_file():
        raise ValueError(f"no dataset {file}: give a {DATASET} or a run folder of an imitation run")
    return file


@dataclass
class Dataset:
    """Expert-labelled episodes: the observations visited and the expert's action at each."""

    observations: list[np.ndarray] = field(default_factory=list)
    actions: list[np.ndarray] = field(default_factory=list)
    rounds: list[int] = field(default_factory=list)

    def __len__(self) -> int:
        return sum(len(obs) for obs in self.observations)

    def add(self, observations: np.ndarray, actions: np.ndarray, round_index: int) -> None:
        self.observations.append(np.asarray(observations, np.float32))
        self.actions.append(np.asarray(actions, np.float32))
        self.rounds.append(round_index)

    def arrays(self) -> tuple[np.ndarray, np.ndarray]:
        """Every observation and its expert action, stacked."""
        return np.concatenate(self.observations), np.concatenate(self.actions)

    def save(self, path: Path) -> None:
        """Write the dataset to ``path`` (``.npz``), whole or not at all."""
        observations, actions = self.arrays()
        starts = np.zeros(len(observations), bool)
        starts[np.cumsum([0, *(len(obs) for obs in self.observations[:-1])])] = True
        rounds = np.concatenate(
            [np.full(len(obs), r, np.int16) for obs, r in zip(self.observations, self.rounds, strict=True)]
        )
        write_whole(
            path,
            lambda buffer: np.savez_compressed(
                buffer, observations=observations, actions=actions, episode_starts=starts, rounds=rounds
            ),
        )

    def check_fits(self, env: gym.Env, source: str) -> None:
        """``ValueError`` unless the observations and actions have ``env``'s shapes."""
        observations, actions = self.arrays()
        shapes = observations.shape[1:], actions.shape[1:]
        if shapes != (env.observation_space.shape, env.action_space.shape) or len(observations) != len(actions):
            raise ValueError(
                f"{source} holds observations of shape {shapes[0]} and actions of shape {shapes[1]}, but "
                f"{getattr(env.spec, 'id', 'the env')} observes {env.observation_space.shape} and acts in "
                f"{env.action_space.shape}"
            )

    @classmethod
    def load(cls, path: Path, env: gym.Env) -> Dataset:
        """The dataset saved at ``path``; ``ValueError`` unless it holds observations and actions
        of ``env``'s shapes."""
        try:
            with np.load(path) as saved:
                observations, actions, starts = saved["observations"], saved["actions"], saved["episode_starts"]
                rounds = saved["rounds"] if "rounds" in saved else np.zeros(len(observations), np.int16)
        except NPZ_ERRORS as exc:
            raise ValueError(f"{path} is not a dataset of an imitation run: {exc}") from exc
        dataset = cls()
        bounds = [*np.flatnonzero(starts), len(observations)]
        for begin, end in itertools.pairwise(bounds):
            dataset.add(observations[begin:end], actions[begin:end], int(rounds[begin]))
        if not dataset.observations:
            raise ValueError(f"{path} holds no episodes")
        dataset.check_fits(env, str(path))
        return dataset
