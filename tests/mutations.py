"""A mutation run: break the benchmark on purpose, one break at a time, and see the suite fail.

    python tests/mutations.py                 # every break, the default suite each time
    python tests/mutations.py --only deviation_sign model_error_nominal_body
    python tests/mutations.py --list

Each break is applied at run time, inside the pytest process, by this module loaded as a pytest
plugin (``pytest -p tests.mutations`` with ``RN_GYM_MUTATION=<name>``); the source is never
edited. It prints, per break, whether the default suite caught it (a test failed) or the break
survived (every test passed), or could not be run (an error of pytest's own, which is no catch), and
exits non-zero unless every break was caught. Not part of the default suite:
a surviving break costs one whole suite run (a few minutes on 2 cores).
"""

from __future__ import annotations

import argparse
import dataclasses
import functools
import os
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
ENV_VAR = "RN_GYM_MUTATION"


def _patch(owner: object, name: str, make: Callable[[Callable], Callable]) -> None:
    """Replace ``owner.name`` by ``make(original)``."""
    setattr(owner, name, make(getattr(owner, name)))


# ---------------------------------------------------------------------- the breaks
def null_space_moves_nothing() -> None:
    """The envs' null_space mode executes no motion (the controllers untouched)."""
    from rn_gym.envs.action_modes import NullSpaceMode

    NullSpaceMode.command = lambda self, action, state: np.zeros(self.actuation.model.dof)  # type: ignore[method-assign]


def model_error_nominal_body() -> None:
    """model_error records perturbed parameters, but the simulated body stays nominal."""
    from rn_gym.physics.simulator import FreeFloatingSimulator

    def rebuild(self: FreeFloatingSimulator, params: object) -> None:
        self.params = params

    FreeFloatingSimulator.rebuild = rebuild  # type: ignore[method-assign]


def _envs_read_state(change: Callable) -> None:
    """The envs read every state through ``change(state)`` (the simulator untouched)."""
    from rn_gym.envs import space_robot_env as env
    from rn_gym.physics.robot_state import RobotState

    original = env.read_state

    def read_state(sim: object, t: float) -> RobotState:
        state = original(sim, t)
        return change(state, {f.name: getattr(state, f.name) for f in dataclasses.fields(state)})

    env.read_state = read_state


def deviation_sign() -> None:
    """The envs report the base attitude deviation with its sign flipped."""
    from rn_gym.physics.robot_state import RobotState

    class Flipped(RobotState):
        @property
        def base_deviation_deg_xyz(self) -> np.ndarray:
            return -super().base_deviation_deg_xyz

    _envs_read_state(lambda state, fields: Flipped(**fields))


def base_rate_in_world_frame() -> None:
    """The envs observe the base angular velocity in the world frame, not the base frame."""
    from rn_gym.physics.robot_state import RobotState

    _envs_read_state(
        lambda state, fields: RobotState(
            **{**fields, "base_angular_velocity_base": state.base_rotation_world @ state.base_angular_velocity_base}
        )
    )


def swapped_weights() -> None:
    """The envs swap task_weight and attitude_weight."""
    from rn_gym.envs.space_robot_env import SpaceRobotEnv

    def swap(original: Callable) -> Callable:
        @functools.wraps(original)  # the same signature: the envs' argument checks see the real one
        def init(self: SpaceRobotEnv, *args: object, **kwargs: object) -> None:
            original(self, *args, **kwargs)
            task, attitude, action = self.weights
            self.weights = (attitude, task, action)

        return init

    _patch(SpaceRobotEnv, "__init__", swap)


def crash_charged_at_last_cost() -> None:
    """A failure ending charges the remaining steps at the last step's task cost, not the full cost."""
    from rn_gym.envs import space_robot_env as env

    env.FULL_TASK_COST = 0.0


def controllers_do_not_compensate() -> None:
    """Eq. (5) in the controllers: the dependent joints do not cancel the reaction (K = 0)."""
    from rn_gym.control import reaction_null_space as rns

    _patch(
        rns,
        "compensation_map",
        lambda original: (
            lambda m_wm, split: (np.zeros((len(split.dependent), len(split.independent))), original(m_wm, split)[1])
        ),
    )


def deploy_off_the_null_space() -> None:
    """rns_deploy follows a direction that is not M~wmD's null space."""
    from rn_gym.baselines import deploy

    _patch(
        deploy,
        "null_space_direction",
        lambda original: (
            lambda m_wm_d: (
                lambda direction, sigma: (None if direction is None else np.linalg.svd(m_wm_d)[2][-2], sigma)
            )(*original(m_wm_d))
        ),
    )


def residual_without_its_controller() -> None:
    """The residual mode adds the action to nothing: its base controller is gone."""
    from rn_gym.envs.action_modes import ResidualMode

    ResidualMode.expert_action = lambda self, state: np.zeros(len(self.actuated))  # type: ignore[method-assign]


def attitude_gates_loosened() -> None:
    """Success ignores the 0.05 deg gate on Inspect and Deploy."""
    from rn_gym.envs.paper_tasks.deploy import DeployTask
    from rn_gym.envs.paper_tasks.inspect import InspectTask

    InspectTask.attitude_gate_deg = DeployTask.attitude_gate_deg = None


