"""Benchmarks that print figures (`rn-gym bench model|env`); nothing here asserts a speed."""

from __future__ import annotations

import argparse
import importlib.util
import time
from collections.abc import Callable
from typing import TYPE_CHECKING

import gymnasium as gym
import numpy as np

from rn_gym.control.scenarios import paper_scenarios
from rn_gym.evaluation.paper_bounds import REACTIONLESS_PEAK_DEG
from rn_gym.physics.model import SpaceRobotModel
from rn_gym.physics.simulator import FreeFloatingSimulator

if TYPE_CHECKING:
    from stable_baselines3.common.vec_env import VecEnv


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
    rows = [
        ("SpaceRobotModel.interference_inertia", lambda: model.interference_inertia(q)),
        ("SpaceRobotModel.base_angular_velocity", lambda: model.base_angular_velocity(q, qdot)),
        ("SpaceRobotModel.interference_split (eq. 6)", lambda: model.interference_split(q)),
    ]
    with FreeFloatingSimulator(physics_hz=240.0) as sim:
        rows += [
            ("simulator: one physics step (stepSimulation), arm moving", _moving(sim, q, qdot, 0)),
            ("simulator: one servoed physics step", _moving(sim, q, qdot, 1)),
            ("simulator: one 20 Hz control step (12 servoed steps at 240 Hz)", _moving(sim, q, qdot, 12)),
        ]
        print(f"{'call':66s} {'us/call':>10s}")
        for name, fn in rows:
            print(f"{name:66s} {time_per_call(fn, args.seconds):10.1f}")


def _moving(
    sim: FreeFloatingSimulator, q: np.ndarray, qdot: np.ndarray, substeps: int, reset_every_s: float = 10.0
) -> Callable[[], None]:
    """One call of ``sim.step(qdot, substeps)`` (``substeps=0``: a bare ``stepSimulation``) with
    the arm moving at ``qdot`` from ``q``, back to ``q`` every ``reset_every_s`` of simulated time
    so the timing stays that of the scenario's neighbourhood, not of an arm wound into itself."""
    calls_per_reset = round(reset_every_s / (sim.dt * max(substeps, 1)))
    count = [0]

    def step() -> None:
        if count[0] % calls_per_reset == 0:
            sim.reset(q, qdot)
        count[0] += 1
        if substeps:
            sim.step(qdot, substeps)
        else:
            sim.client.stepSimulation()

    return step


PANDA_REACH = "PandaReach-v3"


def _env_stepper(env: gym.Env) -> Callable[[], object]:
    """One step of ``env`` with random actions, resetting at the episode's end."""
    env.reset(seed=0)
    env.action_space.seed(0)

    def step() -> None:
        _, _, terminated, truncated, _ = env.step(env.action_space.sample())
        if terminated or truncated:
            env.reset()

    return step


def _vec_stepper(env: VecEnv) -> Callable[[], object]:
    """One step of every sub-env of ``env`` with fresh random actions, as :func:`_env_stepper`
    (a VecEnv resets by itself)."""
    env.seed(0)
    env.reset()
    env.action_space.seed(0)
    return lambda: env.step(np.stack([env.action_space.sample() for _ in range(env.num_envs)]))


def _peer_ids() -> list[str]:
    """The peers of the ``bench`` extra that are installed: panda-gym's PandaReach, MuJoCo's Pusher
    (as ``module:id``, so that the workers of a SubprocVecEnv register them too). Found by
    ``find_spec`` before any import: Gymnasium's MuJoCo envs import without ``mujoco`` and fail
    only when made, with an exception too broad to catch."""
    peers = []
    if importlib.util.find_spec("panda_gym") is not None:
        peers.append(f"panda_gym:{PANDA_REACH}")
    if importlib.util.find_spec("mujoco") is not None:
        peers.append("Pusher-v5")
    return peers


def _steps_per_second(env_id: str, seconds: float, n_workers: int) -> tuple[float, float]:
    """Env steps/s of ``env_id`` at its defaults: one env in this process, and ``n_workers``
    in a ``SubprocVecEnv`` (steps of all workers counted)."""
    from stable_baselines3.common.vec_env import SubprocVecEnv  # the bench, train or test extra

    with gym.make(env_id) as env:
        single = 1e6 / time_per_call(_env_stepper(env), seconds)
    vec = SubprocVecEnv([lambda: gym.make(env_id)] * n_workers)
    try:
        parallel = n_workers * 1e6 / time_per_call(_vec_stepper(vec), seconds)
    finally:
        vec.close()
    return single, parallel


def _null_space_cost(env_id: str, seconds: float) -> tuple[float, float]:
    """us per step of ``env_id`` with random actions in ``joint_velocity`` and in ``null_space``
    mode, measured one after the other in this process (the held null-space mode re-projects the
    action and absorbs the measured momentum at every physics substep)."""
    costs = []
    for mode in ("joint_velocity", "null_space"):
        with gym.make(env_id, action_mode=mode) as env:
            costs.append(time_per_call(_env_stepper(env), seconds))
    return costs[0], costs[1]


def _inspection_peak_deg() -> float:
    """Peak base deviation of ``rns_inspection`` on the paper's case through Inspect-v1 at its defaults."""
    from rn_gym.evaluation.episodes import run_policy_episode
    from rn_gym.policies import ControllerPolicy

    with gym.make("rn_gym/Inspect-v1") as env:
        episode = run_policy_episode(ControllerPolicy.for_env("rns_inspection", env), env, 0, {"scenario": "paper"})
    return episode.peak_base_deviation_deg


def bench_env(args: argparse.Namespace) -> None:
    """Env steps/s of every rn-gym env and of the installed peers, in the same run, with the
    ratios to PandaReach-v3 (random actions, defaults, one process and SubprocVecEnv)."""
    from rn_gym import ENV_IDS

    n_workers = 2
    env_ids = [f"rn_gym:{env_id}" for env_id in ENV_IDS] + _peer_ids()
    rates = {env_id.split(":")[-1]: _steps_per_second(env_id, args.seconds, n_workers) for env_id in env_ids}
    reference = rates.get(PANDA_REACH)
    print(f"{'env':22s} {'steps/s':>9s} {'x Reach':>8s} {f'{n_workers} procs':>9s} {'x Reach':>8s}")
    for env_id, (single, parallel) in rates.items():
        ratios = ("", "") if reference is None else (f"{single / reference[0]:.2f}", f"{parallel / reference[1]:.2f}")
        print(f"{env_id:22s} {single:9.0f} {ratios[0]:>8s} {parallel:9.0f} {ratios[1]:>8s}")
    missing = [
        name
        for name, module in (("PandaReach-v3", "panda_gym"), ("Pusher-v5", "mujoco"))
        if importlib.util.find_spec(module) is None
    ]
    if missing:
        print(f"(skipped {', '.join(missing)}: pip install 'rn-gym[bench]' for the peers)")
    print(f"\n{'action mode cost':22s} {'joint_velocity':>15s} {'null_space':>11s} {'ratio':>6s}  (us per step)")
    for env_id in ENV_IDS:
        plain, held = _null_space_cost(env_id, args.seconds)
        print(f"{env_id:22s} {plain:15.0f} {held:11.0f} {held / plain:6.2f}")
    print(
        f"rns_inspection on the paper's case through Inspect-v1 at these settings: peak base deviation "
        f"{_inspection_peak_deg():.4f} deg (bound {REACTIONLESS_PEAK_DEG})"
    )
