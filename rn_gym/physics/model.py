"""Analytic momentum model of the free-floating robot (pinocchio), independent of the simulator.

Conventions, kept throughout rn-gym:
- every vector and matrix is in **base-frame** coordinates (the base link's principal axes,
  origin at the base CoM), so the model never needs the base pose;
- the base's translation is eliminated with zero linear momentum (p = 0), as in eq. (2);
  after that the angular momentum no longer depends on the reference point;
- ``q`` and ``qdot`` are the 7 joint angles (rad) and rates (rad/s), joint 1 first.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from functools import cached_property
from pathlib import Path

import numba
import numpy as np
import pinocchio as pin

from rn_gym.physics.params import DEFAULT_ROBOT, RobotParams
from rn_gym.physics.urdf import urdf_text, write_urdf
from rn_gym.validation import check_vector

_NB = 6  # free-flyer velocity size (pinocchio: linear first, then angular)
_LIN, _ANG = slice(0, 3), slice(3, 6)


@numba.njit(cache=True)
def _base_eliminated(mass: np.ndarray, n_base: int) -> np.ndarray:
    """``M_mm - M_bm^T M_bb^-1 M_bm`` of a symmetric positive definite ``mass`` whose first
    ``n_base`` rows and columns are the base's, by the Cholesky factor ``L`` of ``M_bb``:
    ``Y = L^-1 M_bm``, then ``M_mm - Y^T Y``. Compiled (numba): the simulator's servo makes one
    at every control step, where NumPy and LAPACK's per-call costs exceeded the arithmetic."""
    n = mass.shape[0]
    factor = np.zeros((n_base, n_base))
    for j in range(n_base):
        pivot = mass[j, j]
        for k in range(j):
            pivot -= factor[j, k] * factor[j, k]
        factor[j, j] = np.sqrt(pivot)
        for i in range(j + 1, n_base):
            entry = mass[i, j]
            for k in range(j):
                entry -= factor[i, k] * factor[j, k]
            factor[i, j] = entry / factor[j, j]
    y = np.empty((n_base, n - n_base))
    for c in range(n - n_base):
        for i in range(n_base):
            entry = mass[i, n_base + c]
            for k in range(i):
                entry -= factor[i, k] * y[k, c]
            y[i, c] = entry / factor[i, i]
    joint = np.empty((n - n_base, n - n_base))
    for r in range(n - n_base):
        for c in range(r, n - n_base):
            entry = mass[n_base + r, n_base + c]
            for k in range(n_base):
                entry -= y[k, r] * y[k, c]
            joint[r, c] = joint[c, r] = entry
    return joint


_CHAIN_COLUMNS = 22  # per body: placement rotation (9), translation (3), axis (3), mass, CoM (3), inertia (3)


