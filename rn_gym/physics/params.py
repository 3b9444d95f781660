"""The space robot's parameters: the one readable source of the satellite and its arm.

Everything the URDF, the analytic model and the simulator know of the robot comes from here.

Base: an ETS-VII-like satellite, 2,500 kg (ETS-VII's chaser was about 2,500 kg), principal
inertia diag(1700, 1900, 2100) kg m^2 (a 2 m cube of 2,500 kg would give 1,667 kg m^2 on each
axis; the spread keeps the three axes distinct), drawn as a 2 m cube centred on its CoM.

Arm: 7 revolute joints with offsets between joints, SSRMS/ETS-VII-like, mounted off-centre on
the base's +z face. Masses and principal inertias are the paper's Table 1 exactly; each link's
box has the length those inertias imply for a uniform rod. The geometry (axis order, offsets,
mount point, zero pose) is the project's reference geometry, calibrated so that the paper's
reaction analysis (Figs. 3 and 4) and its reactionless tasks hold for this robot.

Frames: the base link's frame is its inertial (principal) frame, origin at the base CoM; the
"base frame" is this frame in pybullet and pinocchio alike. Each link frame sits at its joint.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import asdict, dataclass, field, fields, replace
from typing import Any

Vec3 = tuple[float, float, float]

ARM_JOINTS = (0, 1, 2, 3)
"""Joints 1-4 (0-based): shoulder and elbow, the joints that move the arm's mass (and react most)."""

WRIST_JOINTS = (4, 5, 6)
"""Joints 5-7 (0-based): the wrist; joint 5's origin is "the wrist" of paper 4.1."""


@dataclass(frozen=True)
class LinkParams:
    """One rigid link: inertia about its CoM in its own frame's axes, and its box shape."""

    name: str
    mass: float
    inertia_diag: Vec3
    com_xyz: Vec3
    box_size: Vec3
    box_xyz: Vec3 | None = None  # box centre in the link frame; None: at the CoM

    @property
    def box_centre(self) -> Vec3:
        return self.com_xyz if self.box_xyz is None else self.box_xyz

    def __post_init__(self) -> None:
        if self.mass <= 0 or min(self.inertia_diag) <= 0:
            raise ValueError(f"link {self.name}: mass and inertias must be positive")
        if not satisfies_triangle_inequality(self.inertia_diag):
            raise ValueError(f"link {self.name}: inertia {self.inertia_diag} breaks the triangle inequality")


def satisfies_triangle_inequality(inertia_diag: Vec3) -> bool:
    """Whether principal moments can belong to a rigid body: each at most the sum of the others
    (to rounding)."""
    ix, iy, iz = inertia_diag
    tol = 1e-12 * (ix + iy + iz)
    return ix <= iy + iz + tol and iy <= iz + ix + tol and iz <= ix + iy + tol


@dataclass(frozen=True)
class JointParams:
    """A revolute joint: its origin in the parent link's frame and its axis in its own frame."""

    name: str
    origin_xyz: Vec3
    origin_rpy: Vec3
    axis: Vec3


@dataclass(frozen=True)
class RobotParams:
    """The whole free-floating robot: base, 7 links, 7 joints, tool point and joint limits."""

    base: LinkParams
    links: tuple[LinkParams, ...]
    joints: tuple[JointParams, ...]
    tool_xyz_link7: Vec3 = (0.0, 0.0, 0.20)
    joint_position_limit: float = 4.0 * math.pi
    joint_velocity_limit: tuple[float, ...] = field(default=(1.0,) * 7)
    joint_torque_limit: tuple[float, ...] = field(default=(3000.0,) * 7)

    @property
    def dof(self) -> int:
        return len(self.joints)

    @property
    def manipulator_mass(self) -> float:
        return sum(link.mass for link in self.links)

    @property
    def system_mass(self) -> float:
        return self.base.mass + self.manipulator_mass

    def to_dict(self) -> dict[str, Any]:
        """Every parameter as plain data (lists, floats, strings): survives YAML and JSON."""
        return _plain(asdict(self))

    def updated(self, overrides: Mapping[str, Any]) -> RobotParams:
        """These parameters with ``overrides`` applied: a mapping shaped like :meth:`to_dict`, any
        part of it (``{"base": {"mass": 5000.0}}``; ``links`` and ``joints`` as lists of
        per-link mappings, ``{}`` for a link left as it is). Unknown names raise ``ValueError``."""
        return _updated(self, overrides, "robot")

    @classmethod
    def from_dict(cls, data: Mapping[str, Any] | None) -> RobotParams:
        """The default robot updated by ``data`` (``None``: the default robot itself)."""
        return DEFAULT_ROBOT if not data else DEFAULT_ROBOT.updated(data)


_Q = math.pi / 4
_H = math.pi / 2

