"""Free-floating pybullet simulator of the space robot, with a joint-velocity servo.

pybullet traps handled here (see ``shared/guides/physics-notes.md``): zero gravity; the hidden
linear/angular damping of 0.04 switched off on the base and every link; inertia read from the
URDF (``URDF_USE_INERTIA_FROM_FILE``); the default velocity motors disabled. pybullet's base
frame is the base's inertial frame, which our URDF makes the base link's frame.

The joint-velocity servo models the arm's joint-level hardware. It is a dead-beat torque servo
on the free-floating joint-space inertia H* of the *simulated* robot,
``tau = H* (qdot_cmd - qdot) / dt``, with H* refreshed once per :meth:`step` call (it changes
slowly), made by pinocchio from the simulated robot's own parameters (the same URDF pybullet
loads; it equals the Schur complement of pybullet's ``calculateMassMatrix`` to rounding, a test
holds them together, at a fraction of its cost: pybullet hands its 13x13 matrix over as Python
floats). It tracks commands far better than pybullet's velocity motors, whose residual error
would otherwise set the residual reaction. Commands above the joint speed limit, and torques
above the torque limit, are scaled down as a whole vector, which keeps a reactionless command
reactionless. Controllers must never use this class's internals: they read the analytic model.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from operator import itemgetter
from typing import Literal, NoReturn

import numba
import numpy as np

from rn_gym.physics.model import SpaceRobotModel
from rn_gym.physics.params import DEFAULT_ROBOT, RobotParams
from rn_gym.physics.rotations import matrix_to_quaternion, rotation_vector
from rn_gym.physics.urdf import urdf_file
from rn_gym.validation import check_rotation, check_vector

BASE = -1  # pybullet's link index of the base
_ANGLE, _RATE = itemgetter(0), itemgetter(1)  # a joint's angle and rate in pybullet's getJointStates tuple

JointRateCommand = Callable[[Sequence[float], Sequence[float], Sequence[float]], Sequence[float] | np.ndarray]
"""A joint-rate command evaluated at every physics substep on the state measured there:
``command(q, qdot, w_base) -> qdot_cmd``, joint angles (rad) and rates (rad/s), the base angular
velocity in base-frame coordinates (rad/s), as Python floats (cheaper than arrays to make, at
every substep), and the commanded joint rates (rad/s, a list or an array)."""


@contextmanager
def _silenced(fd: int) -> Iterator[None]:
    """pybullet's C code prints its build time on import (stderr) and "argv[0]=" on every
    connection (stdout): keep them off the user's terminal and logs."""
    (sys.stdout if fd == 1 else sys.stderr).flush()
    saved = os.dup(fd)
    try:
        with open(os.devnull, "w") as devnull:
            os.dup2(devnull.fileno(), fd)
            yield
    finally:
        os.dup2(saved, fd)
        os.close(saved)


with _silenced(2):
    import pybullet as p
    from pybullet_utils.bullet_client import BulletClient


def _matrix(row_major: Sequence[float]) -> np.ndarray:
    """The 3x3 array of a row-major 9-tuple (pybullet's ``getMatrixFromQuaternion``)."""
    return np.array(row_major).reshape(3, 3)


def _rotation_matrix(quat_xyzw: Sequence[float]) -> np.ndarray:
    """Rotation matrix of a pybullet quaternion [x, y, z, w], by pybullet's own conversion."""
    return _matrix(p.getMatrixFromQuaternion(quat_xyzw))


def _rotated_transposed(r: Sequence[float], x: float, y: float, z: float) -> list[float]:
    """``R^T v`` of the row-major 3x3 ``r`` (pybullet's ``getMatrixFromQuaternion``) and
    ``v = (x, y, z)``, on Python floats (cheaper than arrays, at every physics substep)."""
    return [r[0] * x + r[3] * y + r[6] * z, r[1] * x + r[4] * y + r[7] * z, r[2] * x + r[5] * y + r[8] * z]