def goal_gates_loosened() -> None:
    """Success takes 10 deg of task error for the goal (1 deg documented)."""
    from rn_gym.envs.paper_tasks import inspect, ptp

    inspect.SUCCESS_ERROR_DEG = ptp.SUCCESS_ERROR_DEG = 10.0


def starts_ignore_the_seed() -> None:
    """Every reset draws its start, goal and axis from one fixed generator, whatever the seed."""
    from rn_gym.envs.paper_tasks.deploy import DeployTask
    from rn_gym.envs.paper_tasks.inspect import InspectTask
    from rn_gym.envs.paper_tasks.ptp import PTPTask

    for task in (InspectTask, DeployTask, PTPTask):
        _patch(
            task,
            "sample",
            lambda original: (
                lambda self, rng, paper, is_clear: original(self, np.random.default_rng(0), paper, is_clear)
            ),
        )


def perturbed_robots_ignore_the_seed() -> None:
    """Every reset draws the same perturbed robot, whatever the seed."""
    from rn_gym.envs import space_robot_env as env

    _patch(
        env,
        "perturbed_robot",
        lambda original: lambda params, error, rng: original(params, error, np.random.default_rng(0)),
    )


def no_midpoint() -> None:
    """The controller policies ask their controller at the sample, not at the middle of the hold."""
    from rn_gym.control.control_input import ControlInput

    ControlInput.at_midpoint = lambda self, dt: self  # type: ignore[method-assign]


def model_interference_off_by_two_percent() -> None:
    """The analytic model's interference inertia M~wm is 2% too large."""
    from rn_gym.physics.model import SpaceRobotModel

    _patch(
        SpaceRobotModel,
        "interference_inertia",
        lambda original: lambda self, q: (lambda m_w, m_wm: (m_w, 1.02 * m_wm))(*original(self, q)),
    )


MUTATIONS: dict[str, Callable[[], None]] = {
    f.__name__: f
    for f in (
        null_space_moves_nothing,
        model_error_nominal_body,
        deviation_sign,
        base_rate_in_world_frame,
        swapped_weights,
        crash_charged_at_last_cost,
        controllers_do_not_compensate,
        deploy_off_the_null_space,
        residual_without_its_controller,
        attitude_gates_loosened,
        goal_gates_loosened,
        starts_ignore_the_seed,
        perturbed_robots_ignore_the_seed,
        no_midpoint,
        model_interference_off_by_two_percent,
    )
}
"""Each break, by name; its docstring says what a user would get."""


def pytest_configure(config: object) -> None:
    """As a pytest plugin: apply the break named in ``RN_GYM_MUTATION``."""
    name = os.environ.get(ENV_VAR)
    if name:
        MUTATIONS[name]()


# ---------------------------------------------------------------------- the run
TESTS_FAILED = 1
"""pytest's exit status when tests ran and some failed: the only outcome that counts as caught."""


def run_suite(name: str, pytest_args: list[str]) -> tuple[str, float, str]:
    """Run the default suite under break ``name``: (outcome, seconds, the first failing test or the error).

    The outcome is ``caught`` (a test failed), ``SURVIVED`` (every test passed) or ``ERROR`` (pytest
    could not run the suite, e.g. the break names something that moved): an error is not a catch.
    """
    start = time.perf_counter()
    result = subprocess.run(
        [sys.executable, "-m", "pytest", "-q", "-x", "-p", "tests.mutations", "-p", "no:cacheprovider", *pytest_args],
        cwd=ROOT,
        env={**os.environ, ENV_VAR: name},
        capture_output=True,
        text=True,
    )
    seconds = time.perf_counter() - start
    if result.returncode == 0:
        return "SURVIVED", seconds, ""
    failed = next(
        (
            line.split(" ", 1)[1].split(" - ")[0]
            for line in result.stdout.splitlines()
            if line.startswith(("FAILED", "ERROR"))
        ),
        "",
    )
    if result.returncode != TESTS_FAILED or not failed:
        last = (result.stderr or result.stdout).strip().splitlines()
        return "ERROR", seconds, f"pytest exit {result.returncode}: {last[-1] if last else ''}"
    return "caught", seconds, failed


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--only", nargs="+", choices=sorted(MUTATIONS), help="run these breaks only")
    parser.add_argument("--list", action="store_true", help="list the breaks and exit")
    parser.add_argument("pytest_args", nargs="*", help="extra pytest arguments (after --)")
    args = parser.parse_args()
    names = args.only or list(MUTATIONS)
    if args.list:
        for name in names:
            print(f"{name:38s} {MUTATIONS[name].__doc__}")
        return 0
    missed: dict[str, list[str]] = {"SURVIVED": [], "ERROR": []}
    print(f"{'break':38s} {'result':9s} {'s':>6s}  first failing test")
    for name in names:
        outcome, seconds, detail = run_suite(name, args.pytest_args)
        print(f"{name:38s} {outcome:9s} {seconds:6.0f}  {detail}", flush=True)
        missed.get(outcome, []).append(name)
    caught = len(names) - sum(map(len, missed.values()))
    print(f"\n{caught} of {len(names)} breaks caught")
    for outcome, breaks in missed.items():
        if breaks:
            print(f"{outcome.lower()}: {breaks}")
    return 1 if caught < len(names) else 0


if __name__ == "__main__":
    sys.exit(main())
