"""Free-floating pybullet simulator of the space robot, with a joint-velocity servo.

pybullet traps handled here (see ``shared/guides/physics-notes.md``): zero gravity; the hidden
linear/angular damping of 0.04 switched off on the base and every link; inertia read from the
URDF (``URDF_USE_INERTIA_FROM_FILE``); the default velocity motors disabled. pybullet's base
frame is the base's inertial frame, which our URDF makes the base link's frame.

The joint-velocity servo models the arm's joint-level hardware. It is a dead-beat torque servo
on the free-floating joint-space inertia H* of the *simulated* robot,
``tau = H* (qdot_cmd - qdot) / dt``, with H* refreshed once per :meth:`step` call (it changes
slowly). It tracks commands far better than pybullet's velocity motors, whose residual error
would otherwise set the residual reaction. Commands above the joint speed limit, and torques
above the torque limit, are scaled down as a whole vector, which keeps a reactionless command
reactionless. Controllers must never use this class's internals: they read the analytic model.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from itertools import chain
from operator import itemgetter, sub, truediv
from typing import Literal, NoReturn

import numpy as np
from scipy.linalg import lapack

from rn_gym.physics.params import DEFAULT_ROBOT, RobotParams
from rn_gym.physics.rotations import matrix_to_quaternion, quaternion_to_matrix, rotation_vector
from rn_gym.physics.urdf import urdf_file
from rn_gym.validation import check_rotation, check_vector

BASE = -1  # pybullet's link index of the base
_ANGLE, _RATE = itemgetter(0), itemgetter(1)  # a joint's angle and rate in pybullet's getJointStates tuple

JointRateCommand = Callable[[list[float], list[float], list[float]], Sequence[float]]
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


Limits = tuple[list[float], float]
"""Per-joint limits as Python floats, and the smallest of them."""


def _excess(values: Sequence[float], limits: list[float]) -> float:
    """The largest ``|v_i| / limit_i`` of ``values`` where it is above 1, else 1.0 (as
    :func:`~rn_gym.physics.limits.scale_to_limit`, on floats)."""
    return max(1.0, *map(abs, map(truediv, values, limits)))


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
        self._torque_limits: Limits = (self.torque_limit.tolist(), float(self.torque_limit.min()))
        self._speed_limits: Limits = (self.velocity_limit.tolist(), float(self.velocity_limit.min()))
        self._uniform_torque_limit = len(set(self._torque_limits[0])) == 1
        self._zeros = [0.0] * self.dof  # the targets and gains a torque command passes by position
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
        self._tool_xyz_link7 = np.array(params.tool_xyz_link7)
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
        """H* (7x7) of the simulated robot: Schur complement of the base block of pybullet's
        mass matrix (whose velocity order is [w_base, v_base, qdot])."""
        return self._joint_space_inertia(self.joint_states()[0].tolist())

    def _joint_space_inertia(self, q: list[float]) -> np.ndarray:
        """H* at ``q``; LAPACK's gesv called directly is ``np.linalg.solve`` (the same routine,
        the same result) without its checks, a third of its cost here."""
        size = 6 + self.dof
        rows = p.calculateMassMatrix(self.body, q, 0, self.client_id)
        mass = np.fromiter(chain.from_iterable(rows), float, size * size).reshape(size, size)
        m_bb, m_bm = mass[:6, :6], mass[:6, 6:]
        return mass[6:, 6:] - m_bm.T.dot(lapack.dgesv(m_bb, m_bm)[2])

    def step(self, qdot_cmd: np.ndarray | JointRateCommand, substeps: int = 1) -> None:
        """Servo the joints to ``qdot_cmd`` (rad/s) for ``substeps`` physics steps.

        ``qdot_cmd`` is either an array, held for every substep, or a callable
        ``command(q, qdot, w_base) -> qdot_cmd`` evaluated at the start of every substep on the
        state measured there, for commands that follow the state within the hold (e.g.
        re-projected into the reaction null space as the arm moves). Either way each substep's
        command is scaled as a whole vector to the speed limit (``last_command_scale``: the
        smallest scale of the call) and its torque to the torque limit (``last_torque_scale``);
        H* is refreshed once per call.

        The hot path of every env: raw pybullet calls with the client id (the BulletClient
        wrapper costs about 1.5 us a call), passed by position (pybullet's keyword parsing costs
        about 0.5 us a call; the torque call takes zero targets and gains, which torque control
        ignores), the joint states read once per substep and shared by the command and the servo,
        and the limits checked on Python floats, against the smallest limit first. A callable
        command is the package's own and is not checked.
        """
        if not isinstance(substeps, int | np.integer) or substeps < 1:
            raise ValueError(f"substeps must be a positive integer, got {substeps!r}")
        self.last_command_scale = self.last_torque_scale = 1.0
        command: JointRateCommand | None = None
        cmd: Sequence[float]
        if callable(qdot_cmd):
            command, cmd = qdot_cmd, self._zeros
        else:
            cmd = self._speed_limited(check_vector(qdot_cmd, self.dof, "qdot_cmd").tolist())
        body, joints, cid, zeros = self.body, self._joints, self.client_id, self._zeros
        states = p.getJointStates(body, joints, cid)
        gain = self._joint_space_inertia(list(map(_ANGLE, states))) / self.dt
        smallest_torque_limit = self._torque_limits[1]
        for substep in range(substeps):
            if substep:
                states = p.getJointStates(body, joints, cid)
            error = list(map(sub, cmd, map(_RATE, states))) if command is None else self._command_error(command, states)
            tau = gain.dot(error).tolist()  # ndarray.dot: half the cost of @ at this size
            if (largest := max(map(abs, tau))) > smallest_torque_limit:  # one pass when within every limit
                tau = self._torque_limited(tau, largest)
            p.setJointMotorControlArray(body, joints, p.TORQUE_CONTROL, zeros, zeros, tau, zeros, zeros, cid)
            p.stepSimulation(cid)

    def _command_error(self, command: JointRateCommand, states: Sequence[Sequence[object]]) -> list[float]:
        """``command``'s joint rates at the measured joint ``states`` and base rate, scaled as a
        whole to the speed limit (``last_command_scale`` keeps the smallest scale), less the
        measured joint rates: what the servo's torque cancels."""
        cid = self._cid
        _, quat = p.getBasePositionAndOrientation(self.body, cid)
        _, (wx, wy, wz) = p.getBaseVelocity(self.body, cid)
        r = p.getMatrixFromQuaternion(quat)  # base frame to world, row-major: w_base = r^T w_world
        w_base = [
            r[0] * wx + r[3] * wy + r[6] * wz,
            r[1] * wx + r[4] * wy + r[7] * wz,
            r[2] * wx + r[5] * wy + r[8] * wz,
        ]
        qdot = list(map(_RATE, states))
        return list(map(sub, self._speed_limited(command(list(map(_ANGLE, states)), qdot, w_base)), qdot))

    def _speed_limited(self, cmd: Sequence[float]) -> Sequence[float]:
        """``cmd`` scaled as a whole to the speed limit (``last_command_scale`` keeps the smallest
        scale of the step), against the smallest limit first: one pass when within every limit."""
        speed_limits, smallest = self._speed_limits
        if max(map(abs, cmd)) <= smallest or (ratio := _excess(cmd, speed_limits)) <= 1.0:
            return cmd
        self.last_command_scale = min(self.last_command_scale, 1.0 / ratio)
        return [c * (1.0 / ratio) for c in cmd]

    def _torque_limited(self, tau: list[float], largest: float) -> list[float]:
        """``tau``, whose largest magnitude is ``largest``, scaled as a whole to the torque limit
        (``last_torque_scale`` keeps the smallest scale of the step). Under one limit for every
        joint the ratio is ``largest / limit``: division is monotonic, so it is the largest
        ``|tau_i| / limit``, the same float."""
        torque_limits, smallest = self._torque_limits
        ratio = largest / smallest if self._uniform_torque_limit else _excess(tau, torque_limits)
        if ratio <= 1.0:
            return tau
        self.last_torque_scale = min(self.last_torque_scale, 1.0 / ratio)
        return [t / ratio for t in tau]

    # ------------------------------------------------------------------ state readers
    def joint_states(self) -> tuple[np.ndarray, np.ndarray]:
        """Joint angles (rad) and rates (rad/s)."""
        states = p.getJointStates(self.body, self._joints, self.client_id)
        return np.array([s[0] for s in states]), np.array([s[1] for s in states])

    def base_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """Base CoM position (world) and base rotation matrix (base frame to world)."""
        pos, quat = p.getBasePositionAndOrientation(self.body, self.client_id)
        return np.array(pos), quaternion_to_matrix(quat)

    def base_twist(self) -> tuple[np.ndarray, np.ndarray]:
        """Base CoM linear velocity and base angular velocity, both in world coordinates."""
        v_world, w_world = p.getBaseVelocity(self.body, self.client_id)
        return np.array(v_world), np.array(w_world)

    def base_angular_velocity_base(self) -> np.ndarray:
        """Base angular velocity in base-frame coordinates (what eq. 3 predicts)."""
        return np.array(self._base_angular_velocity_base(self.client_id))

    def _base_angular_velocity_base(self, cid: int) -> list[float]:
        _, quat = p.getBasePositionAndOrientation(self.body, cid)
        _, (wx, wy, wz) = p.getBaseVelocity(self.body, cid)
        r = p.getMatrixFromQuaternion(quat)  # base frame to world, row-major: w_base = r^T w_world
        return [r[0] * wx + r[3] * wy + r[6] * wz, r[1] * wx + r[4] * wy + r[7] * wz, r[2] * wx + r[5] * wy + r[8] * wz]

    def attitude_deviation(self, rotation_ref: np.ndarray) -> np.ndarray:
        """Base rotation since ``rotation_ref`` as a rotation vector (deg) on the reference base
        frame's axes; its norm is the total deviation."""
        _, rot = self.base_pose()
        return np.degrees(rotation_vector(rotation_ref.T @ rot))

    def tool_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """Tool (hand camera) position and rotation matrix, world coordinates."""
        state = p.getLinkState(self.body, self.dof - 1, 0, 1, self.client_id)  # no velocity, forward kinematics
        rot = quaternion_to_matrix(state[5])
        return np.array(state[4]) + rot @ self._tool_xyz_link7, rot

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
            bodies.append((link, np.array(s[0]), quaternion_to_matrix(s[1]), np.array(s[6]), np.array(s[7])))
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
        robot's mass matrix (hence its servo's H*): an episode then depended on the robots
        before it. A new world keeps nothing of them (in ``gui`` mode, a new window)."""
        _ = self.client  # a closed simulator stays closed
        self.body = self._load(params)
        self.params = params

    def detect_contact(self) -> bool:
        """:meth:`in_contact` for the current pose, without stepping (e.g. right after reset)."""
        p.performCollisionDetection(self.client_id)
        return self.in_contact()
