"""What the envs report, judged against computations that do not share their code: pybullet's own
state read raw, the formulas of the env docstrings, and hand-built cases whose sign physics fixes.

Rotations here are computed with plain numpy (no pinocchio, no rn_gym.physics.rotations), so a
frame or sign error in the envs' own conversions cannot cancel out.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pybullet as p
import pytest
from stable_baselines3.common.vec_env import SubprocVecEnv

import rn_gym
from rn_gym.physics.model import SpaceRobotModel
from tests.physics.test_model import pybullet_reduced_inertia

PAPER = {"scenario": "paper"}
WEIGHTS = {"task_weight": 0.7, "attitude_weight": 0.3, "action_weight": 0.05}  # not the defaults
TOLERANCE_DEG = 0.05  # the docstrings' unit of base deviation (ETS-VII)
TOOL_OFFSET_LINK7 = np.array([0.0, 0.0, 0.20])  # the README's tool point on link 7


# ---------------------------------------------------------------------- independent rotations
def matrix_of(quat_xyzw: tuple[float, ...]) -> np.ndarray:
    x, y, z, w = np.asarray(quat_xyzw) / np.linalg.norm(quat_xyzw)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def rotation_vector_of(rotation: np.ndarray) -> np.ndarray:
    """Axis times angle (rad), for angles well below pi."""
    angle = np.arccos(np.clip((np.trace(rotation) - 1) / 2, -1.0, 1.0))
    if angle < 1e-12:
        return np.zeros(3)
    skew = np.array([rotation[2, 1] - rotation[1, 2], rotation[0, 2] - rotation[2, 0], rotation[1, 0] - rotation[0, 1]])
    return angle * skew / (2 * np.sin(angle))


def axis_angle(axis: np.ndarray, angle: float) -> np.ndarray:
    """Rodrigues' formula."""
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * k @ k


class Raw:
    """pybullet's state of an env's robot, read with raw calls."""

    def __init__(self, env: gym.Env) -> None:
        self.body, self.cid = env.unwrapped.sim.body, env.unwrapped.sim.client_id

    def base(self) -> tuple[np.ndarray, np.ndarray]:
        position, quat = p.getBasePositionAndOrientation(self.body, physicsClientId=self.cid)
        return np.array(position), matrix_of(quat)

    def base_angular_velocity_world(self) -> np.ndarray:
        return np.array(p.getBaseVelocity(self.body, physicsClientId=self.cid)[1])

    def q(self) -> np.ndarray:
        return np.array([s[0] for s in p.getJointStates(self.body, range(7), physicsClientId=self.cid)])

    def tool(self) -> tuple[np.ndarray, np.ndarray]:
        state = p.getLinkState(self.body, 6, computeForwardKinematics=True, physicsClientId=self.cid)
        rotation = matrix_of(state[5])
        return np.array(state[4]) + rotation @ TOOL_OFFSET_LINK7, rotation


def quintic(t: float, duration: float) -> float:
    u = min(max(t / duration, 0.0), 1.0)
    return 10 * u**3 - 15 * u**4 + 6 * u**5


# ---------------------------------------------------------------------- rewards and task errors
def task_cost_and_error(env: gym.Env, raw: Raw, start: dict) -> tuple[float, float]:
    """The task cost and error of the env docstrings' formulas, from pybullet's raw state."""
    task = env.unwrapped.task
    t = env.unwrapped._steps * env.unwrapped.control_dt
    if task.name == "inspect":
        reference = axis_angle(task.axis_world, task.angle * quintic(t, task.duration)) @ start["tool_rotation"]
        error_rad = np.linalg.norm(rotation_vector_of(reference @ raw.tool()[1].T))
        return error_rad / np.pi, np.degrees(error_rad)
    if task.name == "deploy":
        gain = np.linalg.norm(raw.tool()[0] - raw.base()[0]) - start["tool_distance"]
        return max(0.0, 1.0 - gain / 1.0), gain
    worst = np.max(np.abs(task.q_goal - raw.q()))
    return worst / np.pi, np.degrees(worst)


