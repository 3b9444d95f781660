"""Analytic controllers as policies on env observations, with SB3's ``predict`` signature.

:class:`ControllerPolicy` decodes each observation into a
:class:`~rn_gym.control.control_input.ControlInput` (using the env's
:class:`~rn_gym.envs.layout.ObservationLayout`), asks its controller for joint rates and returns
them as the env's action (rates over the speed limits, actuated joints only). It offers
``predict(obs, state=None, episode_start=None, deterministic=True) -> (action, state)``, so
``stable_baselines3.common.evaluation.evaluate_policy`` and
:func:`rn_gym.evaluation.episodes.evaluate` accept it, on one env or on a vectorised env (one
controller per sub-env). Its controllers use the analytic model of the env's own (nominal) robot.

Decoding: joint angles come back from their sin and cos, unwrapped from step to step so they
stay continuous (the controllers plan in joint space); time from the fraction left. An episode
starts where the observation's time is zero, so ``episode_start`` is not needed (accepted and
ignored). Use it with ``action_mode="joint_velocity"``, the default.

Sample and hold: the env holds each action for ``control_dt`` (50 ms at the defaults), while
the controllers are continuous-time laws: the policy asks its controller at the middle of the
hold (:meth:`~rn_gym.control.control_input.ControlInput.at_midpoint`).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from rn_gym.baselines import Controller, check_controller_task, make_controller
from rn_gym.control.control_input import ControlInput
from rn_gym.envs.layout import ObservationLayout
from rn_gym.physics.model import SpaceRobotModel
from rn_gym.physics.params import DEFAULT_ROBOT, RobotParams


def _wrap(angle: np.ndarray) -> np.ndarray:
    return (angle + np.pi) % (2.0 * np.pi) - np.pi


class _Decoder:
    """Turns one sub-env's observations into ControlInputs, keeping the unwrapped joint angles."""

    def __init__(self, layout: ObservationLayout) -> None:
        self.layout = layout
        self.q: np.ndarray | None = None

    def field(self, obs: np.ndarray, name: str) -> np.ndarray | None:
        """The field ``name`` of ``obs`` (``None`` where the task has no such field)."""
        where = self.layout.slices.get(name)
        return None if where is None else obs[where].astype(float)

    def common(self, obs: np.ndarray, name: str) -> np.ndarray:
        """A field every task has."""
        return obs[self.layout.slices[name]].astype(float)

    def __call__(self, obs: np.ndarray) -> tuple[ControlInput, bool]:
        """The ControlInput of ``obs``, and whether ``obs`` starts an episode."""
        layout = self.layout
        t = layout.duration * (1.0 - float(obs[layout.slices["time_left"]][0]))
        start = t <= 0.0 or self.q is None
        q_wrapped = np.arctan2(self.common(obs, "joint_sin"), self.common(obs, "joint_cos"))
        self.q = q_wrapped if start or self.q is None else self.q + _wrap(q_wrapped - self.q)
        goal_error = self.field(obs, "joint_goal_error")
        return ControlInput(
            t=max(t, 0.0),
            q=self.q.copy(),
            qdot=self.common(obs, "joint_velocity") * layout.velocity_limit,
            orientation_error_base=self.field(obs, "orientation_error_base"),
            angular_velocity_ref_base=self.field(obs, "angular_velocity_ref_base"),
            q_goal=None if goal_error is None else self.q + goal_error,
        ), start


