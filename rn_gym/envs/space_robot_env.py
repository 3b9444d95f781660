"""The base of every rn-gym environment: the simulator, a task, the action modes, the reward and
the info.

Data flows one way: the env steps :class:`~rn_gym.physics.simulator.FreeFloatingSimulator` (the
*simulated* robot, perturbed per episode under ``model_error``), reads its state once per control
step into a :class:`~rn_gym.physics.robot_state.RobotState`, and hands that to its
:class:`~rn_gym.envs.paper_tasks.task.Task`, which supplies the task part of the observation, the task
error and the success test. An :class:`~rn_gym.envs.action_modes.ActionMode` turns each action
into the joint-rate command; the env's analytic model (:class:`~rn_gym.physics.model.SpaceRobotModel`
of its nominal robot) serves the ``null_space`` and ``residual`` modes.

Frames: the base starts unrotated at the origin, so the world frame *is* the initial base frame;
"base frame" is the current base frame.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, ClassVar, NoReturn

import gymnasium as gym
import numpy as np

from rn_gym.envs.action_modes import ACTION_MODES, DEFAULT_ACTION_MODE, Actuation
from rn_gym.envs.choices import CAMERAS, PAPER_SCENARIO, RANDOM_SCENARIO, SCENARIOS, check_choice
from rn_gym.envs.docstrings import fill_shared_sections
from rn_gym.envs.layout import ObservationLayout, write_observation
from rn_gym.envs.model_error import perturbed_robot
from rn_gym.envs.paper_tasks.task import (
    ATTITUDE_TOLERANCE_DEG,
    FULL_TASK_COST,
    MIN_START_CLEARANCE_M,
    Task,
    TaskReading,
)
from rn_gym.physics.model import SpaceRobotModel
from rn_gym.physics.params import RobotParams
from rn_gym.physics.robot_state import RobotState, read_state
from rn_gym.physics.simulator import FreeFloatingSimulator
from rn_gym.validation import check_nonnegative, check_positive, check_vector

DEFAULT_CONTROL_HZ = 20.0
"""The control rate (Hz) an env runs at unless told otherwise."""


class SpaceRobotEnv(gym.Env[np.ndarray, np.ndarray]):
    """Base env; the task envs' docstrings document spaces, rewards and arguments.

    An episode lasts its task's duration at any control rate: the env truncates it itself
    (registration sets no ``max_episode_steps``; one passed to ``gym.make`` still applies).
    """

    metadata: dict[str, Any] = {"render_modes": ["rgb_array"], "render_fps": 20}  # noqa: RUF012 - gymnasium's
    task_class: ClassVar[type[Task]]
    null_space_peaks_deg: ClassVar[tuple[float, float]]  # the docstring's v1 entry: the peaks in v0, then v1

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        if cls.__doc__:
            cls.__doc__ = fill_shared_sections(
                cls.__doc__, cls.task_class, DEFAULT_CONTROL_HZ, cls.null_space_peaks_deg
            )

    def __init__(
        self,
        render_mode: str | None = None,
        physics_hz: float = 240.0,
        control_hz: float = DEFAULT_CONTROL_HZ,
        model_error: float = 0.0,
        action_mode: str = DEFAULT_ACTION_MODE,
        task_weight: float = 1.0,
        attitude_weight: float = 0.1,
        action_weight: float = 0.01,
        max_base_deviation_deg: float = 45.0,
        residual_scale: float = 0.2,
        robot: Mapping[str, Any] | None = None,
        camera: str = CAMERAS[0],
        width: int = 480,
        height: int = 360,
    ) -> None:
        for name, value in {
            "physics_hz": physics_hz,
            "control_hz": control_hz,
            "width": width,
            "height": height,
            "max_base_deviation_deg": max_base_deviation_deg,
        }.items():
            check_positive(value, name)
        for name, value in {
            "model_error": model_error,
            "task_weight": task_weight,
            "attitude_weight": attitude_weight,
            "action_weight": action_weight,
            "residual_scale": residual_scale,
        }.items():
            check_nonnegative(value, name)
        substeps = round(physics_hz / control_hz)
        if substeps < 1 or not np.isclose(substeps * control_hz, physics_hz):
            raise ValueError(f"physics_hz ({physics_hz}) must be a whole multiple of control_hz ({control_hz})")
        if model_error >= 1.0:
            raise ValueError(f"model_error must be in [0, 1), got {model_error}")
        check_choice(action_mode, tuple(ACTION_MODES), "action_mode")
        check_choice(render_mode, (None, *self.metadata["render_modes"]), "render_mode")
        check_choice(camera, CAMERAS, "camera")
        if robot is not None and not isinstance(robot, Mapping):
            raise ValueError(f"robot must be a mapping of robot parameters (RobotParams.to_dict()), got {robot!r}")
        self.metadata = {**self.metadata, "render_fps": control_hz}
        self.render_mode = render_mode
        self.control_dt = 1.0 / control_hz
        self.substeps = substeps
        self.steps_per_episode = round(self.task_class.duration * control_hz)
        self.model_error = model_error
        self.action_mode = action_mode
        self.weights = (task_weight, attitude_weight, action_weight)
        self.max_base_deviation_deg = max_base_deviation_deg
        self.camera, self.width, self.height = camera, int(width), int(height)

        self.robot_params = RobotParams.from_dict(robot)  # nominal: what the analytic model knows
        self.model = SpaceRobotModel(self.robot_params)
        self.sim = FreeFloatingSimulator(self.robot_params, physics_hz)
        self.task = self.task_class(self.model)
        self.layout = ObservationLayout.of(self.task_class, self.control_dt, self.sim.velocity_limit)
        actuation = Actuation(self.model, self.task, self.sim.velocity_limit, self.control_dt)
        self._action_mode = ACTION_MODES[action_mode].for_env(actuation, residual_scale)
        self.action_space = gym.spaces.Box(-1.0, 1.0, (len(self.task.actuated_joints),), np.float32)
        self.observation_space = gym.spaces.Box(-self.layout.high, self.layout.high, dtype=np.float32)
        self._state: RobotState | None = None
        self._peak_deviation_deg = 0.0
        self._steps = 0

    # ------------------------------------------------------------------ gymnasium API
    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        paper = self._parse_options(options)
        # one draw seeds the model error, so the scenario's draws do not depend on model_error
        error_rng = np.random.default_rng(int(self.np_random.integers(2**63)))
        if self.model_error > 0:
            self.sim.rebuild(perturbed_robot(self.robot_params, self.model_error, error_rng))
        q_start = self.task.sample(self.np_random, paper, self._is_clear)
        self.sim.reset(q_start)
        self._steps = 0
        self._state = read_state(self.sim, 0.0)
        self.task.begin(self._state)
        self._action_mode.begin(self._state)
        self._peak_deviation_deg = 0.0
        reading = self.task.read(self._state, time_up=False)
        _, terms = self._get_rew(reading, 0.0, None, failed=False)
        return self._observe(self._state, reading), self._info(self._state, reading, self.sim.detect_contact(), terms)

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        if self._state is None:
            raise RuntimeError("call reset() before step()")
        action = np.minimum(np.maximum(check_vector(action, len(self._action_mode.actuated), "action"), -1.0), 1.0)
        state = self._state
        self.sim.servo(
            self._action_mode.command(action, state), self.substeps, (state.q.tolist(), tuple(state.qdot.tolist()))
        )
        self._steps += 1
        state = self._state = read_state(self.sim, self._steps * self.control_dt)
        collision = self.sim.in_contact()
        deviation_deg = state.base_deviation_deg
        self._peak_deviation_deg = max(self._peak_deviation_deg, deviation_deg)
        time_up = self._steps >= self.steps_per_episode
        reading = self.task.read(state, time_up)
        failed = bool(collision or deviation_deg > self.max_base_deviation_deg)
        terminated = failed or bool(self.task.ends_on_goal and reading.goal_met)
        reward, terms = self._get_rew(reading, deviation_deg, action, failed)
        info = self._info(state, reading, collision, terms)
        return self._observe(state, reading), reward, terminated, bool(time_up and not terminated), info

    @property
    def robot_state(self) -> RobotState:
        """The simulated robot's state after the last reset or step (what the observation and
        ``info`` were made from): for evaluators that need more than the observation."""
        if self._state is None:
            raise RuntimeError("call reset() before reading robot_state")
        return self._state

    def render(self) -> np.ndarray | None:  # rgb_array only
        if self.render_mode != "rgb_array":
            return None
        return self.sim.render(self.width, self.height, camera=self.camera)  # type: ignore[arg-type]

    def close(self) -> None:
        self.sim.close()

    def __reduce_ex__(self, protocol: object) -> NoReturn:
        """Refuse ``copy.copy``, ``copy.deepcopy`` and ``pickle`` (of the env and of any wrapper
        holding it): a copy would drive the same pybullet client as the original, and a copy of
        the client closes it when dropped. A second env is made, not copied."""
        raise TypeError(
            f"an rn-gym env ({type(self).__name__}) owns a pybullet client and cannot be copied or pickled: "
            "make another with gym.make(env.spec) and reset it with the same seed"
        )

    # ------------------------------------------------------------------ reward
    def _get_rew(
        self, reading: TaskReading, deviation_deg: float, action: np.ndarray | None, failed: bool
    ) -> tuple[float, dict[str, float]]:
        """The reward and its terms (``reward_task``, ``reward_attitude``, ``reward_action``).

        Every term is a cost, so a failure ending must never pay: it charges the episode's
        remaining steps at the task's full cost (the task failed throughout) and at this step's
        base deviation. ``action`` is ``None`` at reset, where every term is 0."""
        if action is None:
            return 0.0, {"reward_task": 0.0, "reward_attitude": 0.0, "reward_action": 0.0}
        steps_left = self.steps_per_episode - self._steps if failed else 0
        task_weight, attitude_weight, action_weight = self.weights
        terms = {
            "reward_task": -task_weight * (reading.cost + steps_left * max(reading.cost, FULL_TASK_COST)),
            "reward_attitude": -attitude_weight * deviation_deg / ATTITUDE_TOLERANCE_DEG * (1 + steps_left),
            "reward_action": -action_weight * float(np.add.reduce(action * action) / action.size),  # np.mean's sum
        }
        return float(sum(terms.values())), terms

    # ------------------------------------------------------------------ parts
    def _parse_options(self, options: dict[str, Any] | None) -> bool:
        """Whether the episode is the paper's scenario (``options={"scenario": "paper"}``)."""
        options = {} if options is None else options
        if not isinstance(options, dict):
            raise ValueError(f"reset options must be a dict such as {{'scenario': 'paper'}}, got {options!r}")
        unknown = set(options) - {"scenario"}
        if unknown:
            raise ValueError(f"unknown reset options {sorted(unknown)}; the only option is 'scenario'")
        scenario = options.get("scenario", RANDOM_SCENARIO)
        check_choice(scenario, SCENARIOS, "options['scenario']")
        return scenario == PAPER_SCENARIO

    def _is_clear(self, q: np.ndarray) -> bool:
        self.sim.reset(q)
        return self.sim.clearance(MIN_START_CLEARANCE_M) >= MIN_START_CLEARANCE_M

    def _observe(self, state: RobotState, reading: TaskReading) -> np.ndarray:
        """The observation of the layout, in one compiled call
        (:func:`~rn_gym.envs.layout.write_observation`)."""
        observation = np.empty(self.layout.size, dtype=np.float32)
        write_observation(
            state.q,
            state.qdot,
            self.sim.velocity_limit,
            state.base_deviation_deg_xyz,
            state.base_angular_velocity_base,
            max(0.0, 1.0 - state.t / self.task.duration),
            reading.observation,
            self.layout.high,
            observation,
        )
        return observation

    def _info(
        self, state: RobotState, reading: TaskReading, collision: bool, terms: dict[str, float]
    ) -> dict[str, Any]:
        gate = self.task.attitude_gate_deg
        success = reading.goal_met and not collision and (gate is None or self._peak_deviation_deg <= gate)
        return {
            "is_success": bool(success),
            "base_deviation_deg": state.base_deviation_deg,
            "base_deviation_deg_xyz": state.base_deviation_deg_xyz,
            "peak_base_deviation_deg": self._peak_deviation_deg,
            "collision": bool(collision),
            self.task.error_key: reading.error,
            **terms,
        }
