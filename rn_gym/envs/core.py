"""The base of every rn-gym environment: the simulator, a task, the reward and the info.

Data flows one way: the env steps :class:`~rn_gym.simulator.FreeFloatingSimulator` (the
*simulated* robot, perturbed per episode under ``model_error``), reads its state once per control
step into a :class:`RobotState`, and hands that to its :class:`Task`, which supplies the task
part of the observation, the task error and the success test. The nominal analytic model
(:class:`~rn_gym.model.SpaceRobotModel`) serves only the ``null_space`` action mode; the
controllers that act through :mod:`rn_gym.baselines.policies` build their own.

Frames: the base starts unrotated at the origin, so the world frame *is* the initial base frame;
"base frame" is the current base frame.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, ClassVar, TypeVar

import gymnasium as gym
import numpy as np

from rn_gym.envs.model_error import perturbed_robot
from rn_gym.model import SpaceRobotModel
from rn_gym.params import DEFAULT_ROBOT
from rn_gym.reaction_null_space import reaction_null_space_projector
from rn_gym.rotations import rotation_vector
from rn_gym.simulator import FreeFloatingSimulator
from rn_gym.validation import check_nonnegative, check_positive, check_vector

ATTITUDE_TOLERANCE_DEG = 0.05
"""ETS-VII's attitude tolerance (deg): the unit of the base-deviation observation."""

FULL_TASK_COST = 1.0
"""A task's cost when it fails (each task scales its cost so that 1 is a failed task)."""

MIN_START_CLEARANCE_M = 0.02
"""Sampled starts and goals keep at least this clearance between non-adjacent parts (m)."""

ACTION_MODES = ("joint_velocity", "null_space", "residual")
CAMERAS = ("external", "hand")
_MAX_DRAWS = 200

COMMON_OBSERVATION_FIELDS: tuple[tuple[str, int, float], ...] = (
    ("joint_sin", 7, 1.0), ("joint_cos", 7, 1.0),
    ("joint_velocity", 7, 10.0),  # over the speed limits
    ("base_deviation", 3, 180.0 / ATTITUDE_TOLERANCE_DEG),  # a rotation vector is at most 180 deg
    ("base_angular_velocity", 3, 180.0 / ATTITUDE_TOLERANCE_DEG),  # 180 deg/s
    ("time_left", 1, 1.0),
)
"""Name, size and bound of the observation's fields every task shares (the task's follow)."""
_T = TypeVar("_T")


@dataclass(frozen=True)
class RobotState:
    """The simulated robot at one control step, read once and shared by obs, reward and info."""

    t: float
    q: np.ndarray
    qdot: np.ndarray
    base_position_world: np.ndarray
    base_rotation_world: np.ndarray  # base frame to world (= initial base frame)
    base_angular_velocity_base: np.ndarray
    tool_position_world: np.ndarray
    tool_rotation_world: np.ndarray
    base_deviation_deg_xyz: np.ndarray  # base rotation since the start, rotation vector (deg), world

    @property
    def tool_distance_m(self) -> float:
        """Tool distance from the base centre (m)."""
        return float(np.linalg.norm(self.tool_position_world - self.base_position_world))


def read_state(sim: FreeFloatingSimulator, t: float) -> RobotState:
    q, qdot = sim.joint_states()
    base_position, base_rotation = sim.base_pose()
    tool_position, tool_rotation = sim.tool_pose()
    return RobotState(t, q, qdot, base_position, base_rotation, sim.base_angular_velocity_base(),
                      tool_position, tool_rotation, np.degrees(rotation_vector(base_rotation)))


def jittered(q: np.ndarray, rng: np.random.Generator, spread_deg: float, joints: tuple[int, ...]) -> np.ndarray:
    """``q`` with uniform noise of +-``spread_deg`` on ``joints``."""
    q_new = np.array(q, dtype=float)
    q_new[list(joints)] += np.radians(spread_deg) * rng.uniform(-1.0, 1.0, len(joints))
    return q_new


def rejection_sample(draw: Callable[[], _T], accept: Callable[[_T], bool], what: str) -> _T:
    """The first of ``draw()``'s samples that ``accept`` takes (deterministic given the rng)."""
    for _ in range(_MAX_DRAWS):
        sample = draw()
        if accept(sample):
            return sample
    raise RuntimeError(f"no acceptable {what} in {_MAX_DRAWS} draws")


