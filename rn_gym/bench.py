"""Benchmarks that print figures (`rn-gym bench model|env`); nothing here asserts a speed."""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable

import numpy as np

from rn_gym.model import SpaceRobotModel
from rn_gym.scenarios import paper_scenarios
from rn_gym.simulator import FreeFloatingSimulator


def time_per_call(fn: Callable[[], object], seconds: float) -> float:
    """Mean wall time of ``fn()`` in microseconds over about ``seconds`` (after a warm-up)."""
    fn()
    calls, start = 0, time.perf_counter()
    while (elapsed := time.perf_counter() - start) < seconds:
        for _ in range(50):
            fn()
        calls += 50
    return elapsed / calls * 1e6


def bench_model(args: argparse.Namespace) -> None:
    """Cost per call of the analytic model and of the simulator, one core."""
    model = SpaceRobotModel.default()
    q = paper_scenarios().inspect.q_start
    qdot = np.full(model.dof, 0.1)
    rows = [("SpaceRobotModel.interference_inertia", lambda: model.interference_inertia(q)),
            ("SpaceRobotModel.base_angular_velocity", lambda: model.base_angular_velocity(q, qdot)),
            ("SpaceRobotModel.interference_split (eq. 6)", lambda: model.interference_split(q))]
    with FreeFloatingSimulator(physics_hz=240.0) as sim:
        sim.reset(q)
        rows += [("simulator: one physics step (stepSimulation)", sim.client.stepSimulation),
                 ("simulator: one servoed physics step", lambda: sim.step(qdot, 1)),
                 ("simulator: one 20 Hz control step (12 servoed steps at 240 Hz)", lambda: sim.step(qdot, 12))]
        print(f"{'call':66s} {'us/call':>10s}")
        for name, fn in rows:
            print(f"{name:66s} {time_per_call(fn, args.seconds):10.1f}")


def bench_env(args: argparse.Namespace) -> None:
    """Env steps/s; filled in by the env issue."""
    raise NotImplementedError("rn-gym bench env arrives with the environments")
