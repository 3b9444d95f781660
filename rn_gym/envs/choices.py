"""The values an env's string arguments and reset options take, written once: its cameras and its
scenarios. The evaluators, the CLI's choices and the env's own checks read them from here."""

from __future__ import annotations

from typing import Any

CAMERAS = ("external", "hand")
"""What ``render`` shows (the ``camera`` argument): an external camera aimed at the robot, or
the hand camera looking along the tool's z axis. The first is the default."""

VIEWS = (*CAMERAS, "both")
"""What a video of episodes shows (``rn-gym enjoy --camera``): one camera, or both side by side."""

RANDOM_SCENARIO = "random"
PAPER_SCENARIO = "paper"
SCENARIOS = (RANDOM_SCENARIO, PAPER_SCENARIO)
"""``reset(options={"scenario": ...})``: an episode drawn from the task's distribution (the
default) or the paper's case."""


def check_choice(value: object, choices: tuple[Any, ...], name: str) -> None:
    """``ValueError`` unless ``value`` is one of ``choices`` (``name`` says what it is)."""
    if value not in choices:
        raise ValueError(f"{name} must be one of {list(choices)}, got {value!r}")
