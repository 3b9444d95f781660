"""The robot's parameters, its URDF and the sanity of the paper's configurations."""

from __future__ import annotations

import numpy as np
import pybullet as p
import pytest

from rn_gym.control.scenarios import paper_scenarios
from rn_gym.physics.model import SpaceRobotModel
from rn_gym.physics.params import DEFAULT_ROBOT, LinkParams
from rn_gym.physics.simulator import FreeFloatingSimulator
from rn_gym.physics.urdf import DEFAULT_URDF_PATH, urdf_text

# The paper's Table 1: mass (kg), Ix, Iy, Iz (kg m^2) about each link's CoM.
TABLE_1 = [
    (30.0, 0.0671, 0.0671, 0.0851),
    (30.0, 0.0843, 0.267, 0.267),
    (45.0, 3.81, 3.81, 0.127),
    (40.0, 0.113, 2.19, 2.19),
    (20.0, 0.213, 0.213, 0.0250),
    (20.0, 0.0250, 0.0292, 0.0292),
    (25.0, 0.0990, 0.0990, 0.0313),
]

PAPER_CONFIGURATIONS = {
    "inspect start": paper_scenarios().inspect.q_start,
    "ptp start": paper_scenarios().ptp.q_start,
    "ptp goal": paper_scenarios().ptp.q_goal,
}


def test_committed_urdf_is_made_from_the_parameters() -> None:
    assert DEFAULT_URDF_PATH.read_text() == urdf_text(DEFAULT_ROBOT)


def test_links_carry_table_1_exactly() -> None:
    for link, (mass, *inertia) in zip(DEFAULT_ROBOT.links, TABLE_1, strict=True):
        assert link.mass == mass
        assert link.inertia_diag == tuple(inertia)


@pytest.mark.parametrize("index", [1, 2, 3, 4, 6])  # the slender links: aspect ratio >= 2.5
def test_slender_link_boxes_have_the_length_their_inertia_implies(index: int) -> None:
    link = DEFAULT_ROBOT.links[index]
    size = np.array(link.box_size)
    long_axis = int(np.argmax(size))
    transverse = [a for a in range(3) if a != long_axis]
    for axis in transverse:
        other = [a for a in range(3) if a != axis]
        box_inertia = link.mass * (size[other[0]] ** 2 + size[other[1]] ** 2) / 12.0
        assert box_inertia == pytest.approx(link.inertia_diag[axis], rel=0.10)


def test_base_is_an_ets7_like_satellite() -> None:
    base = DEFAULT_ROBOT.base
    assert 2000.0 <= base.mass <= 3000.0
    assert all(500.0 <= i <= 5000.0 for i in base.inertia_diag)
    assert base.com_xyz == (0.0, 0.0, 0.0)  # base frame = inertial frame, no rotation in the URDF


def test_arm_is_mounted_off_centre_on_a_base_face() -> None:
    mount = np.array(DEFAULT_ROBOT.joints[0].origin_xyz)
    half = np.array(DEFAULT_ROBOT.base.box_size) / 2
    assert np.isclose(np.abs(mount), half).any()  # on a face
    assert np.linalg.norm(mount[np.abs(mount) < half]) > 0.1  # away from the face's centre


def test_inertia_breaking_the_triangle_inequality_is_refused() -> None:
    with pytest.raises(ValueError, match="triangle"):
        LinkParams("bad", 1.0, (1.0, 1.0, 3.0), (0.0, 0.0, 0.0), (0.1, 0.1, 0.1))


def test_pybullet_loads_the_urdf_inertia_and_revolute_limits(sim_240: FreeFloatingSimulator) -> None:
    client, body = sim_240.client, sim_240.body
    for j, link in enumerate(DEFAULT_ROBOT.links):
        info = client.getDynamicsInfo(body, j)
        assert info[0] == pytest.approx(link.mass)
        np.testing.assert_allclose(info[2], link.inertia_diag, rtol=1e-9)
        joint = client.getJointInfo(body, j)
        assert joint[2] == p.JOINT_REVOLUTE
        assert joint[8] == pytest.approx(-4 * np.pi) and joint[9] == pytest.approx(4 * np.pi)


@pytest.mark.parametrize("name", list(PAPER_CONFIGURATIONS))
def test_paper_configurations_are_clear_and_not_singular(
    name: str, model: SpaceRobotModel, sim_240: FreeFloatingSimulator
) -> None:
    q = PAPER_CONFIGURATIONS[name]
    sim_240.reset(q)
    sim_240.client.performCollisionDetection()
    assert sim_240.clearance() >= 0.02
    assert not sim_240.in_contact()
    jv, jw = model.tool_jacobian(q)
    assert np.linalg.svd(np.vstack([jv, jw]), compute_uv=False)[-1] > 0.05
    _, m_wm = model.interference_inertia(q)
    assert np.linalg.svd(m_wm, compute_uv=False)[-1] > 1.0


def test_a_colliding_pose_is_detected(sim_240: FreeFloatingSimulator) -> None:
    sim_240.reset(np.radians([0, 90, 0, 0, 0, 0, 0]))  # link 3 folded down into the base
    sim_240.client.performCollisionDetection()
    assert sim_240.clearance() < 0.0
    assert sim_240.in_contact()