@numba.njit(cache=True)
def _chain_momentum_map(q: tuple[float, ...], chain: np.ndarray, frames: np.ndarray) -> np.ndarray:
    """``[M~w M~wm]`` (3 x (3 + dof), base frame) of a serial chain on a free base at the origin,
    unrotated: the angular momentum about the system CoM per unit base angular velocity and per
    unit joint rate (the base's translation adds none about the CoM).

    Row ``b`` of ``chain`` is body ``b`` (0 the base, ``i`` the link of joint ``i``): its
    placement in its parent's frame (rotation row-major, translation), its joint's unit axis in
    its own frame, its mass, CoM and principal inertias on its own axes (the URDF's inertial
    frames are unrotated); ``frames`` (bodies x 16) is scratch. Per generalized rate moving body
    ``b`` at ``omega_b`` with CoM velocity ``v_b`` the column is
    ``sum_b R_b I_b R_b^T omega_b + m_b (c_b - c) x v_b``: base rate ``e_k`` moves every body,
    ``omega_b = e_k``, ``v_b = e_k x c_b``; joint ``j`` (axis ``z_j`` through ``p_j``) the bodies
    after it, ``omega_b = z_j``, ``v_b = z_j x (c_b - p_j)``. Compiled (numba), on scalars: the
    held mode asks it at every physics substep, where pinocchio's centroidal map cost more in
    its binding than in its arithmetic."""
    bodies = chain.shape[0]
    # frames[b]: rotation (9, row-major), origin (3), CoM (3), unused (1)
    frames[0, :] = 0.0
    frames[0, 0] = frames[0, 4] = frames[0, 8] = 1.0
    for k in range(3):
        frames[0, 12 + k] = chain[0, 16 + k]
    for b in range(1, bodies):
        x, y, z = chain[b, 12], chain[b, 13], chain[b, 14]
        c, s = math.cos(q[b - 1]), math.sin(q[b - 1])
        t = 1.0 - c
        turn = (
            c + x * x * t, x * y * t - z * s, x * z * t + y * s,
            y * x * t + z * s, c + y * y * t, y * z * t - x * s,
            z * x * t - y * s, z * y * t + x * s, c + z * z * t,
        )  # fmt: skip
        for i in range(3):
            fixed0 = fixed1 = fixed2 = 0.0
            position = frames[b - 1, 9 + i]
            for m in range(3):
                parent = frames[b - 1, 3 * i + m]
                fixed0 += parent * chain[b, 3 * m]
                fixed1 += parent * chain[b, 3 * m + 1]
                fixed2 += parent * chain[b, 3 * m + 2]
                position += parent * chain[b, 9 + m]
            frames[b, 9 + i] = position
            for k in range(3):
                frames[b, 3 * i + k] = fixed0 * turn[k] + fixed1 * turn[3 + k] + fixed2 * turn[6 + k]
        for i in range(3):
            frames[b, 12 + i] = frames[b, 9 + i]
            for k in range(3):
                frames[b, 12 + i] += frames[b, 3 * i + k] * chain[b, 16 + k]
    total = cx = cy = cz = 0.0
    for b in range(bodies):
        mass = chain[b, 15]
        total += mass
        cx, cy, cz = cx + mass * frames[b, 12], cy + mass * frames[b, 13], cz + mass * frames[b, 14]
    cx, cy, cz = cx / total, cy / total, cz / total
    out = np.zeros((3, bodies + 2))
    for column in range(bodies + 2):
        first = 0 if column < 3 else column - 2  # the first body the rate moves
        if column < 3:
            wx, wy, wz = 1.0 if column == 0 else 0.0, 1.0 if column == 1 else 0.0, 1.0 if column == 2 else 0.0
            px = py = pz = 0.0
        else:  # the joint's axis: its body's rotation times its own axis, which the turn keeps
            r = frames[first]
            ax, ay, az = chain[first, 12], chain[first, 13], chain[first, 14]
            wx, wy, wz = (
                r[0] * ax + r[1] * ay + r[2] * az,
                r[3] * ax + r[4] * ay + r[5] * az,
                r[6] * ax + r[7] * ay + r[8] * az,
            )
            px, py, pz = frames[first, 9], frames[first, 10], frames[first, 11]
        lx = ly = lz = 0.0
        for b in range(first, bodies):
            r = frames[b]
            mass = chain[b, 15]
            ex, ey, ez = frames[b, 12] - px, frames[b, 13] - py, frames[b, 14] - pz
            vx, vy, vz = wy * ez - wz * ey, wz * ex - wx * ez, wx * ey - wy * ex
            rx, ry, rz = frames[b, 12] - cx, frames[b, 13] - cy, frames[b, 14] - cz
            lx += mass * (ry * vz - rz * vy)
            ly += mass * (rz * vx - rx * vz)
            lz += mass * (rx * vy - ry * vx)
            # R diag(I) R^T omega
            bx = (r[0] * wx + r[3] * wy + r[6] * wz) * chain[b, 19]
            by = (r[1] * wx + r[4] * wy + r[7] * wz) * chain[b, 20]
            bz = (r[2] * wx + r[5] * wy + r[8] * wz) * chain[b, 21]
            lx += r[0] * bx + r[1] * by + r[2] * bz
            ly += r[3] * bx + r[4] * by + r[5] * bz
            lz += r[6] * bx + r[7] * by + r[8] * bz
        out[0, column], out[1, column], out[2, column] = lx, ly, lz
    return out


def skew(v: np.ndarray) -> np.ndarray:
    """The cross-product matrix [v x]."""
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