@pytest.mark.parametrize("env_id", rn_gym.ENV_IDS)
def test_reward_terms_follow_the_docstring_formulas(env_id: str) -> None:
    rng = np.random.default_rng(1)
    with gym.make(env_id, **WEIGHTS) as env:
        env.reset(seed=2)
        raw = Raw(env)
        start = {"tool_rotation": raw.tool()[1], "tool_distance": np.linalg.norm(raw.tool()[0] - raw.base()[0])}
        for _ in range(30):
            action = rng.uniform(-0.4, 0.4, env.action_space.shape)
            _, reward, terminated, truncated, info = env.step(action)
            cost, error = task_cost_and_error(env, raw, start)
            deviation_deg = np.degrees(np.linalg.norm(rotation_vector_of(raw.base()[1])))
            assert info["reward_task"] == pytest.approx(-0.7 * cost, rel=1e-7, abs=1e-12)
            assert info["reward_attitude"] == pytest.approx(-0.3 * deviation_deg / TOLERANCE_DEG, rel=1e-6, abs=1e-12)
            assert info["reward_action"] == pytest.approx(-0.05 * np.mean(action**2), rel=1e-6)
            assert info[env.unwrapped.task.error_key] == pytest.approx(error, rel=1e-6, abs=1e-9)
            assert reward == pytest.approx(info["reward_task"] + info["reward_attitude"] + info["reward_action"])
            if terminated or truncated:
                break


def test_a_failure_ending_charges_the_remaining_steps_at_full_cost() -> None:
    """Deploy's docstring: a contact charges each remaining step the task's full cost (at least
    1) and the last base deviation."""
    with gym.make("rn_gym/Deploy-v1", **WEIGHTS) as env:
        env.reset(seed=0, options=PAPER)
        raw = Raw(env)
        start = {"tool_distance": np.linalg.norm(raw.tool()[0] - raw.base()[0])}
        steps, terminated = 0, False
        while not terminated:
            _, _, terminated, truncated, info = env.step(np.array([0.0, -0.5, 0.0, 0.0], np.float32))
            steps += 1
            assert not truncated
        cost, _ = task_cost_and_error(env, raw, start)
        deviation_deg = np.degrees(np.linalg.norm(rotation_vector_of(raw.base()[1])))
    assert info["collision"]
    left = 600 - steps  # 30 s at 20 Hz
    assert info["reward_task"] == pytest.approx(-0.7 * (cost + left * max(cost, 1.0)), rel=1e-7)
    assert info["reward_attitude"] == pytest.approx(-0.3 * deviation_deg / TOLERANCE_DEG * (1 + left), rel=1e-6)


# ---------------------------------------------------------------------- base deviation: sign and frame
def test_turning_joint_1_turns_the_base_the_other_way_about_z() -> None:
    """Joint 1 turns the arm about the base's +z axis: by conservation of angular momentum the
    base turns the other way, and the env reports a negative z deviation."""
    with gym.make("rn_gym/Inspect-v1") as env:
        env.reset(seed=0, options=PAPER)
        action = np.zeros(7, np.float32)
        action[0] = 0.5
        for _ in range(10):
            obs, _, _, _, info = env.step(action)
    assert info["base_deviation_deg_xyz"][2] < -0.1
    layout = env.unwrapped.layout
    assert obs[layout.slices["base_deviation"]][2] < 0 and obs[layout.slices["base_angular_velocity"]][2] < 0


def test_base_deviation_and_rate_are_pybullets_in_the_documented_frames() -> None:
    """A base turned 30 deg about world x by hand, spinning about world z: the deviation is that
    rotation (initial base frame), the rate observation is the spin in the *current* base frame."""
    with gym.make("rn_gym/PTP-v1") as env:
        env.reset(seed=0, options=PAPER)
        sim = env.unwrapped.sim
        turned = axis_angle(np.array([1.0, 0.0, 0.0]), np.radians(30.0))
        x, y, z = np.array([1.0, 0.0, 0.0]) * np.sin(np.radians(15.0))
        p.resetBasePositionAndOrientation(
            sim.body, [0, 0, 0], [x, y, z, np.cos(np.radians(15.0))], physicsClientId=sim.client_id
        )
        p.resetBaseVelocity(sim.body, [0, 0, 0], [0.0, 0.0, 0.01], physicsClientId=sim.client_id)
        obs, _, _, _, info = env.step(np.zeros(7, np.float32))
        raw = Raw(env)
        rotation = raw.base()[1]
        w_base = rotation.T @ raw.base_angular_velocity_world()
    np.testing.assert_allclose(rotation[:, 1:], turned[:, 1:], atol=0.02)  # still about 30 deg about x
    expected_deg = np.degrees(rotation_vector_of(rotation))
    np.testing.assert_allclose(info["base_deviation_deg_xyz"], expected_deg, rtol=1e-9, atol=1e-9)
    assert 29.0 < info["base_deviation_deg_xyz"][0] < 31.0
    layout = env.unwrapped.layout
    np.testing.assert_allclose(obs[layout.slices["base_deviation"]], expected_deg / TOLERANCE_DEG, rtol=1e-6)
    rate_obs = obs[layout.slices["base_angular_velocity"]] * TOLERANCE_DEG
    np.testing.assert_allclose(rate_obs, np.degrees(w_base), rtol=1e-5, atol=1e-6)
    assert abs(w_base[1]) > 0.3 * np.linalg.norm(w_base)  # the world-z spin shows on the base's y axis