class ControllerPolicy:
    """An analytic controller acting on env observations through SB3's ``predict``.

    Args:
        make_controller: builds a fresh controller (one per sub-env of a vectorised env).
        layout: the env's observation layout (``env.unwrapped.layout``).
    """

    def __init__(self, make_controller: Callable[[], Controller], layout: ObservationLayout) -> None:
        self.make_controller = make_controller
        self.layout = layout
        self._velocity_limit_actuated = layout.velocity_limit[list(layout.actuated_joints)]
        self._workers: list[tuple[Controller, _Decoder]] = []

    @classmethod
    def for_layout(
        cls, name: str, layout: ObservationLayout, robot: RobotParams = DEFAULT_ROBOT, **options: Any
    ) -> ControllerPolicy:
        """The registered controller ``name`` (``rn_gym.baselines.CONTROLLERS``) on the analytic
        model of ``robot``, built with ``options``; path trackers plan over the episode.
        ``ValueError`` unless the controller serves the layout's task."""
        check_controller_task(name, layout.task)
        model = SpaceRobotModel(robot)
        options = {"duration": layout.duration, **options}
        return cls(lambda: make_controller(name, model, layout.task, **options), layout)

    @classmethod
    def for_env(cls, name: str, env: Any, **options: Any) -> ControllerPolicy:
        """As :meth:`for_layout`, reading the layout and the nominal robot from a Gymnasium env
        or an SB3 VecEnv."""
        if hasattr(env, "get_attr"):
            layout, robot = env.get_attr("layout")[0], env.get_attr("robot_params")[0]
        else:
            layout, robot = env.unwrapped.layout, env.unwrapped.robot_params
        return cls.for_layout(name, layout, robot, **options)

    @property
    def controllers(self) -> list[Controller]:
        """The controllers built so far, one per sub-env (empty before the first ``predict``)."""
        return [controller for controller, _ in self._workers]

    def predict(
        self,
        observation: np.ndarray,
        state: Any = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = True,
    ) -> tuple[np.ndarray, Any]:
        """Actions for one observation (shape ``(n,)``) or a batch (``(n_envs, n)``); ``state``
        is passed through."""
        obs = np.asarray(observation)
        if obs.shape[-1] != self.layout.size or obs.ndim not in (1, 2):
            raise ValueError(
                f"observation must have shape ({self.layout.size},) or (n_envs, {self.layout.size}), got {obs.shape}"
            )
        batch = obs.reshape(-1, self.layout.size)
        while len(self._workers) < len(batch):
            self._workers.append((self.make_controller(), _Decoder(self.layout)))
        actions = np.stack([self._act(worker, row) for worker, row in zip(self._workers, batch, strict=False)])
        return (actions if obs.ndim == 2 else actions[0]), state

    def _act(self, worker: tuple[Controller, _Decoder], obs: np.ndarray) -> np.ndarray:
        controller, decode = worker
        inp, start = decode(obs)
        if start:
            controller.reset(inp)
        qdot = controller.command(inp.at_midpoint(self.layout.control_dt))
        action = qdot[list(self.layout.actuated_joints)] / self._velocity_limit_actuated
        return np.clip(action, -1.0, 1.0).astype(np.float32)


class _ActionPerObservation:
    """A policy that ignores what it observes: one :meth:`action` per observation, with SB3's
    ``predict`` (a batch of ``(n_envs, n)`` observations gets ``n_envs`` actions)."""

    def action(self) -> np.ndarray:
        raise NotImplementedError

    def predict(
        self,
        observation: np.ndarray,
        state: Any = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = True,
    ) -> tuple[np.ndarray, Any]:
        obs = np.asarray(observation)
        if obs.ndim == 2:
            return np.stack([self.action() for _ in obs]), state
        return self.action(), state


class RandomPolicy(_ActionPerObservation):
    """Seeded uniform random actions of ``action_space``: the floor a benchmark's scores are read
    against."""

    def __init__(self, action_space: Any, seed: int) -> None:
        self.action_space = action_space
        self.action_space.seed(seed)

    def action(self) -> np.ndarray:
        return self.action_space.sample()


class ZeroPolicy(_ActionPerObservation):
    """Zero actions (the arm held still, in any action mode)."""

    def __init__(self, action_space: Any) -> None:
        self.shape = action_space.shape

    def action(self) -> np.ndarray:
        return np.zeros(self.shape, np.float32)
