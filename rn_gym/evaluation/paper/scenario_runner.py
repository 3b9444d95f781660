"""Step a :class:`~rn_gym.baselines.controller.Controller` on the simulator and score the run.

A *reference* (:mod:`rn_gym.control.references`) is the task's side: what the controller is told at
each control step and the task error. :func:`run_scenario`
records the base attitude, tool, wrist, clearance and fallbacks at every control step; the
metric functions below turn a :class:`Recording` into the figures of ``rn-gym reproduce``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from rn_gym.baselines.controller import Controller
from rn_gym.control.references import Reference
from rn_gym.physics.model import SpaceRobotModel
from rn_gym.physics.params import WRIST_JOINTS
from rn_gym.physics.robot_state import RobotState, read_state
from rn_gym.physics.rotations import rotation_vector
from rn_gym.physics.simulator import FreeFloatingSimulator

CONTROL_HZ = 100.0
"""Control rate of the scenarios (Hz); the simulator's physics runs faster (1 kHz)."""


@dataclass
class Recording:
    """One episode sampled at every control step (and at its end); positions in the base frame
    (from the base CoM), base deviation as a rotation vector (deg) on the initial base axes."""

    t: list[float] = field(default_factory=list)
    q: list[np.ndarray] = field(default_factory=list)
    base_rotation_world: list[np.ndarray] = field(default_factory=list)
    base_deviation_deg: list[np.ndarray] = field(default_factory=list)
    tool_position_base: list[np.ndarray] = field(default_factory=list)
    tool_rotation_world: list[np.ndarray] = field(default_factory=list)
    wrist_position_base: list[np.ndarray] = field(default_factory=list)
    clearance_m: list[float] = field(default_factory=list)
    task_error_deg: list[float] = field(default_factory=list)
    fallbacks: list[tuple[float, str]] = field(default_factory=list)

    def sample(self, sim: FreeFloatingSimulator, reference: Reference, state: RobotState) -> None:
        """Append ``state``, the wrist (joint 5's origin), the clearance and the task error."""
        wrist_position = sim.link_frame_positions()[WRIST_JOINTS[0]]
        rotation_start = self.base_rotation_world[0] if self.base_rotation_world else state.base_rotation_world
        self.t.append(state.t)
        self.q.append(state.q)
        self.base_rotation_world.append(state.base_rotation_world)
        self.base_deviation_deg.append(np.degrees(rotation_vector(rotation_start.T @ state.base_rotation_world)))
        self.tool_position_base.append(state.tool_position_base)
        self.tool_rotation_world.append(state.tool_rotation_world)
        self.wrist_position_base.append(state.base_rotation_world.T @ (wrist_position - state.base_position_world))
        self.clearance_m.append(sim.clearance())
        self.task_error_deg.append(reference.task_error_deg(state.t, state.q, state.tool_rotation_world))


def run_scenario(
    sim: FreeFloatingSimulator,
    controller: Controller,
    reference: Reference,
    q_start: np.ndarray,
    duration: float,
    control_hz: float = CONTROL_HZ,
) -> Recording:
    """Reset the robot at rest at ``q_start`` (base at the origin, unrotated), then apply the
    controller's command, held for ``1 / control_hz`` s, until ``duration``."""
    substeps = round(1.0 / (control_hz * sim.dt))
    if substeps < 1 or not np.isclose(substeps * sim.dt * control_hz, 1.0):
        raise ValueError(f"control rate {control_hz} Hz must divide the physics rate {1 / sim.dt} Hz")
    sim.reset(q_start)
    recording = Recording()
    n_steps = round(duration * control_hz)
    for k in range(n_steps + 1):
        state = read_state(sim, k / control_hz)
        recording.sample(sim, reference, state)
        if k == n_steps:
            break
        inp = reference.control_input(state)
        if k == 0:
            controller.reset(inp)
        qdot_cmd = controller.command(inp)
        if controller.last_fallback:
            recording.fallbacks.append((state.t, controller.last_fallback))
        sim.step(qdot_cmd, substeps)
    return recording


# ---------------------------------------------------------------------- metrics
def common_metrics(recording: Recording) -> dict[str, float | list[float] | None]:
    """The metrics of every controller: peak base deviation (total and per initial base axis),
    final task error (``None`` when the task has none) and minimum clearance."""
    deviation = np.array(recording.base_deviation_deg)
    final_error = recording.task_error_deg[-1]
    return {
        "peak_base_deviation_deg": float(np.max(np.linalg.norm(deviation, axis=1))),
        "peak_base_deviation_deg_xyz": np.max(np.abs(deviation), axis=0).tolist(),
        "final_task_error_deg": None if np.isnan(final_error) else final_error,
        "min_clearance_m": float(np.min(recording.clearance_m)),
    }


def wrist_displacement_m(recording: Recording) -> float:
    """Largest displacement of the wrist (joint-5 origin) from its start, base frame."""
    wrist = np.array(recording.wrist_position_base)
    return float(np.max(np.linalg.norm(wrist - wrist[0], axis=1)))


def tool_distance_gain_m(recording: Recording) -> float:
    """Tool distance from the base centre at the end minus at the start."""
    distance = np.linalg.norm(recording.tool_position_base, axis=1)
    return float(distance[-1] - distance[0])


def min_singular_value(model: SpaceRobotModel, recording: Recording, joints: tuple[int, ...]) -> float:
    """Smallest singular value (N m s) of ``M~wm`` restricted to ``joints`` along the path."""
    return float(
        min(np.linalg.svd(model.interference_inertia(q)[1][:, list(joints)], compute_uv=False)[-1] for q in recording.q)
    )


def phase_base_change_deg(recording: Recording, phase_ends: list[float]) -> list[float]:
    """For each phase, the largest base rotation (deg) relative to the base at the phase's start."""
    t = np.array(recording.t)
    changes, start = [], 0.0
    for end in phase_ends:
        inside = np.flatnonzero((t >= start - 1e-9) & (t <= end + 1e-9))
        rotation_start = recording.base_rotation_world[inside[0]]
        changes.append(
            max(
                float(np.degrees(np.linalg.norm(rotation_vector(rotation_start.T @ recording.base_rotation_world[i]))))
                for i in inside
            )
        )
        start = end
    return changes