class SpaceRobotModel:
    """Momentum, interference inertia and Jacobians of the free-floating robot (eqs. 1-3, 6)."""

    def __init__(self, params: RobotParams = DEFAULT_ROBOT) -> None:
        self.params = params
        self.model = pin.buildModelFromXML(urdf_text(params), pin.JointModelFreeFlyer())
        self.dof = params.dof
        self._q_full = pin.neutral(self.model)
        self._joint_ids = [self.model.getJointId(j.name) for j in params.joints]
        tool = pin.SE3(np.eye(3), np.array(params.tool_xyz_link7))
        self._tool_frame = self.model.addFrame(pin.Frame("tool", self._joint_ids[-1], tool, pin.FrameType.OP_FRAME))
        self.data = self.model.createData()

    @cached_property
    def urdf_path(self) -> Path:
        """The robot's URDF as a file (the collision model reads one), written when first asked
        for: a model made for a per-episode robot (the simulator's servo) writes nothing."""
        return write_urdf(self.params)

    @classmethod
    def default(cls) -> SpaceRobotModel:
        """The model of the default robot of :mod:`rn_gym.physics.params`."""
        return cls(DEFAULT_ROBOT)

    # ------------------------------------------------------------------ inertia
    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """Full (6+7)x(6+7) inertia of eq. (1), velocity order [v_base, w_base, qdot], base frame."""
        return self._mass_matrix(check_vector(q, self.dof, "q"))

    def _mass_matrix(self, q: np.ndarray | Sequence[float]) -> np.ndarray:
        """:meth:`mass_matrix` at an unchecked ``q``. pinocchio's Python ``crba`` returns a fresh
        matrix already symmetrized (its binding copies the upper triangle down: a test holds it
        to that), so adding 0.0, which turns signed zeros positive and leaves every other entry
        as it is, gives the upper triangle mirrored (``triu(M) + triu(M, 1).T``) bit for bit at a
        twentieth of its cost: the fold integrator of the PTP planners calls it thousands of
        times a plan."""
        self._q_full[7:] = q
        mass = pin.crba(self.model, self.data, self._q_full)
        mass += 0.0
        return mass

    def interference_inertia(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(M~w 3x3, M~wm 3x7) of eq. (2): l = M~w w_base + M~wm qdot with p = 0, base frame."""
        mass = self.mass_matrix(q)
        m_wv = mass[_ANG, _LIN]
        m_w = mass[_ANG, _ANG] - m_wv @ mass[_LIN, _ANG] / mass[0, 0]
        return m_w, self._coupling(mass)

    def arm_interference_inertia(self, q: np.ndarray | Sequence[float]) -> np.ndarray:
        """M~wm (3x7) of :meth:`interference_inertia`, the same to the last bit, without
        M~w and without checking ``q``: for the package's own integrators, which call it at
        every step of a planned path."""
        return self._coupling(self._mass_matrix(q))

    @staticmethod
    def _coupling(mass: np.ndarray) -> np.ndarray:
        """M~wm from eq. (1)'s inertia: its arm columns' angular rows less the base translation's
        share (the linear block is ``m_total E`` in the base frame)."""
        return mass[_ANG, _NB:] - mass[_ANG, _LIN] @ mass[_LIN, _NB:] / mass[0, 0]

    def angular_momentum_map(self, q: np.ndarray | Sequence[float]) -> np.ndarray:
        """``[M~w M~wm]`` (3x10) of eq. (2), so that l = [M~w M~wm] [w_base; qdot], base frame:
        the angular momentum about the CoM per unit base rate and joint rate, with the base at
        the origin, unrotated, by the chain's kinematics (:func:`_chain_momentum_map`, compiled;
        the angular rows of pinocchio's centroidal momentum map, to rounding: a test holds them
        together). They are the Schur complement of eq. (1)'s linear block (p = 0) without
        forming it: moving the base at fixed w_base and qdot translates the whole robot, which
        adds no angular momentum about its CoM. Equal to :meth:`interference_inertia` to
        rounding (1e-13 on entries up to 2,500), not to the last bit, and a test holds them to
        each other (1e-11).

        Two owners of one quantity, on purpose: the CRBA's Schur complement
        (:meth:`interference_inertia`) is what the controllers and the planner read, whose
        figures follow the last bit, and the same 3x10 from it costs several times this map's at
        every physics substep of the held mode; either one serving both would move one side's
        results or slow the held mode.

        The hot path of the ``null_space`` action mode: ``q`` (7 floats) is not checked; a fresh
        array at every call."""
        return _chain_momentum_map(tuple(q), self._chain, self._chain_frames)

    @cached_property
    def _chain(self) -> np.ndarray:
        """The rows :func:`_chain_momentum_map` reads, from pinocchio's model of the URDF: each
        body's placement in its parent, its joint's axis, its mass, CoM and principal inertias
        (the URDF's inertias are diagonal on unrotated inertial frames: checked here)."""
        if list(self.model.parents) != [0, *range(self.dof + 1)]:
            raise ValueError("the momentum map's kernel reads a serial chain on a free base")
        chain = np.zeros((self.dof + 1, _CHAIN_COLUMNS))
        chain[0, :9] = np.eye(3).ravel()  # the base: at the origin, unrotated
        for body in range(self.dof + 1):
            joint = body + 1  # pinocchio's joint 1 is the free flyer that carries the base
            if body:
                placement = self.model.jointPlacements[joint]
                chain[body, :9], chain[body, 9:12] = placement.rotation.ravel(), placement.translation
                chain[body, 12:15] = self.params.joints[body - 1].axis
            inertia = self.model.inertias[joint]
            if np.count_nonzero(inertia.inertia - np.diag(np.diag(inertia.inertia))):
                raise ValueError(f"body {body}'s inertia is not diagonal on its own axes")
            chain[body, 15], chain[body, 16:19], chain[body, 19:22] = (
                inertia.mass,
                inertia.lever,
                np.diag(inertia.inertia),
            )
        return chain

    @cached_property
    def _chain_frames(self) -> np.ndarray:
        return np.zeros((self.dof + 1, 16))  # scratch of _chain_momentum_map

    def base_angular_velocity(self, q: np.ndarray, qdot: np.ndarray) -> np.ndarray:
        """Base angular velocity in the base frame with zero momentum, eq. (3): -M~w^-1 M~wm qdot."""
        m_w, m_wm = self.interference_inertia(q)
        return -np.linalg.solve(m_w, m_wm @ check_vector(qdot, self.dof, "qdot"))

    def free_floating_joint_inertia(self, q: np.ndarray) -> np.ndarray:
        """H* (7x7): joint-space inertia with the base free and the momentum zero (Schur complement)."""
        return self.joint_inertia_base_free(check_vector(q, self.dof, "q"))

    def joint_inertia_base_free(self, q: np.ndarray | Sequence[float]) -> np.ndarray:
        """H* of :meth:`free_floating_joint_inertia` at an unchecked ``q`` (7 floats): for the
        simulator's servo, which makes one at every control step."""
        return _base_eliminated(self._mass_matrix(q), _NB)

    # ------------------------------------------------------------------ kinematics
    def _kinematics(self, q: np.ndarray) -> None:
        self._q_full[7:] = check_vector(q, self.dof, "q")
        pin.computeJointJacobians(self.model, self.data, self._q_full)
        pin.updateFramePlacements(self.model, self.data)

    def tool_pose(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Tool (hand camera) position from the base CoM and rotation matrix, base frame."""
        self._q_full[7:] = check_vector(q, self.dof, "q")
        pin.framesForwardKinematics(self.model, self.data, self._q_full)
        placement = self.data.oMf[self._tool_frame]
        return placement.translation.copy(), placement.rotation.copy()

    def tool_jacobian(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(Jv, Jw), 3x7 each: tool linear and angular velocity per joint rate, base held still."""
        self._kinematics(q)
        jac = pin.getFrameJacobian(self.model, self.data, self._tool_frame, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        return jac[_LIN, _NB:].copy(), jac[_ANG, _NB:].copy()

    def generalized_jacobian(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(Jv*, Jw*), 3x7 each: tool velocity per joint rate of the free-floating system (p = l = 0)."""
        mass = self.mass_matrix(q)
        self._kinematics(q)
        jac = pin.getFrameJacobian(self.model, self.data, self._tool_frame, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        base_per_joint = -np.linalg.solve(mass[:_NB, :_NB], mass[:_NB, _NB:])
        jac_star = jac[:, _NB:] + jac[:, :_NB] @ base_per_joint
        return jac_star[_LIN].copy(), jac_star[_ANG].copy()

    # ------------------------------------------------------------------ eq. (6)
    def interference_split(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Eq. (6): M~wm = rotational + translational, each 3x7 in the base frame.

        rotational = sum_i I_i Jw_i (the links' own rotation); translational =
        sum_i m_i [r_i x] Jv_i - (m_Cm^2 / m_Cs) [r_Cm x] J_Cm (the moment of the links'
        translational momentum, with the base's reaction translation folded in), where r_i runs
        from the base CoM to link i's CoM and Cm is the manipulator's CoM.
        """
        self._kinematics(q)
        rotational = np.zeros((3, self.dof))
        moment = np.zeros((3, self.dof))
        m_r_cm, m_j_cm = np.zeros(3), np.zeros((3, self.dof))
        for link, jid in zip(self.params.links, self._joint_ids, strict=True):
            placement = self.data.oMi[jid]
            jac = pin.getJointJacobian(self.model, self.data, jid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
            jw = jac[_ANG, _NB:]
            com_offset = placement.rotation @ np.array(link.com_xyz)
            r_i = placement.translation + com_offset
            jv = jac[_LIN, _NB:] - skew(com_offset) @ jw
            inertia = placement.rotation @ np.diag(link.inertia_diag) @ placement.rotation.T
            rotational += inertia @ jw
            moment += link.mass * skew(r_i) @ jv
            m_r_cm += link.mass * r_i
            m_j_cm += link.mass * jv
        m_cm, m_cs = self.params.manipulator_mass, self.params.system_mass
        r_cm, j_cm = m_r_cm / m_cm, m_j_cm / m_cm
        translational = moment - (m_cm**2 / m_cs) * skew(r_cm) @ j_cm
        return rotational, translational
