"""The sections the task envs' docstrings share, written once. A task env's docstring names each
as a ``%NAME%`` placeholder; :func:`fill_shared_sections` fills them when the class is made, with
what they read from the task (its expert controller, observation size, duration and cost)."""

from __future__ import annotations

import re
from string import Template

from rn_gym.baselines import expert_for
from rn_gym.envs.layout import observation_size
from rn_gym.envs.paper_tasks.task import Task

ARGUMENTS_TABLE = """\
| argument | default | description |
|---|---|---|
| `render_mode` | `None` | `None` or `"rgb_array"` |
| `physics_hz` | `240.0` | physics rate (Hz), a whole multiple of `control_hz` |
| `control_hz` | `20.0` | control rate (Hz): each action is held for `1 / control_hz` s |
| `model_error` | `0.0` | relative size of the per-episode perturbation of the simulated robot, in [0, 1) |
| `action_mode` | `"joint_velocity"` | `"joint_velocity"`, `"null_space"` (at every physics substep: projected into \
the reaction null space of the env's analytic model at the measured configuration, plus the joint rates that hand the \
measured angular momentum to the arm, so the base rate is held at zero) or `"residual"` (unprojected, added to the \
task's expert controller) |
| `task_weight` | `1.0` | weight of the task cost in the reward (>= 0) |
| `attitude_weight` | `0.1` | weight of the base deviation in the reward (>= 0) |
| `action_weight` | `0.01` | weight of the action's mean square in the reward (>= 0) |
| `max_base_deviation_deg` | `45.0` | the episode terminates above this base deviation (deg, > 0) |
| `residual_scale` | `0.2` | size of the residual action relative to the speed limits (>= 0) |
| `robot` | `None` | robot parameters overriding the default robot, as plain data (`{"base": {"mass": 5000.0}}`; \
`RobotParams.to_dict()` gives them all): the simulated robot, the analytic model and `model_error` follow it |
| `camera` | `"external"` | `"external"` or `"hand"` (the hand camera) |
| `width` | `480` | image width (pixels) |
| `height` | `360` | image height (pixels) |"""
"""The table of every env's constructor arguments, with defaults: each task env's docstring
shows it under ``## Arguments`` (a test checks it against the constructor's signature)."""


SHARED_SECTIONS = {
    "ACTION_MODES": """\
Out-of-range values are clipped to [-1, 1]; NaN, inf or a wrong shape raise ``ValueError``.
``action_mode="null_space"`` executes, re-evaluated at every physics substep on the nominal model
at the measured configuration, ``P a + M~wmA^+ h``: ``a`` (the action times the speed limits)
projected into the reaction null space of the actuated joints (eq. 4, ``M~wmA`` the columns of
``M~wm`` of the joints the action drives) plus the rates of those joints that hand the measured
angular momentum ``h = M~w w_base + M~wm qdot`` (measured base and joint rates) to the arm, so the
base rate is held at zero; the command is not scaled down except, as a whole vector, to the speed
limits. ``"residual"`` adds ``residual_scale`` times the action (unprojected) to the
``${expert}`` controller's.""",
    "OBSERVATION": """\
``Box(-high, high, (${observation_size},), float32)`` (values clipped to the bounds, reached only
in a crash), in this order: sin and cos of the joint angles (7 + 7), joint rates over their
limits (7), base attitude deviation as a rotation vector in the initial base frame over 0.05 deg
(3), base angular velocity in the base frame over 0.05 deg/s (3), the fraction of the episode's
time left (1)""",
    "REWARDS": """\
``reward = reward_task + reward_attitude + reward_action``, each in ``info``:
``reward_task = -task_weight * ${task_cost}``,
``reward_attitude = -attitude_weight * |base deviation| / 0.05 deg``,
``reward_action = -action_weight * mean(action**2)``.
A failure ending (contact, or base deviation above ``max_base_deviation_deg``) charges the
episode's remaining steps as well, the task term at its full cost (at least 1: the task
failed throughout) and the attitude term at the last deviation: a crash never pays.""",
    "START": """\
Base at rest, unrotated, at the origin; joints at rest. ``options={"scenario": "paper"}``:""",
    "ENDS": """\
on contact (arm-base or arm-arm) or when the base deviation exceeds ``max_base_deviation_deg``;
truncates after ${duration} s (``${duration} * control_hz`` steps, ${steps} at ${control_hz} Hz).""",
    "ARGUMENTS": "``gym.make(id, **kwargs)`` with any of (the same for every rn-gym env):\n\n" + ARGUMENTS_TABLE,
    "VERSION_HISTORY": """\
- v1: ``null_space`` actions re-projected at every physics substep, with the arm absorbing the
  measured total angular momentum (v0 projected once per control step, and the held command
  leaked reaction as the arm moved on: the peak base deviation before contact under seeded
  uniform random actions in [-1, 1], over 20 episodes, fell from ${v0_peak_deg} to ${v1_peak_deg} deg).
- v0: initial release.""",
}
"""Each shared section by placeholder name, with ``${field}`` for what differs per env."""

_PLACEHOLDER = re.compile(r"%[A-Z_]+%")


def fill_shared_sections(
    doc: str, task: type[Task], control_hz: float, null_space_peaks_deg: tuple[float, float]
) -> str:
    """``doc`` with its placeholders filled for an env of ``task`` (``control_hz``: the default
    rate; ``null_space_peaks_deg``: the v1 entry's peaks, v0 then v1). Indented for the docstring."""
    fields = {
        "expert": expert_for(task.name),
        "observation_size": observation_size(task),
        "task_cost": task.cost_formula,
        "duration": f"{task.duration:g}",
        "steps": round(task.duration * control_hz),
        "control_hz": f"{control_hz:g}",
        "v0_peak_deg": f"{null_space_peaks_deg[0]:g}",
        "v1_peak_deg": f"{null_space_peaks_deg[1]:g}",
    }
    for name, text in SHARED_SECTIONS.items():
        doc = doc.replace(f"%{name}%", Template(text).substitute(fields).replace("\n", "\n    "))
    if unfilled := _PLACEHOLDER.findall(doc):
        raise ValueError(f"unknown docstring placeholders {unfilled}")
    return doc
