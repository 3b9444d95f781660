"""The analytic model against the simulator's mass matrix, and its own consistency."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pybullet as p
import pytest

from rn_gym.envs.model_error import perturbed_robot
from rn_gym.physics.model import SpaceRobotModel
from rn_gym.physics.params import DEFAULT_ROBOT
from rn_gym.physics.rotations import axis_angle_matrix, matrix_to_quaternion
from rn_gym.physics.simulator import FreeFloatingSimulator


def random_q(rng: np.random.Generator) -> np.ndarray:
    return rng.uniform(-np.pi, np.pi, 7)


def pybullet_reduced_inertia(sim: FreeFloatingSimulator, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """M~w, M~wm from pybullet's mass matrix (velocity order [w, v, qdot], base frame)."""
    mass = np.array(sim.client.calculateMassMatrix(sim.body, q.tolist()))
    w, v, m = slice(0, 3), slice(3, 6), slice(6, 13)
    m_wv_over_vv = mass[w, v] @ np.linalg.inv(mass[v, v])
    return mass[w, w] - m_wv_over_vv @ mass[v, w], mass[w, m] - m_wv_over_vv @ mass[v, m]


def test_interference_inertia_matches_pybullet(
    model: SpaceRobotModel, sim_240: FreeFloatingSimulator, rng: np.random.Generator
) -> None:
    worst = 0.0
    for _ in range(120):
        q = random_q(rng)
        axis = rng.normal(size=3)
        attitude = axis_angle_matrix(axis / np.linalg.norm(axis), rng.uniform(0, np.pi))
        sim_240.reset(q, base_rotation=attitude)
        sim_240.client.resetBasePositionAndOrientation(sim_240.body, rng.normal(size=3), matrix_to_quaternion(attitude))
        m_w_pb, m_wm_pb = pybullet_reduced_inertia(sim_240, q)
        m_w, m_wm = model.interference_inertia(q)
        worst = max(
            worst,
            np.abs(m_w - m_w_pb).max() / np.abs(m_w_pb).max(),
            np.abs(m_wm - m_wm_pb).max() / np.abs(m_wm_pb).max(),
        )
    assert worst < 1e-8


def test_eq6_split_adds_up_to_the_interference_inertia(model: SpaceRobotModel, rng: np.random.Generator) -> None:
    for _ in range(20):
        q = random_q(rng)
        rotational, translational = model.interference_split(q)
        _, m_wm = model.interference_inertia(q)
        np.testing.assert_allclose(rotational + translational, m_wm, atol=1e-9 * np.abs(m_wm).max())


def test_the_centroidal_momentum_map_is_the_interference_inertia(
    model: SpaceRobotModel, rng: np.random.Generator
) -> None:
    for _ in range(20):
        q = random_q(rng)
        m_w, m_wm = model.interference_inertia(q)
        np.testing.assert_allclose(model.angular_momentum_map(q), np.hstack([m_w, m_wm]), rtol=0, atol=1e-11)


@pytest.mark.parametrize("model_error", [0.0, 0.3], ids=["nominal", "perturbed"])
def test_the_compiled_momentum_map_is_pinocchios_centroidal_map(model_error: float, rng: np.random.Generator) -> None:
    """The chain's kinematics (compiled) against pinocchio's centroidal momentum map, the base at
    the origin unrotated: its angular rows without the base-translation columns, to rounding."""
    params = perturbed_robot(DEFAULT_ROBOT, model_error, rng) if model_error else DEFAULT_ROBOT
    model = SpaceRobotModel(params)
    q_full = pin.neutral(model.model)
    for _ in range(20):
        q = random_q(rng)
        q_full[7:] = q
        expected = pin.computeCentroidalMap(model.model, model.data, q_full)[3:, 3:]
        np.testing.assert_allclose(model.angular_momentum_map(q), expected, rtol=0, atol=1e-13 * np.abs(expected).max())


def test_eq6_parts_match_the_links_momenta_in_pybullet(
    model: SpaceRobotModel, sim_240: FreeFloatingSimulator, rng: np.random.Generator
) -> None:
    """Each part of eq. (6) against pybullet's link states, base held still (its reaction
    translation is the docstring's correction term): rotational = sum of the links' own angular
    momenta R I R^T w; translational = sum m r x v - (m_Cm^2 / m_Cs) r_Cm x v_Cm, from the base CoM."""
    params = model.params
    for _ in range(5):
        q = random_q(rng)
        rotational, translational = model.interference_split(q)
        for joint in range(7):
            qdot = np.zeros(7)
            qdot[joint] = 1.0
            sim_240.reset(q, qdot)
            states = sim_240.client.getLinkStates(
                sim_240.body, list(range(7)), computeLinkVelocity=True, computeForwardKinematics=True
            )
            own, moment, m_r, m_v = np.zeros(3), np.zeros(3), np.zeros(3), np.zeros(3)
            for link, state in zip(params.links, states, strict=True):
                rotation = np.array(sim_240.client.getMatrixFromQuaternion(state[1])).reshape(3, 3)
                r, v, w = np.array(state[0]), np.array(state[6]), np.array(state[7])
                own += rotation @ np.diag(link.inertia_diag) @ rotation.T @ w
                moment += link.mass * np.cross(r, v)
                m_r, m_v = m_r + link.mass * r, m_v + link.mass * v
            m_cm = params.manipulator_mass
            correction = m_cm**2 / params.system_mass * np.cross(m_r / m_cm, m_v / m_cm)
            scale = np.abs(translational).max()
            np.testing.assert_allclose(own, rotational[:, joint], atol=1e-9 * scale)
            np.testing.assert_allclose(moment - correction, translational[:, joint], atol=1e-9 * scale)


