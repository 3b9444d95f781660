"""Micro-benchmarks that print figures (`rn-gym speed model|env|train`); nothing here asserts a speed."""

from __future__ import annotations

import argparse
import importlib.util
import time
from collections.abc import Callable
from typing import TYPE_CHECKING, Any, cast

import gymnasium as gym
import numpy as np

from rn_gym.control.scenarios import paper_scenarios
from rn_gym.envs.space_robot_env import SpaceRobotEnv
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


def interleaved_costs(fns: dict[str, Callable[[], object]], seconds: float, rounds: int = 10) -> dict[str, float]:
    """Wall time per call of each of ``fns`` in microseconds, measured in ``rounds`` interleaved
    rounds of about ``seconds / rounds`` each and taken as the fastest round: on a shared machine
    the load moves between rounds, and interleaving exposes every candidate to the same load, so
    their ratios hold where one-after-the-other timings do not."""
    best = dict.fromkeys(fns, float("inf"))
    for _ in range(rounds):
        for name, fn in fns.items():
            best[name] = min(best[name], time_per_call(fn, seconds / rounds))
    return best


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


def _single_rates(env_ids: list[str], seconds: float) -> dict[str, float]:
    """Env steps/s of each of ``env_ids`` at its defaults, one env each in this process, measured
    interleaved (about ``seconds`` each)."""
    envs = {env_id: gym.make(env_id) for env_id in env_ids}
    try:
        costs = interleaved_costs({env_id: _env_stepper(env) for env_id, env in envs.items()}, seconds)
    finally:
        for env in envs.values():
            env.close()
    return {env_id: 1e6 / cost for env_id, cost in costs.items()}


def _parallel_rate(env_id: str, seconds: float, n_workers: int) -> float:
    """Env steps/s of ``env_id`` at its defaults in a ``SubprocVecEnv`` of ``n_workers`` (steps
    of all workers counted)."""
    from stable_baselines3.common.vec_env import SubprocVecEnv  # the bench, train or test extra

    vec = SubprocVecEnv([lambda: gym.make(env_id)] * n_workers)
    try:
        return n_workers * 1e6 / time_per_call(_vec_stepper(vec), seconds)
    finally:
        vec.close()


def _mode_costs(env_id: str, seconds: float) -> tuple[float, float, float]:
    """us per control step of ``env_id`` with random actions in ``joint_velocity`` and in
    ``null_space`` mode (the held mode re-projects the action and absorbs the measured momentum
    at every physics substep), and pybullet's own floor under them: one bare ``stepSimulation``
    of the env's robot with the arm moving, times the substeps of a control step. Measured
    interleaved, each for about ``3 * seconds`` in all."""
    plain, held = (gym.make(env_id, action_mode=mode) for mode in ("joint_velocity", "null_space"))
    env = cast(SpaceRobotEnv, plain.unwrapped)
    floor_sim = FreeFloatingSimulator(env.robot_params, physics_hz=1.0 / env.sim.dt)
    try:
        q = paper_scenarios().inspect.q_start
        fns = {
            "plain": _env_stepper(plain),
            "held": _env_stepper(held),
            "physics": _moving(floor_sim, q, np.full(floor_sim.dof, 0.1), 0),
        }
        costs = interleaved_costs(fns, 3 * seconds)
    finally:
        for closing in (plain, held, floor_sim):
            closing.close()
    return costs["plain"], costs["held"], costs["physics"] * env.substeps


def _reset_ms(env_id: str, modes: tuple[str, ...], episodes: int = 20, rounds: int = 3) -> dict[str, float]:
    """Mean wall time (ms) of a reset of ``env_id`` in each action mode of ``modes``, over the
    same ``episodes`` seeds, the fastest of ``rounds`` interleaved rounds."""
    envs = {mode: gym.make(env_id, action_mode=mode) for mode in modes}
    best = dict.fromkeys(modes, float("inf"))
    try:
        for _ in range(rounds):
            for mode, env in envs.items():
                start = time.perf_counter()
                for seed in range(episodes):
                    env.reset(seed=seed)
                best[mode] = min(best[mode], (time.perf_counter() - start) / episodes * 1e3)
    finally:
        for env in envs.values():
            env.close()
    return best


