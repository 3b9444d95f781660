"""URDF made from :mod:`rn_gym.physics.params`: the file pybullet and pinocchio both load.

The default robot's URDF is committed as ``rn_gym/physics/assets/space_robot.urdf``; a test checks it
equals :func:`urdf_text` of the default parameters. Perturbed robots (model error) are written
to a temporary file by :func:`write_urdf`.
"""

from __future__ import annotations

import hashlib
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from rn_gym.physics.params import DEFAULT_ROBOT, JointParams, LinkParams, RobotParams

DEFAULT_URDF_PATH = Path(__file__).parent / "assets" / "space_robot.urdf"

_COLOURS = ("0.80 0.68 0.20 1", "0.85 0.85 0.88 1", "0.35 0.45 0.75 1")


def _num(x: float) -> str:
    """A number as URDF text; ``float`` first, since numpy 2 writes ``np.float64(...)``."""
    return repr(float(x))


def _xyz(v: tuple[float, ...]) -> str:
    return " ".join(_num(x) for x in v)


def _link_xml(link: LinkParams, colour: str) -> str:
    ix, iy, iz = link.inertia_diag
    box = f'<box size="{_xyz(link.box_size)}"/>'
    com = f'<origin xyz="{_xyz(link.com_xyz)}" rpy="0 0 0"/>'
    origin = f'<origin xyz="{_xyz(link.box_centre)}" rpy="0 0 0"/>'
    return (
        f'  <link name="{link.name}">\n'
        f'    <inertial>\n      {com}\n      <mass value="{_num(link.mass)}"/>\n'
        f'      <inertia ixx="{_num(ix)}" ixy="0" ixz="0" iyy="{_num(iy)}" iyz="0" izz="{_num(iz)}"/>\n'
        f"    </inertial>\n"
        f"    <visual>\n      {origin}\n      <geometry>{box}</geometry>\n"
        f'      <material name="{link.name}_colour"><color rgba="{colour}"/></material>\n'
        f"    </visual>\n"
        f"    <collision>\n      {origin}\n      <geometry>{box}</geometry>\n    </collision>\n"
        f"  </link>\n"
    )


def _joint_xml(joint: JointParams, parent: str, child: str, params: RobotParams, i: int) -> str:
    lim = params.joint_position_limit
    return (
        f'  <joint name="{joint.name}" type="revolute">\n'
        f'    <parent link="{parent}"/>\n    <child link="{child}"/>\n'
        f'    <origin xyz="{_xyz(joint.origin_xyz)}" rpy="{_xyz(joint.origin_rpy)}"/>\n'
        f'    <axis xyz="{_xyz(joint.axis)}"/>\n'
        f'    <limit lower="{_num(-lim)}" upper="{_num(lim)}" effort="{_num(params.joint_torque_limit[i])}"'
        f' velocity="{_num(params.joint_velocity_limit[i])}"/>\n'
        f'    <dynamics damping="0" friction="0"/>\n'
        f"  </joint>\n"
    )


def urdf_text(params: RobotParams = DEFAULT_ROBOT) -> str:
    """The URDF of ``params``: base link, then the serial chain link1..link7."""
    parts = ['<?xml version="1.0"?>\n<robot name="rn_space_robot">\n', _link_xml(params.base, _COLOURS[0])]
    names = [params.base.name] + [link.name for link in params.links]
    for i, (link, joint) in enumerate(zip(params.links, params.joints, strict=True)):
        parts.append(_link_xml(link, _COLOURS[1 + i % 2]))
        parts.append(_joint_xml(joint, names[i], names[i + 1], params, i))
    parts.append("</robot>\n")
    return "".join(parts)


@contextmanager
def urdf_file(params: RobotParams) -> Iterator[Path]:
    """A URDF file of ``params`` for one load: the committed file for the default robot, else a
    private temporary file deleted afterwards (per-episode robots leave nothing behind)."""
    if params == DEFAULT_ROBOT:
        yield DEFAULT_URDF_PATH
        return
    with tempfile.TemporaryDirectory(prefix="rn_gym_") as folder:
        path = Path(folder) / "robot.urdf"
        path.write_text(urdf_text(params))
        yield path


def write_urdf(params: RobotParams) -> Path:
    """Write ``params`` as a URDF into the temp folder (named by content) and return its path."""
    text = urdf_text(params)
    if params == DEFAULT_ROBOT and DEFAULT_URDF_PATH.exists():
        return DEFAULT_URDF_PATH
    digest = hashlib.sha1(text.encode()).hexdigest()[:16]
    path = Path(tempfile.gettempdir()) / f"rn_gym_robot_{digest}.urdf"
    if not path.exists():
        tmp = path.with_suffix(f".{digest}.tmp")
        tmp.write_text(text)
        tmp.replace(path)
    return path