@numba.njit(cache=True)
def _servo_torques(
    gain: np.ndarray,
    cmd: np.ndarray,
    qdot: tuple[float, ...],
    speed_limit: np.ndarray,
    torque_limit: np.ndarray,
    tau: np.ndarray,
) -> tuple[float, float]:
    """The servo's torques ``tau = gain (cmd' - qdot)`` written into ``tau``, where ``cmd'`` is
    ``cmd`` scaled as a whole to the speed limit, and ``tau`` then scaled as a whole to the
    torque limit; returns the two ratios divided by, each the largest ``|x_i| / limit_i`` where
    it is above 1, else 1.0 (as :func:`~rn_gym.physics.limits.scale_to_limit`). Compiled
    (numba): at every physics substep, where NumPy's (or Python's) per-call cost exceeded the
    arithmetic of the 7x7 product."""
    n = tau.size
    speed_ratio = 1.0
    for j in range(n):
        speed_ratio = max(speed_ratio, abs(cmd[j] / speed_limit[j]))
    scale = 1.0 / speed_ratio
    torque_ratio = 1.0
    for i in range(n):
        torque = 0.0
        for j in range(n):
            rate = cmd[j] * scale if speed_ratio > 1.0 else cmd[j]
            torque += gain[i, j] * (rate - qdot[j])
        tau[i] = torque
        torque_ratio = max(torque_ratio, abs(torque) / torque_limit[i])
    if torque_ratio > 1.0:
        for i in range(n):
            tau[i] /= torque_ratio
    return speed_ratio, torque_ratio