@dataclass(frozen=True)
class TaskReading:
    """What a task reads from one state.

    Attributes:
        observation: the task part of the observation (the sizes of ``observation_fields``).
        error: the task error (or progress) in natural units, reported as ``info[error_key]``.
        cost: dimensionless task cost >= 0 (0 at the goal): the reward's task term is -weight * cost.
        goal_met: whether the task's goal holds.
    """

    observation: np.ndarray
    error: float
    cost: float
    goal_met: bool


class Task(ABC):
    """One of the paper's tasks: its episode distribution, observation, error and success.

    Class attributes describe the task; instance state (goal, reference) is set by :meth:`sample`
    and :meth:`begin` at each reset.
    """

    duration: ClassVar[float]  # s, the episode's time limit
    actuated_joints: ClassVar[tuple[int, ...]]  # 0-based joints the action drives; others held
    observation_fields: ClassVar[tuple[tuple[str, int, float], ...]]  # task part: name, size, bound
    error_key: ClassVar[str]  # info key of the task error in natural units
    ends_on_goal: ClassVar[bool]  # the goal is an end state: the episode terminates on it
    attitude_gate_deg: ClassVar[float | None]  # success needs the peak base deviation below this
    residual_controller: ClassVar[str]  # the analytic controller under action_mode="residual"

    def __init__(self, model: SpaceRobotModel) -> None:
        self.model = model

    @abstractmethod
    def sample(self, rng: np.random.Generator, paper: bool, is_clear: Callable[[np.ndarray], bool]) -> np.ndarray:
        """Draw the episode (the paper's when ``paper``) and return the start joint angles."""

    def begin(self, state: RobotState) -> None:  # noqa: B027 - tasks without a start reference need nothing
        """Record what the task needs from the start state."""

    @abstractmethod
    def read(self, state: RobotState, time_up: bool) -> TaskReading:
        """The task's view of ``state`` (``time_up``: the episode's duration has elapsed)."""


@dataclass(frozen=True)
class ObservationLayout:
    """Where each quantity sits in the observation vector, and what a decoder needs to undo the
    scaling: joint angles as sin and cos, joint rates over ``velocity_limit``, base deviation over
    the ETS-VII tolerance, base rate over the tolerance per second, time left over ``duration``;
    each action is held for ``control_dt`` s."""

    slices: dict[str, slice]
    high: np.ndarray  # the observation space is Box(-high, high); observations are clipped to it
    duration: float
    control_dt: float
    velocity_limit: np.ndarray
    actuated_joints: tuple[int, ...]

    @classmethod
    def of(cls, task: type[Task], control_dt: float, velocity_limit: np.ndarray) -> ObservationLayout:
        fields = (*COMMON_OBSERVATION_FIELDS, *task.observation_fields)
        starts = np.cumsum([0] + [size for _, size, _ in fields])
        slices = {name: slice(int(a), int(a + size)) for (name, size, _), a in zip(fields, starts, strict=False)}
        high = np.concatenate([np.full(size, bound) for _, size, bound in fields]).astype(np.float32)
        return cls(slices, high, task.duration, control_dt, velocity_limit, task.actuated_joints)

    @property
    def size(self) -> int:
        return len(self.high)


