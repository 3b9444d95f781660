"""One episode recorded step by step, and the benchmark's metrics over such episodes.

:class:`TrajectoryRecorder` is the :func:`~rn_gym.evaluation.rollout.rollout` observer that
keeps, at the reset and after every step, the time, the base deviation (rotation vector on
the initial base axes, deg), the task error (the env's ``error_key``), the joint angles and the
measured joint rates (from the env's :attr:`~rn_gym.envs.space_robot_env.SpaceRobotEnv.robot_state`).
:func:`episode_metrics` reduces one trajectory to the numbers of the one metric set,
:data:`~rn_gym.evaluation.episodes.METRICS`;
:func:`metrics_with_intervals` gives each one's mean over episodes with its 95% bootstrap interval.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np

from rn_gym.envs.paper_tasks.task import ATTITUDE_TOLERANCE_DEG
from rn_gym.evaluation.episodes import METRICS, Predictor, task_error_key
from rn_gym.evaluation.rollout import Step, rollout
from rn_gym.evaluation.statistics import bootstrap_ci


@dataclass(frozen=True)
class Trajectory:
    """One episode: ``n`` steps, arrays of ``n + 1`` rows (the reset's first)."""

    seed: int
    t: np.ndarray
    base_deviation_deg_xyz: np.ndarray
    task_error: np.ndarray
    q: np.ndarray
    qdot: np.ndarray
    reward: np.ndarray  # one per step
    peak_base_deviation_deg: float  # the env's info["peak_base_deviation_deg"] at the end
    success: bool
    collision: bool
    error_key: str
    reset_observation: np.ndarray
    robot_digest: str  # sha256 of the simulated robot's parameters (perturbed under model_error)

    @property
    def length(self) -> int:
        return len(self.t) - 1


class TrajectoryRecorder:
    """The observer that keeps an episode's :class:`Trajectory`."""

    def on_reset(self, env: gym.Env, observation: np.ndarray, info: dict[str, Any]) -> None:
        self.error_key = task_error_key(env)
        self.reset_observation, self.digest = observation.copy(), robot_digest(env)
        self.rows, self.info = [_row(env, info, self.error_key)], info
        self.rewards: list[float] = []

    def on_step(self, env: gym.Env, step: Step) -> None:
        self.rows.append(_row(env, step.info, self.error_key))
        self.rewards.append(step.reward)
        self.info = step.info

    def trajectory(self, seed: int) -> Trajectory:
        """The episode recorded, as a :class:`Trajectory` of the episode seeded ``seed``."""
        t, deviation, error, q, qdot = (np.array(column) for column in zip(*self.rows, strict=True))
        info = self.info
        return Trajectory(
            seed,
            t,
            deviation,
            error,
            q,
            qdot,
            np.array(self.rewards),
            float(info["peak_base_deviation_deg"]),
            bool(info["is_success"]),
            bool(info["collision"]),
            self.error_key,
            self.reset_observation,
            self.digest,
        )


def record_trajectory(
    policy: Predictor, env: gym.Env, seed: int, options: dict[str, Any] | None = None, deterministic: bool = True
) -> Trajectory:
    """Reset ``env`` with ``seed`` and ``options``, run ``policy`` to the episode's end, record it."""
    recorder = TrajectoryRecorder()
    rollout(policy, env, seed, [recorder], options, deterministic)
    return recorder.trajectory(seed)


def robot_digest(env: gym.Env) -> str:
    """A digest of the robot ``env`` simulates this episode (its parameters, perturbed or not)."""
    params = env.unwrapped.sim.params.to_dict()  # type: ignore[attr-defined]
    return hashlib.sha256(json.dumps(params, sort_keys=True).encode()).hexdigest()


def _row(env: gym.Env, info: dict[str, Any], error_key: str) -> tuple[Any, ...]:
    state = env.unwrapped.robot_state  # type: ignore[attr-defined]
    return state.t, np.asarray(info["base_deviation_deg_xyz"]), info[error_key], state.q.copy(), state.qdot.copy()


def episode_metrics(trajectory: Trajectory) -> dict[str, float]:
    """The numbers of :data:`~rn_gym.evaluation.episodes.METRICS` for one episode (over its steps,
    the reset excluded)."""
    deviation = np.abs(trajectory.base_deviation_deg_xyz[1:])
    total = np.linalg.norm(trajectory.base_deviation_deg_xyz[1:], axis=1)
    dt = np.diff(trajectory.t)
    metrics = {
        "success_rate": float(trajectory.success),
        "final_task_error": float(trajectory.task_error[-1]),
        "peak_base_deviation_deg": trajectory.peak_base_deviation_deg,
        "rms_base_deviation_deg": float(np.sqrt(np.mean(total**2))),
        "fraction_within_tolerance": float(np.mean(total <= ATTITUDE_TOLERANCE_DEG)),
        "collision_rate": float(trajectory.collision),
        "episode_length": float(trajectory.length),
        "joint_path_length_rad": float(np.abs(np.diff(trajectory.q, axis=0)).sum()),
        "control_effort": float(np.sum(np.sum(trajectory.qdot[1:] ** 2, axis=1) * dt)),
    }
    for axis, name in enumerate("xyz"):
        metrics[f"peak_base_deviation_deg_{name}"] = float(deviation[:, axis].max())
        metrics[f"rms_base_deviation_deg_{name}"] = float(np.sqrt(np.mean(deviation[:, axis] ** 2)))
    return {key: metrics[key] for key, _ in METRICS}


def metrics_with_intervals(trajectories: list[Trajectory]) -> dict[str, dict[str, Any]]:
    """Each metric's mean over the episodes with its 95% bootstrap interval (10,000 resamples, seeded)."""
    per_episode = [episode_metrics(trajectory) for trajectory in trajectories]
    result = {}
    for key, _ in METRICS:
        values = [metrics[key] for metrics in per_episode]
        result[key] = {"mean": float(np.mean(values)), "ci95": list(bootstrap_ci(values))}
    return result
