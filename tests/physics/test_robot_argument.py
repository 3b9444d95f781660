"""Another robot without editing the package: the envs' ``robot`` argument, followed by the
simulated robot, the analytic model, the controllers and ``model_error``; and every env argument
through YAML and ``EnvSpec.to_json()``."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
import yaml
from gymnasium.envs.registration import EnvSpec

import rn_gym
from rn_gym.evaluation.episodes import run_policy_episode
from rn_gym.evaluation.paper_bounds import REACTIONLESS_PEAK_DEG
from rn_gym.physics.params import DEFAULT_ROBOT, RobotParams
from rn_gym.policies import ControllerPolicy
from tests.physics.test_model import pybullet_reduced_inertia

HEAVY_BASE = {
    "base": {"mass": 2 * DEFAULT_ROBOT.base.mass, "inertia_diag": [2 * i for i in DEFAULT_ROBOT.base.inertia_diag]}
}
"""The default robot with its base's mass and inertia doubled."""
LIGHT_BASE = {
    "base": {"mass": DEFAULT_ROBOT.base.mass / 2, "inertia_diag": [i / 2 for i in DEFAULT_ROBOT.base.inertia_diag]}
}
"""... halved: the arm weighs twice as much against the base."""
PAPER = {"scenario": "paper"}


def relative_model_error(env: gym.Env, rng: np.random.Generator) -> float:
    """Worst relative difference of M~w and M~wm between the env's model and its simulator."""
    unwrapped = env.unwrapped
    worst = 0.0
    for _ in range(30):
        q = rng.uniform(-np.pi, np.pi, 7)
        unwrapped.sim.reset(q)
        m_w_pb, m_wm_pb = pybullet_reduced_inertia(unwrapped.sim, q)
        m_w, m_wm = unwrapped.model.interference_inertia(q)
        worst = max(
            worst,
            np.abs(m_w - m_w_pb).max() / np.abs(m_w_pb).max(),
            np.abs(m_wm - m_wm_pb).max() / np.abs(m_wm_pb).max(),
        )
    return worst


def test_robot_parameters_round_trip_as_plain_data() -> None:
    data = yaml.safe_load(yaml.safe_dump(DEFAULT_ROBOT.to_dict()))
    assert RobotParams.from_dict(data) == DEFAULT_ROBOT
    heavy = RobotParams.from_dict(HEAVY_BASE)
    assert heavy.base.mass == 5000.0 and heavy.base.inertia_diag == (3400.0, 3800.0, 4200.0)
    assert heavy.links == DEFAULT_ROBOT.links and heavy.joints == DEFAULT_ROBOT.joints


@pytest.mark.parametrize(
    ("robot", "match"),
    [
        ({"bse": {}}, "unknown robot parameters"),
        ({"base": {"mas": 1.0}}, "unknown robot.base parameters"),
        ({"base": {"mass": "heavy"}}, "robot.base.mass must be a number"),
        ({"base": {"mass": -1.0}}, "mass and inertias must be positive"),
        ({"base": {"inertia_diag": [1.0, 1.0, 5.0]}}, "triangle inequality"),
        ({"links": [{}]}, "list of 7"),
        ([1, 2], "mapping"),
    ],
)
def test_bad_robot_parameters_are_refused(robot: object, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        gym.make("rn_gym/Inspect-v1", robot=robot)


def test_the_heavy_base_env_simulates_and_models_its_own_robot(rng: np.random.Generator) -> None:
    with gym.make("rn_gym/Inspect-v1", robot=HEAVY_BASE) as heavy, gym.make("rn_gym/Inspect-v1") as nominal:
        assert heavy.unwrapped.sim.params.base.mass == 5000.0 == heavy.unwrapped.model.params.base.mass
        mass, _ = heavy.unwrapped.sim.client.getDynamicsInfo(heavy.unwrapped.sim.body, -1)[:2]
        assert mass == pytest.approx(5000.0)
        assert relative_model_error(heavy, rng) < 1e-8
        assert relative_model_error(nominal, rng) < 1e-8


@pytest.mark.parametrize(("robot", "nominal_exceeds_bound"), [(HEAVY_BASE, False), (LIGHT_BASE, True)])
def test_rns_inspection_follows_the_env_robot(robot: dict, nominal_exceeds_bound: bool) -> None:
    """On its own env's robot eq. (8) stays reactionless; built on the default robot's model it
    leaves a reaction several times larger (beyond the bound where the arm weighs more)."""
    with gym.make("rn_gym/Inspect-v1", robot=robot) as env:
        own = run_policy_episode(ControllerPolicy.for_env("rns_inspection", env), env, 0, PAPER)
        layout = env.unwrapped.layout
        nominal = run_policy_episode(
            ControllerPolicy.for_layout("rns_inspection", layout, DEFAULT_ROBOT), env, 0, PAPER
        )
    assert own.success and own.peak_base_deviation_deg <= REACTIONLESS_PEAK_DEG
    assert nominal.peak_base_deviation_deg >= 2.5 * own.peak_base_deviation_deg
    assert (nominal.peak_base_deviation_deg > REACTIONLESS_PEAK_DEG) == nominal_exceeds_bound


def test_model_error_perturbs_the_env_robot() -> None:
    with gym.make("rn_gym/Deploy-v1", robot=HEAVY_BASE, model_error=0.2) as env:
        masses = []
        for seed in range(5):
            env.reset(seed=seed)
            masses.append(env.unwrapped.sim.params.base.mass)
            assert env.unwrapped.model.params.base.mass == 5000.0  # the analytic model stays nominal
    assert all(4000.0 <= m <= 6000.0 for m in masses) and len(set(masses)) == 5


ALL_ARGUMENTS = {
    "render_mode": "rgb_array",
    "physics_hz": 480.0,
    "control_hz": 40.0,
    "model_error": 0.1,
    "action_mode": "null_space",
    "task_weight": 2.0,
    "attitude_weight": 0.5,
    "action_weight": 0.0,
    "max_base_deviation_deg": 10.0,
    "residual_scale": 0.3,
    "robot": HEAVY_BASE,
    "camera": "hand",
    "width": 64,
    "height": 48,
}


def test_all_arguments_is_every_constructor_argument() -> None:
    import inspect

    from rn_gym.envs import InspectEnv

    assert set(ALL_ARGUMENTS) == set(inspect.signature(InspectEnv.__init__).parameters) - {"self"}


@pytest.mark.parametrize("env_id", rn_gym.ENV_IDS)
def test_every_argument_survives_yaml_and_env_spec_json(env_id: str) -> None:
    with gym.make(env_id, **yaml.safe_load(yaml.safe_dump(ALL_ARGUMENTS))) as env:
        spec_json = env.spec.to_json()
        first = env.reset(seed=4)[0]
    spec = EnvSpec.from_json(spec_json)
    assert spec.kwargs == ALL_ARGUMENTS
    with gym.make(spec) as rebuilt:
        np.testing.assert_array_equal(rebuilt.reset(seed=4)[0], first)
        assert rebuilt.unwrapped.robot_params == RobotParams.from_dict(HEAVY_BASE)
        assert rebuilt.unwrapped.control_dt == 1 / 40.0 and rebuilt.unwrapped.action_mode == "null_space"