class FreeFloatingSimulator:
    """A pybullet world holding one free-floating space robot, owning its own client.

    Args:
        params: robot parameters (the simulated, possibly perturbed, robot).
        physics_hz: physics rate; each :meth:`step` substep is ``1 / physics_hz`` s.
        mode: ``"direct"`` (headless, default) or ``"gui"``.
    """

    def __init__(
        self, params: RobotParams = DEFAULT_ROBOT, physics_hz: float = 1000.0, mode: Literal["direct", "gui"] = "direct"
    ) -> None:
        if not np.isfinite(physics_hz) or physics_hz <= 0:
            raise ValueError(f"physics_hz must be positive, got {physics_hz}")
        if mode not in ("direct", "gui"):
            raise ValueError(f"mode must be 'direct' or 'gui', got {mode!r}")
        self.params = params
        self.dt = 1.0 / physics_hz
        self.dof = params.dof
        self.velocity_limit = np.array(params.joint_velocity_limit, dtype=float)
        self.torque_limit = np.array(params.joint_torque_limit, dtype=float)
        self._zeros = [0.0] * self.dof  # the targets and gains a torque command passes by position
        self._tau = np.zeros(self.dof)  # the servo's torques, written at every substep
        self._mode = p.GUI if mode == "gui" else p.DIRECT
        self._client: BulletClient | None = None
        self._cid: int = -1
        self._joints = list(range(self.dof))
        self.body = self._load(params)
        self._clearance_pairs = self._non_adjacent_pairs()
        self.last_command_scale = 1.0
        self.last_torque_scale = 1.0

    # ------------------------------------------------------------------ set-up
    @property
    def client(self) -> BulletClient:
        if self._client is None:
            raise RuntimeError("the simulator is closed")
        return self._client

    @property
    def client_id(self) -> int:
        """pybullet's id of this world, for raw calls; refused once closed (pybullet hands a
        freed id to the next client, so a stale id would drive another world)."""
        if self._client is None:
            raise RuntimeError("the simulator is closed")
        return self._cid

    def _load(self, params: RobotParams) -> int:
        """The robot of ``params`` in a new pybullet world of its own (see :meth:`rebuild`)."""
        self.close()
        self._tool_xyz_link7 = tuple(map(float, params.tool_xyz_link7))
        self._servo_model = SpaceRobotModel(params)  # the simulated robot's H*, for the servo
        with _silenced(1):
            self._client = BulletClient(self._mode)
        self._cid = self._client._client
        self._client.setGravity(0, 0, 0)
        self._client.setTimeStep(self.dt)
        # sorted overlapping pairs, so the solver's order does not follow heap addresses
        self._client.setPhysicsEngineParameter(deterministicOverlappingPairs=1)
        flags = p.URDF_USE_INERTIA_FROM_FILE | p.URDF_USE_SELF_COLLISION
        with urdf_file(params) as path:
            body = self.client.loadURDF(str(path), useFixedBase=False, flags=flags)
        self.client.changeDynamics(body, BASE, linearDamping=0.0, angularDamping=0.0)
        for j in self._joints:
            self.client.changeDynamics(body, j, linearDamping=0.0, angularDamping=0.0, jointDamping=0.0)
        self.client.setJointMotorControlArray(body, self._joints, p.VELOCITY_CONTROL, forces=[0.0] * self.dof)
        return body

    def _non_adjacent_pairs(self) -> list[tuple[int, int]]:
        """Link pairs the clearance query watches: base with links 2..7, and arm links not adjacent."""
        links = [BASE, *self._joints]
        return [(a, b) for i, a in enumerate(links) for b in links[i + 2 :]]

    def reset(self, q: np.ndarray, qdot: np.ndarray | None = None, base_rotation: np.ndarray | None = None) -> None:
        """Put the base at the origin (rotation ``base_rotation``, default identity) at rest and
        the joints at ``q`` with rates ``qdot`` (default zero). The base is at rest, so a nonzero
        ``qdot`` gives the system nonzero momentum."""
        q = check_vector(q, self.dof, "q")
        qdot = np.zeros(self.dof) if qdot is None else check_vector(qdot, self.dof, "qdot")
        quat = [0, 0, 0, 1] if base_rotation is None else matrix_to_quaternion(check_rotation(base_rotation))
        cid = self.client_id  # raw calls: the tasks' rejection sampling resets at every draw
        p.resetBasePositionAndOrientation(self.body, [0, 0, 0], quat, physicsClientId=cid)
        p.resetBaseVelocity(self.body, [0, 0, 0], [0, 0, 0], physicsClientId=cid)
        for j, (angle, rate) in enumerate(zip(q.tolist(), qdot.tolist(), strict=True)):
            p.resetJointState(self.body, j, angle, rate, physicsClientId=cid)

    # ------------------------------------------------------------------ stepping
    def joint_space_inertia(self) -> np.ndarray:
        """H* (7x7) of the simulated robot at its joint angles: the Schur complement of the base
        block of its mass matrix."""
        return self._servo_model.joint_inertia_base_free(self.joint_states()[0])

    def step(self, qdot_cmd: np.ndarray | JointRateCommand, substeps: int = 1) -> None:
        """Servo the joints to ``qdot_cmd`` (rad/s) for ``substeps`` physics steps.

        ``qdot_cmd`` is either an array, held for every substep, or a callable
        ``command(q, qdot, w_base) -> qdot_cmd`` evaluated at the start of every substep on the
        state measured there, for commands that follow the state within the hold (e.g.
        re-projected into the reaction null space as the arm moves). Either way each substep's
        command is scaled as a whole vector to the speed limit (``last_command_scale``: the
        smallest scale of the call) and its torque to the torque limit (``last_torque_scale``);
        H* is refreshed once per call. An array is checked (a callable command is the package's
        own and is not); :meth:`servo` is the same step on a command that needs no check.
        """
        if not isinstance(substeps, int | np.integer) or substeps < 1:
            raise ValueError(f"substeps must be a positive integer, got {substeps!r}")
        self.servo(qdot_cmd if callable(qdot_cmd) else check_vector(qdot_cmd, self.dof, "qdot_cmd").tolist(), substeps)

    def servo(
        self,
        qdot_cmd: Sequence[float] | JointRateCommand,
        substeps: int,
        measured: tuple[list[float], tuple[float, ...]] | None = None,
    ) -> None:
        """:meth:`step` on a command the package made itself, unchecked: the joint rates (rad/s,
        ``dof`` finite floats) or a callable command, and ``substeps >= 1``;
        ``measured``: the joint angles and rates as last read (an env's state after its step),
        which spares reading them again at the start.

        The hot path of every env: raw pybullet calls with the client id (the BulletClient
        wrapper costs about 1.5 us a call), passed by position (pybullet's keyword parsing costs
        about 0.5 us a call; the torque call takes zero targets and gains, which torque control
        ignores), the joint states read once per substep and shared by the command and the servo,
        and the command's speed limit, the servo's torques and their limit in one compiled call
        (:func:`_servo_torques`).
        """
        self.last_command_scale = self.last_torque_scale = 1.0
        command: JointRateCommand | None = None
        cmd = np.empty(0)
        if callable(qdot_cmd):
            command = qdot_cmd
        else:
            cmd = np.array(qdot_cmd, dtype=float)
        body, joints, cid, zeros = self.body, self._joints, self.client_id, self._zeros
        if measured is None:
            states = p.getJointStates(body, joints, cid)
            measured = list(map(_ANGLE, states)), tuple(map(_RATE, states))
        q, qdot = measured
        gain = self._servo_model.joint_inertia_base_free(q) / self.dt
        speed_limit, torque_limit, tau = self.velocity_limit, self.torque_limit, self._tau
        for substep in range(substeps):
            if substep:
                states = p.getJointStates(body, joints, cid)
                qdot = tuple(map(_RATE, states))
                if command is not None:
                    q = list(map(_ANGLE, states))
            if command is not None:
                cmd = np.asarray(command(q, qdot, self._base_angular_velocity_base(cid)), dtype=float)
            speed_ratio, torque_ratio = _servo_torques(gain, cmd, qdot, speed_limit, torque_limit, tau)
            if speed_ratio > 1.0:
                self.last_command_scale = min(self.last_command_scale, 1.0 / speed_ratio)
            if torque_ratio > 1.0:
                self.last_torque_scale = min(self.last_torque_scale, 1.0 / torque_ratio)
            p.setJointMotorControlArray(body, joints, p.TORQUE_CONTROL, zeros, zeros, tau.tolist(), zeros, zeros, cid)
            p.stepSimulation(cid)

    # ------------------------------------------------------------------ state readers
    def joint_states(self) -> tuple[np.ndarray, np.ndarray]:
        """Joint angles (rad) and rates (rad/s)."""
        states = p.getJointStates(self.body, self._joints, self.client_id)
        return np.fromiter(map(_ANGLE, states), float, self.dof), np.fromiter(map(_RATE, states), float, self.dof)

    def base_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """Base CoM position (world) and base rotation matrix (base frame to world)."""
        pos, quat = p.getBasePositionAndOrientation(self.body, self.client_id)
        return np.array(pos), _rotation_matrix(quat)

    def base_twist(self) -> tuple[np.ndarray, np.ndarray]:
        """Base CoM linear velocity and base angular velocity, both in world coordinates."""
        v_world, w_world = p.getBaseVelocity(self.body, self.client_id)
        return np.array(v_world), np.array(w_world)

    def base_angular_velocity_base(self) -> np.ndarray:
        """Base angular velocity in base-frame coordinates (what eq. 3 predicts)."""
        return np.array(self._base_angular_velocity_base(self.client_id))

    def _base_angular_velocity_base(self, cid: int) -> list[float]:
        _, quat = p.getBasePositionAndOrientation(self.body, cid)
        _, w_world = p.getBaseVelocity(self.body, cid)
        return _rotated_transposed(p.getMatrixFromQuaternion(quat), *w_world)  # base frame to world, transposed

    def robot_reading(self) -> tuple[np.ndarray, ...]:
        """Everything :func:`~rn_gym.physics.robot_state.read_state` reads, in one pass of raw
        calls (the readers above, one call each, cost half as much again): joint angles and
        rates, base position (world), base rotation (base frame to world), base angular
        velocity (base frame), tool position and rotation (world)."""
        body, cid = self.body, self.client_id
        states = p.getJointStates(body, self._joints, cid)
        position, quat = p.getBasePositionAndOrientation(body, cid)
        _, w_world = p.getBaseVelocity(body, cid)
        base = p.getMatrixFromQuaternion(quat)
        tool_position, tool = self._tool_frame(cid)
        # one array, read through views: an array per quantity costs more than the reading
        w_base = _rotated_transposed(base, *w_world)
        values = np.array([*map(_ANGLE, states), *map(_RATE, states), *position, *base, *w_base, *tool_position, *tool])
        n = self.dof
        return (
            values[:n],
            values[n : 2 * n],
            values[2 * n : 2 * n + 3],
            values[2 * n + 3 : 2 * n + 12].reshape(3, 3),
            values[2 * n + 12 : 2 * n + 15],
            values[2 * n + 15 : 2 * n + 18],
            values[2 * n + 18 :].reshape(3, 3),
        )

    def attitude_deviation(self, rotation_ref: np.ndarray) -> np.ndarray:
        """Base rotation since ``rotation_ref`` as a rotation vector (deg) on the reference base
        frame's axes; its norm is the total deviation."""
        _, rot = self.base_pose()
        return np.degrees(rotation_vector(rotation_ref.T @ rot))

    def tool_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """Tool (hand camera) position and rotation matrix, world coordinates."""
        position, rotation = self._tool_frame(self.client_id)
        return np.array(position), _matrix(rotation)

    def _tool_frame(self, cid: int) -> tuple[list[float], Sequence[float]]:
        """The tool's position (world) and rotation matrix (row-major) as Python floats: link 7's
        frame by forward kinematics (no velocity) and the tool offset rotated into the world."""
        link = p.getLinkState(self.body, self.dof - 1, 0, 1, cid)
        r = p.getMatrixFromQuaternion(link[5])
        (x, y, z), (ox, oy, oz) = link[4], self._tool_xyz_link7
        position = [
            x + r[0] * ox + r[1] * oy + r[2] * oz,
            y + r[3] * ox + r[4] * oy + r[5] * oz,
            z + r[6] * ox + r[7] * oy + r[8] * oz,
        ]
        return position, r

    def link_frame_positions(self) -> np.ndarray:
        """7x3 world positions of the link frames, i.e. of the joint origins."""
        states = self.client.getLinkStates(self.body, self._joints, computeForwardKinematics=True)
        return np.array([s[4] for s in states])

    def momentum(self) -> tuple[np.ndarray, np.ndarray]:
        """Total linear momentum and angular momentum about the world origin, world coordinates,
        summed over the base and the links from their CoM states."""
        p_base_world, rot_base_world = self.base_pose()
        v_base_world, w_base_world = self.base_twist()
        bodies = [(self.params.base, p_base_world, rot_base_world, v_base_world, w_base_world)]
        states = self.client.getLinkStates(
            self.body, self._joints, computeLinkVelocity=True, computeForwardKinematics=True
        )
        for link, s in zip(self.params.links, states, strict=True):
            bodies.append((link, np.array(s[0]), _rotation_matrix(s[1]), np.array(s[6]), np.array(s[7])))
        linear_world, angular_world = np.zeros(3), np.zeros(3)
        for link, p_com_world, rot_world, v_com_world, w_world in bodies:
            inertia_world = rot_world @ np.diag(link.inertia_diag) @ rot_world.T
            linear_world += link.mass * v_com_world
            angular_world += inertia_world @ w_world + np.cross(p_com_world, link.mass * v_com_world)
        return linear_world, angular_world

    # ------------------------------------------------------------------ contact
    def clearance(self, max_distance: float = 1.0) -> float:
        """Smallest distance (m) between the base and the arm or two non-adjacent arm links;
        negative when they penetrate, ``max_distance`` when nothing is that close."""
        best, body, cid = max_distance, self.body, self.client_id  # raw calls: at every draw of a start
        for a, b in self._clearance_pairs:
            points = p.getClosestPoints(body, body, max_distance, a, b, physicsClientId=cid)
            for point in points:
                best = min(best, point[8])
        return best

    def in_contact(self) -> bool:
        """Whether the last physics step found contact between non-adjacent parts of the robot."""
        points = p.getContactPoints(self.body, self.body, physicsClientId=self.client_id)
        return any(abs(c[3] - c[4]) > 1 for c in points)

    # ------------------------------------------------------------------ rendering, closing
    def render(
        self,
        width: int = 320,
        height: int = 240,
        camera: Literal["external", "hand"] = "external",
        target: tuple[float, float, float] = (0.6, 0.3, 1.0),
        distance: float = 6.0,
        yaw: float = 40.0,
        pitch: float = -25.0,
    ) -> np.ndarray:
        """An RGB image (height x width x 3, uint8) from an external camera aimed at ``target``
        (world) or from the hand camera looking along the tool's z axis."""
        if camera == "hand":
            eye, rot = self.tool_pose()
            view = self.client.computeViewMatrix(eye, eye + rot[:, 2], rot[:, 1])
            fov, near = 60.0, 0.02
        elif camera == "external":
            view = self.client.computeViewMatrixFromYawPitchRoll(target, distance, yaw, pitch, 0.0, 2)
            fov, near = 45.0, 0.1
        else:
            raise ValueError(f"camera must be 'external' or 'hand', got {camera!r}")
        proj = self.client.computeProjectionMatrixFOV(fov, width / height, near, 50.0)
        image = self.client.getCameraImage(width, height, view, proj, renderer=p.ER_TINY_RENDERER)
        return np.reshape(image[2], (height, width, 4))[:, :, :3].astype(np.uint8)

    def close(self) -> None:
        """Disconnect; calling it again is harmless."""
        if self._client is not None:
            self._client.disconnect()
            self._client = None
            self._cid = -1

    def __reduce_ex__(self, protocol: object) -> NoReturn:
        """Refuse ``copy`` and ``pickle``: a copy would drive this world's client, and dropping
        a copy of the client disconnects it."""
        raise TypeError("a FreeFloatingSimulator owns a pybullet client and cannot be copied or pickled: make another")

    def __enter__(self) -> FreeFloatingSimulator:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # ------------------------------------------------------------------ added for the envs
    def rebuild(self, params: RobotParams) -> None:
        """Replace the robot by one with other inertial parameters, same joints and limits (the
        envs' model error: pybullet cannot move a CoM in place), in a new pybullet world.

        Not ``removeBody`` and a new load in the same world: pybullet keeps the inverse-dynamics
        tree behind ``calculateMassMatrix`` per body, keyed on the body's memory address, and
        never drops it, so a robot allocated where a removed one lived was served the removed
        robot's mass matrix: an episode then depended on the robots before it (while the servo
        read that matrix). A new world keeps nothing of them (in ``gui`` mode, a new window)."""
        _ = self.client  # a closed simulator stays closed
        self.body = self._load(params)
        self.params = params

    def detect_contact(self) -> bool:
        """:meth:`in_contact` for the current pose, without stepping (e.g. right after reset)."""
        p.performCollisionDetection(self.client_id)
        return self.in_contact()