def _inspection_peak_deg() -> float:
    """Peak base deviation of ``rns_inspection`` on the paper's case through Inspect-v1 at its defaults."""
    from rn_gym.evaluation.episodes import run_policy_episode
    from rn_gym.policies import ControllerPolicy

    with gym.make("rn_gym/Inspect-v1") as env:
        episode = run_policy_episode(ControllerPolicy.for_env("rns_inspection", env), env, 0, {"scenario": "paper"})
    return episode.peak_base_deviation_deg


def bench_env(args: argparse.Namespace) -> None:
    """Env steps/s of every rn-gym env and of the installed peers, in the same run, with the
    ratios to PandaReach-v3 (random actions, defaults, one process and SubprocVecEnv); each
    env's held mode against its plain mode and both against pybullet's own stepping floor; each
    env's reset in the residual mode (which builds its expert) against the plain mode's."""
    from rn_gym import ENV_IDS

    n_workers = 2
    env_ids = [f"rn_gym:{env_id}" for env_id in ENV_IDS] + _peer_ids()
    singles = _single_rates(env_ids, args.seconds)
    rates = {
        env_id.split(":")[-1]: (singles[env_id], _parallel_rate(env_id, args.seconds, n_workers)) for env_id in env_ids
    }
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
    print(
        f"\n{'action mode cost':22s} {'joint_velocity':>15s} {'null_space':>11s} {'ratio':>6s} "
        f"{'physics':>8s} {'x floor':>8s} {'x floor':>8s}  (us per step)"
    )
    for env_id in ENV_IDS:
        plain, held, floor = _mode_costs(env_id, args.seconds)
        print(
            f"{env_id:22s} {plain:15.0f} {held:11.0f} {held / plain:6.2f} {floor:8.0f} "
            f"{plain / floor:8.2f} {held / floor:8.2f}"
        )
    print(
        "physics: pybullet's own floor, one stepSimulation with the arm moving times the substeps "
        "of a control step; x floor: each mode's cost over it"
    )
    print(f"\n{'reset cost':22s} {'joint_velocity':>15s} {'residual':>9s} {'ratio':>6s}  (ms per reset, seeds 0-19)")
    for env_id in ENV_IDS:
        reset = _reset_ms(env_id, ("joint_velocity", "residual"))
        plain, residual = reset["joint_velocity"], reset["residual"]
        print(f"{env_id:22s} {plain:15.1f} {residual:9.1f} {residual / plain:6.2f}")
    print(
        f"rns_inspection on the paper's case through Inspect-v1 at these settings: peak base deviation "
        f"{_inspection_peak_deg():.4f} deg (bound {REACTIONLESS_PEAK_DEG})"
    )


class ZeroCostEnv(gym.Env[np.ndarray, np.ndarray]):
    """An env with the spaces and episode length of the rn-gym env ``like`` that computes nothing:
    zero observations and rewards. Trained beside the env itself, it measures the learner's own
    share of training time."""

    def __init__(self, like: SpaceRobotEnv) -> None:
        self.observation_space, self.action_space = like.observation_space, like.action_space
        self._observation = np.zeros(like.layout.high.shape, dtype=np.float32)
        self._episode_steps = like.steps_per_episode
        self._steps = 0

    def reset(
        self, *, seed: int | None = None, options: dict[str, object] | None = None
    ) -> tuple[np.ndarray, dict[str, object]]:
        super().reset(seed=seed)
        self._steps = 0
        return self._observation, {}

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, object]]:
        self._steps += 1
        return self._observation, 0.0, False, self._steps >= self._episode_steps, {}