class SpaceRobotEnv(gym.Env[np.ndarray, np.ndarray]):
    """Base env; the task envs' docstrings document spaces, rewards and arguments.

    Shared arguments (every task env takes them):
        render_mode: ``None`` or ``"rgb_array"``.
        physics_hz: physics rate (Hz, default 240); a multiple of ``control_hz``.
        control_hz: control rate (Hz, default 20): each action is held for ``1 / control_hz`` s.
        model_error: relative size of the per-episode perturbation of the simulated robot, in
            [0, 1) (default 0): see :mod:`rn_gym.envs.model_error`.
        action_mode: ``"joint_velocity"`` (default), ``"null_space"`` (the action projected into
            the reaction null space of the nominal model) or ``"residual"`` (the action, times
            ``residual_scale``, added to the task's analytic controller's).
        task_weight, attitude_weight, action_weight: reward weights (>= 0).
        max_base_deviation_deg: the episode terminates above this base deviation (deg, > 0).
        residual_scale: size of the residual action relative to the speed limits (>= 0).
        camera: ``"external"`` or ``"hand"`` (the hand camera); width, height: image size.
    """

    metadata: ClassVar[dict[str, Any]] = {"render_modes": ["rgb_array"], "render_fps": 20}
    task_class: ClassVar[type[Task]]

    def __init__(self, render_mode: str | None = None, physics_hz: float = 240.0, control_hz: float = 20.0,
                 model_error: float = 0.0, action_mode: str = "joint_velocity", task_weight: float = 1.0,
                 attitude_weight: float = 0.1, action_weight: float = 0.01, max_base_deviation_deg: float = 45.0,
                 residual_scale: float = 0.2, camera: str = "external", width: int = 480, height: int = 360) -> None:
        for name, value in {"physics_hz": physics_hz, "control_hz": control_hz, "width": width, "height": height,
                            "max_base_deviation_deg": max_base_deviation_deg}.items():
            check_positive(value, name)
        for name, value in {"model_error": model_error, "task_weight": task_weight, "attitude_weight": attitude_weight,
                            "action_weight": action_weight, "residual_scale": residual_scale}.items():
            check_nonnegative(value, name)
        substeps = round(physics_hz / control_hz)
        if substeps < 1 or not np.isclose(substeps * control_hz, physics_hz):
            raise ValueError(f"physics_hz ({physics_hz}) must be a whole multiple of control_hz ({control_hz})")
        if model_error >= 1.0:
            raise ValueError(f"model_error must be in [0, 1), got {model_error}")
        if action_mode not in ACTION_MODES:
            raise ValueError(f"action_mode must be one of {ACTION_MODES}, got {action_mode!r}")
        if render_mode not in (None, *self.metadata["render_modes"]):
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        if camera not in CAMERAS:
            raise ValueError(f"camera must be one of {CAMERAS}, got {camera!r}")
        self.metadata = {**self.metadata, "render_fps": control_hz}
        self.render_mode = render_mode
        self.control_dt = 1.0 / control_hz
        self.substeps = substeps
        self._steps_per_episode = round(self.task_class.duration * control_hz)
        self.model_error = model_error
        self.action_mode = action_mode
        self.weights = (task_weight, attitude_weight, action_weight)
        self.max_base_deviation_deg = max_base_deviation_deg
        self.residual_scale = residual_scale
        self.camera, self.width, self.height = camera, int(width), int(height)

        self.model = SpaceRobotModel(DEFAULT_ROBOT)  # nominal: what baselines and null_space mode know
        self.sim = FreeFloatingSimulator(DEFAULT_ROBOT, physics_hz)
        self.task = self.task_class(self.model)
        self.layout = ObservationLayout.of(self.task_class, self.control_dt, self.sim.velocity_limit)
        self._actuated = list(self.task.actuated_joints)
        self._velocity_limit_actuated = self.sim.velocity_limit[self._actuated]
        self.action_space = gym.spaces.Box(-1.0, 1.0, (len(self._actuated),), np.float32)
        self.observation_space = gym.spaces.Box(-self.layout.high, self.layout.high, dtype=np.float32)
        self._residual_policy: Any = None
        self._state: RobotState | None = None
        self._obs = np.zeros(self.layout.size, np.float32)
        self._peak_deviation_deg = 0.0
        self._steps = 0

    # ------------------------------------------------------------------ gymnasium API
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None
              ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        paper = self._parse_options(options)
        # one draw seeds the model error, so the scenario's draws do not depend on model_error
        error_rng = np.random.default_rng(int(self.np_random.integers(2**63)))
        if self.model_error > 0:
            self.sim.rebuild(perturbed_robot(DEFAULT_ROBOT, self.model_error, error_rng))
        q_start = self.task.sample(self.np_random, paper, self._is_clear)
        self.sim.reset(q_start)
        self._steps = 0
        self._state = read_state(self.sim, 0.0)
        self.task.begin(self._state)
        self._peak_deviation_deg = 0.0
        reading = self.task.read(self._state, time_up=False)
        self._obs = self._observe(self._state, reading)
        return self._obs, self._info(self._state, reading, self.sim.detect_contact(), (0.0, 0.0, 0.0))

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        if self._state is None:
            raise RuntimeError("call reset() before step()")
        action = np.clip(check_vector(action, len(self._actuated), "action"), -1.0, 1.0)
        self.sim.step(self._joint_rate_command(action), self.substeps)
        self._steps += 1
        state = self._state = read_state(self.sim, self._steps * self.control_dt)
        collision = self.sim.in_contact()
        deviation_deg = float(np.linalg.norm(state.base_deviation_deg_xyz))
        self._peak_deviation_deg = max(self._peak_deviation_deg, deviation_deg)
        time_up = state.t >= self.task.duration - 1e-9
        reading = self.task.read(state, time_up)
        failed = bool(collision or deviation_deg > self.max_base_deviation_deg)
        terminated = failed or bool(self.task.ends_on_goal and reading.goal_met)
        # every term is a cost, so a failure ending must never pay: it charges the episode's
        # remaining steps at the task's full cost (the task failed throughout) and at this
        # step's base deviation
        steps_left = self._steps_per_episode - self._steps if failed else 0
        task_weight, attitude_weight, action_weight = self.weights
        terms = (-task_weight * (reading.cost + steps_left * max(reading.cost, FULL_TASK_COST)),
                 -attitude_weight * deviation_deg / ATTITUDE_TOLERANCE_DEG * (1 + steps_left),
                 -action_weight * float(np.mean(action**2)))
        self._obs = self._observe(state, reading)
        info = self._info(state, reading, collision, terms)
        return self._obs, float(sum(terms)), terminated, bool(time_up and not terminated), info

    def render(self) -> np.ndarray | None:
        if self.render_mode != "rgb_array":
            return None
        return self.sim.render(self.width, self.height, camera=self.camera)

    def close(self) -> None:
        self.sim.close()

    # ------------------------------------------------------------------ parts
    def _parse_options(self, options: dict[str, Any] | None) -> bool:
        """Whether the episode is the paper's scenario (``options={"scenario": "paper"}``)."""
        options = {} if options is None else options
        if not isinstance(options, dict):
            raise ValueError(f"reset options must be a dict such as {{'scenario': 'paper'}}, got {options!r}")
        unknown = set(options) - {"scenario"}
        if unknown:
            raise ValueError(f"unknown reset options {sorted(unknown)}; the only option is 'scenario'")
        scenario = options.get("scenario", "random")
        if scenario not in ("paper", "random"):
            raise ValueError(f"options['scenario'] must be 'paper' or 'random', got {scenario!r}")
        return scenario == "paper"

    def _is_clear(self, q: np.ndarray) -> bool:
        self.sim.reset(q)
        return self.sim.clearance(MIN_START_CLEARANCE_M) >= MIN_START_CLEARANCE_M

    def _joint_rate_command(self, action: np.ndarray) -> np.ndarray:
        """Joint rates (rad/s, all joints) for a clipped action under the env's action mode."""
        rates = action * self._velocity_limit_actuated
        if self.action_mode == "null_space":
            _, m_wm = self.model.interference_inertia(self._state.q)
            projector, _ = reaction_null_space_projector(m_wm[:, self._actuated])
            rates = projector @ rates
        elif self.action_mode == "residual":
            rates = self.residual_scale * rates + self._residual_action() * self._velocity_limit_actuated
        qdot = np.zeros(self.sim.dof)
        qdot[self._actuated] = rates
        return qdot

    def _residual_action(self) -> np.ndarray:
        """The task's analytic controller's action on the current observation."""
        if self._residual_policy is None:
            # the one place an env reaches up to the baselines: "residual" adds a controller's action
            from rn_gym.baselines.policies import ControllerPolicy

            self._residual_policy = ControllerPolicy.for_layout(self.task.residual_controller, self.layout)
        return self._residual_policy.predict(self._obs)[0]

    def _observe(self, state: RobotState, reading: TaskReading) -> np.ndarray:
        time_left = max(0.0, 1.0 - state.t / self.task.duration)
        return np.concatenate([
            np.sin(state.q), np.cos(state.q), state.qdot / self.sim.velocity_limit,
            state.base_deviation_deg_xyz / ATTITUDE_TOLERANCE_DEG,
            np.degrees(state.base_angular_velocity_base) / ATTITUDE_TOLERANCE_DEG,
            [time_left], reading.observation,
        ]).astype(np.float32).clip(-self.layout.high, self.layout.high)

    def _info(self, state: RobotState, reading: TaskReading, collision: bool, terms: tuple[float, float, float]
              ) -> dict[str, Any]:
        deviation_xyz = state.base_deviation_deg_xyz
        gate = self.task.attitude_gate_deg
        success = reading.goal_met and not collision and (gate is None or self._peak_deviation_deg <= gate)
        return {
            "is_success": bool(success),
            "base_deviation_deg": float(np.linalg.norm(deviation_xyz)),
            "base_deviation_deg_xyz": deviation_xyz,
            "peak_base_deviation_deg": self._peak_deviation_deg,
            "collision": bool(collision),
            self.task.error_key: reading.error,
            "reward_task": terms[0],
            "reward_attitude": terms[1],
            "reward_action": terms[2],
        }