#: Table 1 of the paper (mass kg; Ix, Iy, Iz kg m^2 about the CoM), with the reference geometry.
DEFAULT_LINKS: tuple[LinkParams, ...] = (
    LinkParams("link1", 30.0, (0.0671, 0.0671, 0.0851), (0.0, 0.0, 0.065), (0.15, 0.15, 0.13)),
    LinkParams("link2", 30.0, (0.0843, 0.267, 0.267), (0.15, 0.0, 0.0), (0.30, 0.12, 0.12)),
    LinkParams("link3", 45.0, (3.81, 3.81, 0.127), (0.0, 0.0, 0.5), (0.12, 0.12, 1.00)),
    LinkParams("link4", 40.0, (0.113, 2.19, 2.19), (0.4, 0.0, 0.0), (0.80, 0.10, 0.10)),
    LinkParams("link5", 20.0, (0.213, 0.213, 0.0250), (0.0, 0.0, 0.175), (0.08, 0.08, 0.35)),
    LinkParams("link6", 20.0, (0.0250, 0.0292, 0.0292), (0.065, 0.0, 0.0), (0.13, 0.06, 0.06)),
    LinkParams("link7", 25.0, (0.0990, 0.0990, 0.0313), (0.0, 0.0, 0.10), (0.06, 0.06, 0.20)),
)

DEFAULT_JOINTS: tuple[JointParams, ...] = (
    JointParams("joint1", (0.5, 0.3, 1.0), (0.0, 0.0, 0.0), (0.0, 0.0, 1.0)),
    JointParams("joint2", (0.0, 0.0, 0.13), (0.0, 0.0, 0.0), (0.0, 1.0, 0.0)),
    JointParams("joint3", (0.30, 0.0, 0.0), (0.0, _Q, 0.0), (0.0, 0.0, 1.0)),
    JointParams("joint4", (0.0, 0.15, 1.00), (0.0, _Q, 0.0), (0.0, 1.0, 0.0)),
    JointParams("joint5", (0.80, 0.0, 0.0), (0.0, _H, 0.0), (0.0, 0.0, 1.0)),
    JointParams("joint6", (0.0, 0.0, 0.35), (0.0, 0.0, _H), (1.0, 0.0, 0.0)),
    JointParams("joint7", (0.13, 0.0, 0.0), (-_H, 0.0, 0.0), (0.0, 0.0, 1.0)),
)

DEFAULT_BASE = LinkParams("base", 2500.0, (1700.0, 1900.0, 2100.0), (0.0, 0.0, 0.0), (2.0, 2.0, 2.0))

DEFAULT_ROBOT = RobotParams(base=DEFAULT_BASE, links=DEFAULT_LINKS, joints=DEFAULT_JOINTS)


def _plain(value: Any) -> Any:
    """Tuples as lists, recursively (what YAML's safe dumper and JSON write)."""
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    return value


def _updated(obj: Any, overrides: Any, where: str) -> Any:
    """``obj`` (a params dataclass) with the fields of ``overrides`` replaced, recursively."""
    if not isinstance(overrides, Mapping):
        raise ValueError(f"{where} must be a mapping of parameter names to values, got {overrides!r}")
    known = {f.name: f for f in fields(obj)}
    unknown = sorted(set(overrides) - set(known))
    if unknown:
        raise ValueError(f"unknown {where} parameters {unknown}; known: {sorted(known)}")
    changes = {name: _updated_value(getattr(obj, name), value, f"{where}.{name}") for name, value in overrides.items()}
    try:
        return replace(obj, **changes)
    except TypeError as exc:
        raise ValueError(f"{where}: {exc}") from None


def _updated_value(current: Any, value: Any, where: str) -> Any:
    if hasattr(current, "__dataclass_fields__"):
        return _updated(current, value, where)
    if isinstance(current, tuple) and current and hasattr(current[0], "__dataclass_fields__"):
        if not isinstance(value, list | tuple) or len(value) != len(current):
            raise ValueError(f"{where} must be a list of {len(current)} mappings (one per item), got {value!r}")
        return tuple(_updated(c, v, f"{where}[{i}]") for i, (c, v) in enumerate(zip(current, value, strict=True)))
    if isinstance(current, tuple):
        if not isinstance(value, list | tuple) or len(value) != len(current) or not all(map(_is_number, value)):
            raise ValueError(f"{where} must be {len(current)} numbers, got {value!r}")
        return tuple(float(v) for v in value)
    if isinstance(current, str):
        if not isinstance(value, str):
            raise ValueError(f"{where} must be a string, got {value!r}")
        return value
    if current is None or isinstance(current, float):
        if value is None and current is None:
            return None
        if isinstance(value, list | tuple) and current is None:
            return tuple(float(v) for v in value)
        if not _is_number(value):
            raise ValueError(f"{where} must be a number, got {value!r}")
        return float(value)
    raise ValueError(f"{where} cannot be set")


def _is_number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)