# ---------------------------------------------------------------------- success against its table
def success_by_the_table(env_id: str, infos: list[dict]) -> bool:
    """The docstrings' success table, from the per-step infos (deviations checked above)."""
    last = infos[-1]
    peak = max(i["base_deviation_deg"] for i in infos)
    contact = any(i["collision"] for i in infos)
    if env_id == "rn_gym/Inspect-v1":
        return last["orientation_error_deg"] <= 1.0 and peak <= 0.05 and not contact
    if env_id == "rn_gym/Deploy-v1":
        return last["tool_distance_gain_m"] >= 1.0 and peak <= 0.05 and not contact
    return last["joint_error_deg"] <= 1.0 and not contact


def episode_infos(env_id: str, policy: object, **env_kwargs: object) -> list[dict]:
    with gym.make(env_id, **env_kwargs) as env:
        obs, info = env.reset(seed=0, options=PAPER)
        infos, done = [info], False
        while not done:
            action = policy(env, obs)
            obs, _, terminated, truncated, info = env.step(action)
            infos.append(info)
            done = terminated or truncated
    return infos


def controller(name: str, **options: object):
    from rn_gym.policies import ControllerPolicy

    policies: dict[int, ControllerPolicy] = {}

    def act(env: gym.Env, obs: np.ndarray) -> np.ndarray:
        if id(env) not in policies:
            policies[id(env)] = ControllerPolicy.for_env(name, env, **options)
        return policies[id(env)].predict(obs)[0]

    return act


def still(env: gym.Env, obs: np.ndarray) -> np.ndarray:
    return np.zeros(env.action_space.shape, np.float32)


def straight_deployment(env: gym.Env, obs: np.ndarray) -> np.ndarray:
    """Joints 1-4 straight to where the reactionless deployment ends, fast: deploys, turns the base."""
    q_end = np.radians([339.8, -128.9, 138.4, 134.3])  # where rns_deploy ends on the paper's case (1.0 m gain)
    return np.clip(2.0 * (q_end - env.unwrapped._state.q[:4]), -1.0, 1.0).astype(np.float32)


@pytest.mark.parametrize(
    ("env_id", "policy", "expected"),
    [
        ("rn_gym/Inspect-v1", controller("rns_inspection"), True),
        ("rn_gym/Inspect-v1", controller("conventional"), False),  # tracks, but turns the base 0.4 deg
        ("rn_gym/Inspect-v1", still, False),
        ("rn_gym/Deploy-v1", controller("rns_deploy"), True),
        ("rn_gym/Deploy-v1", straight_deployment, False),  # deploys, but turns the base
        ("rn_gym/PTP-v1", controller("three_phase"), True),
        ("rn_gym/PTP-v1", still, False),
    ],
    ids=[
        "inspect-rns",
        "inspect-conventional",
        "inspect-still",
        "deploy-rns",
        "deploy-straight",
        "ptp-3p",
        "ptp-still",
    ],
)
def test_is_success_follows_the_documented_table(env_id: str, policy, expected: bool) -> None:
    infos = episode_infos(env_id, policy)
    assert infos[-1]["is_success"] == success_by_the_table(env_id, infos) == expected
    assert all(not i["is_success"] for i in infos[:-1]) or env_id != "rn_gym/Inspect-v1"


def test_the_fast_deployment_fails_only_by_its_attitude_gate() -> None:
    infos = episode_infos("rn_gym/Deploy-v1", straight_deployment)
    assert infos[-1]["tool_distance_gain_m"] >= 1.0 and not infos[-1]["collision"]
    assert infos[-1]["peak_base_deviation_deg"] > 0.05