def test_tool_pose_matches_the_simulator(
    model: SpaceRobotModel, sim_240: FreeFloatingSimulator, rng: np.random.Generator
) -> None:
    """With the base at the origin, unrotated, the model's base-frame tool pose is the
    simulator's world-frame one."""
    for _ in range(20):
        q = random_q(rng)
        sim_240.reset(q)
        position_world, rotation_world = sim_240.tool_pose()
        position_base, rotation_base = model.tool_pose(q)
        np.testing.assert_allclose(position_base, position_world, atol=1e-6)  # pybullet keeps link frames to about 1e-7
        np.testing.assert_allclose(rotation_base, rotation_world, atol=1e-6)


def test_tool_jacobian_matches_finite_differences(model: SpaceRobotModel, rng: np.random.Generator) -> None:
    q, h = random_q(rng), 1e-6
    jv, jw = model.tool_jacobian(q)
    pos0, rot0 = model.tool_pose(q)
    for i in range(7):
        dq = np.zeros(7)
        dq[i] = h
        pos1, rot1 = model.tool_pose(q + dq)
        np.testing.assert_allclose((pos1 - pos0) / h, jv[:, i], atol=1e-5)
        skew_w = (rot1 - rot0) @ rot0.T / h
        np.testing.assert_allclose([skew_w[2, 1], skew_w[0, 2], skew_w[1, 0]], jw[:, i], atol=1e-5)


def test_generalized_jacobian_folds_in_the_base_reaction_of_eq3(
    model: SpaceRobotModel, rng: np.random.Generator
) -> None:
    q = random_q(rng)
    _, jw = model.tool_jacobian(q)
    _, jw_star = model.generalized_jacobian(q)
    m_w, m_wm = model.interference_inertia(q)
    np.testing.assert_allclose(jw_star, jw - np.linalg.solve(m_w, m_wm), atol=1e-12)


def pybullet_joint_space_inertia(sim: FreeFloatingSimulator) -> np.ndarray:
    """H* of ``sim``'s robot at its joint angles from pybullet itself: the Schur complement of
    the base block of ``calculateMassMatrix`` (velocity order [w_base, v_base, qdot])."""
    mass = np.array(p.calculateMassMatrix(sim.body, sim.joint_states()[0].tolist(), physicsClientId=sim.client_id))
    return mass[6:, 6:] - mass[6:, :6] @ np.linalg.solve(mass[:6, :6], mass[:6, 6:])


@pytest.mark.parametrize("model_error", [0.0, 0.2])
def test_the_servos_joint_inertia_is_pybullets_own(model_error: float, rng: np.random.Generator) -> None:
    """The servo's H* (pinocchio on the simulated robot's parameters) is the one pybullet's own
    mass matrix gives, for the nominal and a perturbed robot, to rounding; and the analytic
    model's, for the nominal one."""
    params = perturbed_robot(DEFAULT_ROBOT, model_error, rng) if model_error else DEFAULT_ROBOT
    with FreeFloatingSimulator(params, 240.0) as sim:
        for _ in range(5):
            q = random_q(rng)
            sim.reset(q)
            expected = pybullet_joint_space_inertia(sim)
            np.testing.assert_allclose(
                sim.joint_space_inertia(), expected, rtol=1e-12, atol=1e-12 * np.abs(expected).max()
            )
            if not model_error:
                np.testing.assert_allclose(SpaceRobotModel(params).free_floating_joint_inertia(q), expected, rtol=1e-9)


@pytest.mark.parametrize(
    "bad, match",
    [
        (np.zeros(6), "shape"),
        ([0.0] * 8, "shape"),
        (np.full(7, np.nan), "finite"),
        ("abcdefg", "7 numbers"),
        (None, "finite|shape"),
        ([[0.0] * 7], "shape"),
        ([np.inf] + [0.0] * 6, "finite"),
    ],
)
def test_invalid_joint_angles_are_refused(model: SpaceRobotModel, bad: object, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        model.interference_inertia(bad)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match=match):
        model.interference_split(bad)  # type: ignore[arg-type]


def test_the_mass_matrix_is_pinocchios_upper_triangle_mirrored(
    model: SpaceRobotModel, rng: np.random.Generator
) -> None:
    """``mass_matrix`` relies on pinocchio's Python ``crba`` returning the matrix symmetrized: it
    must equal pinocchio's upper triangle mirrored exactly, and M~wm of the unchecked path that of
    ``interference_inertia`` to the last bit."""
    import pinocchio as pin

    for _ in range(20):
        q = random_q(rng)
        full = np.concatenate([pin.neutral(model.model)[:7], q])
        upper = np.triu(pin.crba(model.model, model.model.createData(), full))
        np.testing.assert_array_equal(model.mass_matrix(q), upper + np.triu(upper, 1).T)
        np.testing.assert_array_equal(model.arm_interference_inertia(q), model.interference_inertia(q)[1])