def _ppo_rate(env_id: str, env_kwargs: dict[str, Any], zero_cost: bool, rollouts: int) -> float:
    """SB3 PPO's env steps/s over ``rollouts`` rollouts and updates, through rn-gym's training
    stack: the PPO configuration of ``env_id`` (its ``n_envs``, ``n_steps``, network, torch
    threads), its envs made as ``rn-gym train`` makes them (``make_vec_env``) with
    ``env_kwargs``, or :class:`ZeroCostEnv` copies of their spaces."""
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.env_util import make_vec_env

    from rn_gym.agents.training.config import load_config
    from rn_gym.envs import make_env

    config = load_config("ppo", env_id, {"env_kwargs": env_kwargs})
    torch.set_num_threads(config.torch_threads)

    def factory() -> gym.Env:
        env = make_env(env_id, env_kwargs)
        return ZeroCostEnv(cast(SpaceRobotEnv, env.unwrapped)) if zero_cost else env

    vec = make_vec_env(factory, config.n_envs, seed=0)
    try:
        model = PPO(env=vec, seed=0, **config.algo_kwargs)
        steps = rollouts * config.n_envs * model.n_steps
        start = time.perf_counter()
        model.learn(steps)
        return steps / (time.perf_counter() - start)
    finally:
        vec.close()


def bench_train(args: argparse.Namespace) -> None:
    """SB3 PPO's training throughput on every rn-gym env in the plain and the held mode, beside a
    zero-cost env of the same spaces: the env's share of training time is what the zero-cost
    env does not spend."""
    from rn_gym import ENV_IDS

    rollouts = 2
    print(f"SB3 PPO through rn-gym's training stack (configs/ppo.yaml), {rollouts} rollouts and updates each")
    print(f"{'env':22s} {'action_mode':15s} {'steps/s':>8s} {'zero-cost':>10s} {'env share':>10s}")
    for env_id in ENV_IDS:
        zero = _ppo_rate(env_id, {}, zero_cost=True, rollouts=rollouts)
        for mode in ("joint_velocity", "null_space"):
            rate = _ppo_rate(env_id, {"action_mode": mode}, zero_cost=False, rollouts=rollouts)
            print(f"{env_id:22s} {mode:15s} {rate:8.0f} {zero:10.0f} {1.0 - rate / zero:10.0%}")


def bench_evaluate(args: argparse.Namespace) -> None:
    """``rn-gym evaluate``'s wall time on a shipped agent as the command runs it (the agent
    loaded by ``load_agent``, which sets the policy's torch threads), beside the same evaluation
    with one torch thread set here and with torch's own default: the default should cost what
    one thread costs. Measured interleaved, the fastest of ``rounds`` each, with SB3's cost per
    ``predict`` of one observation under each setting."""
    import torch

    from rn_gym.agents.pretrained import PREFIX, resolve_model
    from rn_gym.agents.scoring.evaluate import evaluate_policy_on, load_agent

    torch_default = torch.get_num_threads()  # before rn-gym sets anything
    name, episodes, rounds = "deploy", 2, 5
    agent = load_agent(resolve_model(PREFIX + name))
    as_evaluate = torch.get_num_threads()
    settings = {
        f"rn-gym evaluate's default ({as_evaluate} thread{'s' * (as_evaluate != 1)})": as_evaluate,
        "one torch thread": 1,
        f"torch's own default ({torch_default} threads)": torch_default,
    }
    with gym.make(agent.env_id, **agent.env_kwargs) as env:
        observation, _ = env.reset(seed=0)
    seconds = dict.fromkeys(settings, float("inf"))
    predict_us = dict.fromkeys(settings, float("inf"))
    for _ in range(rounds):
        for label, threads in settings.items():
            torch.set_num_threads(threads)
            predict_us[label] = min(predict_us[label], time_per_call(lambda: agent.model.predict(observation), 0.5))
            start = time.perf_counter()
            evaluate_policy_on(agent.model, agent.env_id, episodes, env_kwargs=agent.env_kwargs)
            seconds[label] = min(seconds[label], time.perf_counter() - start)
    torch.set_num_threads(as_evaluate)
    print(f"rn-gym evaluate --model {PREFIX}{name} --episodes {episodes} ({agent.env_id}, {agent.env_kwargs})")
    print(f"{'torch threads':38s} {'evaluate s':>10s} {'x default':>9s} {'predict us':>11s}")
    default = seconds[next(iter(settings))]
    for label in settings:
        print(f"{label:38s} {seconds[label]:10.2f} {seconds[label] / default:9.2f} {predict_us[label]:11.0f}")