# ---------------------------------------------------------------------- the perturbed robot
def test_model_error_changes_the_body_pybullet_simulates(rng: np.random.Generator) -> None:
    """Masses and inertias pybullet holds are the perturbed ones, and its mass matrix is that of
    the perturbed robot, not the nominal one."""
    with gym.make("rn_gym/Inspect-v1", model_error=0.2) as env:
        nominal = env.unwrapped.model
        for seed in range(2):
            env.reset(seed=seed)
            sim = env.unwrapped.sim
            robot = sim.params
            for index, link in [(-1, robot.base), *enumerate(robot.links)]:
                mass, _, inertia, *_ = p.getDynamicsInfo(sim.body, index, physicsClientId=sim.client_id)
                assert mass == pytest.approx(link.mass, rel=1e-9)
                np.testing.assert_allclose(inertia, link.inertia_diag, rtol=1e-9)
            perturbed = SpaceRobotModel(robot)
            q = rng.uniform(-np.pi, np.pi, 7)
            sim.reset(q)
            _, m_wm_pybullet = pybullet_reduced_inertia(sim, q)
            scale = np.abs(m_wm_pybullet).max()
            assert np.abs(perturbed.interference_inertia(q)[1] - m_wm_pybullet).max() < 1e-8 * scale
            assert np.abs(nominal.interference_inertia(q)[1] - m_wm_pybullet).max() > 1e-3 * scale


# ---------------------------------------------------------------------- seeding of workers
class SimulatedBaseMass(gym.Wrapper):
    """An env that tells the base mass it simulates (the simulator itself cannot be pickled back)."""

    @property
    def simulated_base_mass(self) -> float:
        return self.env.unwrapped.sim.params.base.mass


def first_observations(env_id: str, seed: int) -> np.ndarray:
    vec = SubprocVecEnv([lambda: SimulatedBaseMass(gym.make(f"rn_gym:{env_id}", model_error=0.2))] * 2)
    try:
        vec.seed(seed)
        obs = vec.reset()
        return np.concatenate([obs.ravel(), vec.get_attr("simulated_base_mass")])
    finally:
        vec.close()


def test_subproc_workers_draw_different_episodes_and_reruns_reproduce() -> None:
    first, again = first_observations("rn_gym/Deploy-v1", 3), first_observations("rn_gym/Deploy-v1", 3)
    np.testing.assert_array_equal(first, again)
    size = (len(first) - 2) // 2
    assert not np.array_equal(first[:size], first[size : 2 * size])  # the two workers' starts differ
    assert first[-2] != first[-1]  # and so do their perturbed robots


def test_a_failure_ending_charges_full_cost_even_when_the_task_was_going_well() -> None:
    """Inspect's task cost is near 0 at its start; a failure ending there (the base beyond a tiny
    max_base_deviation_deg) still charges every remaining step the full cost 1, not that cost."""
    with gym.make("rn_gym/Inspect-v1", max_base_deviation_deg=1e-4, **WEIGHTS) as env:
        env.reset(seed=0, options=PAPER)
        raw = Raw(env)
        start = {"tool_rotation": raw.tool()[1]}
        action = np.zeros(7, np.float32)
        action[0] = 0.1
        _, _, terminated, _, info = env.step(action)
        cost, _ = task_cost_and_error(env, raw, start)
    assert terminated and not info["collision"] and cost < 0.01
    assert info["reward_task"] == pytest.approx(-0.7 * (cost + 199 * 1.0), rel=1e-7)  # 200 steps at 20 Hz


def test_the_compiled_observation_is_the_layouts_fields_rounded_once_and_clipped() -> None:
    """``write_observation`` against the fields written one NumPy call each, cast to float32 and
    clipped: values far beyond the bounds (clipped), a NaN (kept), the rest to the last bit."""
    from rn_gym.envs.layout import write_observation

    with gym.make("rn_gym/PTP-v1") as env:
        layout, limit = env.unwrapped.layout, env.unwrapped.sim.velocity_limit
    rng = np.random.default_rng(5)
    q, qdot = rng.uniform(-20.0, 20.0, 7), rng.uniform(-30.0, 30.0, 7)
    deviation, rate = np.array([1e5, -3.0, 0.02]), np.array([-40.0, 1e-3, np.nan])
    task_fields = rng.uniform(-40.0, 40.0, layout.size - layout.slices["time_left"].stop)
    expected = np.concatenate(
        [
            np.sin(q),
            np.cos(q),
            qdot / limit,
            deviation / TOLERANCE_DEG,
            np.degrees(rate) / TOLERANCE_DEG,
            [0.25],
            task_fields,
        ]
    ).astype(np.float32)
    expected = np.minimum(np.maximum(expected, -layout.high), layout.high)
    observation = np.empty(layout.size, dtype=np.float32)
    write_observation(q, qdot, limit, deviation, rate, 0.25, task_fields, layout.high, observation)
    np.testing.assert_array_equal(observation, expected)
    assert np.isnan(observation[layout.slices["base_angular_velocity"]][2])
    assert (observation == layout.high).any() and (observation == -layout.high).any()
