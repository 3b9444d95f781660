"""Analytic momentum model of the free-floating robot (pinocchio), independent of the simulator.

Conventions, kept throughout rn-gym:
- every vector and matrix is in **base-frame** coordinates (the base link's principal axes,
  origin at the base CoM), so the model never needs the base pose;
- the base's translation is eliminated with zero linear momentum (p = 0), as in eq. (2);
  after that the angular momentum no longer depends on the reference point;
- ``q`` and ``qdot`` are the 7 joint angles (rad) and rates (rad/s), joint 1 first.
"""

from __future__ import annotations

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
        the angular rows of pinocchio's centroidal momentum map with the base at the origin,
        unrotated. They are the Schur complement of eq. (1)'s linear block (p = 0) without
        forming it: moving the base at fixed w_base and qdot translates the whole robot, which
        adds no angular momentum about its CoM, so the base-translation columns are zero. Equal
        to :meth:`interference_inertia` to rounding (1e-13 on entries up to 2,500), not to the
        last bit, and a test holds them to each other (1e-11).

        Two owners of one quantity, on purpose: the CRBA's Schur complement
        (:meth:`interference_inertia`) is what the controllers and the planner read, whose
        figures follow the last bit, and the same 3x10 from it costs about three times this
        map's at every physics substep of the held mode (measured 20 us against 6.5 us on the
        project's 2-core machine, loaded); either one serving both would move one side's
        results or slow the held mode.

        The hot path of the ``null_space`` action mode: ``q`` (7 floats) is not checked. Rows of
        the fresh array pinocchio returns at every call (a view: no copy needed, and its rows are
        contiguous, so NumPy's products on it are those of a C-ordered copy, to the bit)."""
        self._q_full[7:] = q
        return pin.computeCentroidalMap(self.model, self.data, self._q_full)[_ANG, _ANG.start :]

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
