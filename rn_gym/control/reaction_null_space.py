"""Reaction null-space tools on the analytic model: eqs. (4), (5), (7) and (8) of the paper, the
law of the envs' held (``null_space``) action mode, and the paper's partitions of the joints into
independent and dependent ones.

All matrices are in base-frame coordinates, as :class:`rn_gym.physics.model.SpaceRobotModel` gives them.

Guarded inverses. Every matrix these laws invert goes through :func:`guarded_pinv`, which watches
its smallest singular value ``sigma_min`` against a :class:`Guard` stated in that matrix's own
units. While ``sigma_min >= guard.threshold`` the exact Moore-Penrose pseudo-inverse is used, so
the command is reactionless to rounding. Below it the inverse switches to damped least squares,
``A^T (A A^T + d^2 E)^-1`` with the damping ``d`` equal to the threshold, which stays bounded
(gain at most ``1 / (2 d)`` per singular direction) and is reported in
``GuardedInverse.fallback``; the command then keeps a small reaction along the near-singular
direction instead of blowing up. Controllers that follow a null-space *direction*
(:func:`null_space_direction`) stop instead, since a degenerate null space has no direction.

The two guards (figures from 300 random configurations of the default robot):

- :data:`JACOBIAN_GUARD`, 0.05 (rad/s per rad/s), for angular Jacobians and eq. (8)'s effective
  Jacobian: their columns have unit scale (largest singular value about 1.3), so 0.05 is 4% of
  it; the wrist singularity (joint 6 at 90 deg) gives 0.
- :data:`INERTIA_GUARD`, 0.5 N m s, for ``M~wm`` and its column blocks ``M~wmD``: their largest
  singular value is 50 to 800 N m s, but the smallest one belongs to the arm's slender axis and is
  1 to 30 N m s at regular configurations (1st percentile 1.3 for joints 1-4); below 0.5 N m s
  cancelling 1 N m s would take more than 2 rad/s of the dependent joints. The wrist alone
  (about 0.03 N m s, link 7's axial inertia) is below it.

Eq. (7) stacks both kinds of rows; ``M~wm`` is divided by :data:`INERTIA_PER_JACOBIAN_GUARD`
(10 N m s) first, so that the Jacobian guard on the stack means "Jw within 0.05 and M~wm within
0.5 N m s along one joint direction". Row scaling does not change the exact solution of eq. (7).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.linalg import _umath_linalg

from rn_gym.control.held_kernel import held_joint_rates
from rn_gym.physics.model import SpaceRobotModel
from rn_gym.physics.params import ARM_JOINTS, WRIST_JOINTS

if TYPE_CHECKING:
    from rn_gym.physics.simulator import JointRateCommand


@dataclass(frozen=True)
class Guard:
    """Smallest singular value below which a matrix is treated as singular, in the matrix's
    units; also the damping of its damped-least-squares fallback."""

    threshold: float
    unit: str


JACOBIAN_GUARD = Guard(0.05, "rad/s per rad/s")
INERTIA_GUARD = Guard(0.5, "N m s")
INERTIA_PER_JACOBIAN_GUARD = INERTIA_GUARD.threshold / JACOBIAN_GUARD.threshold
_GUARD_SQUARED = INERTIA_GUARD.threshold**2
"""Scale (N m s) dividing ``M~wm`` in eq. (7)'s stacked matrix, so one guard watches both blocks."""

N_DEPENDENT_MIN = 3  # eq. (5) cancels a 3-D reaction: at least 3 dependent joints


@dataclass(frozen=True)
class GuardedInverse:
    """A pseudo-inverse, the smallest singular value of the matrix inverted, and the fallback
    taken (``None``: exact pseudo-inverse; otherwise a text naming the matrix)."""

    matrix: np.ndarray
    sigma_min: float
    fallback: str | None


def _thin_svd(a: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``np.linalg.svd(a, full_matrices=False)`` of a real 2-D ``a``: the same LAPACK gufunc
    (``_umath_linalg.svd_s``, the one ``np.linalg.svd`` calls), so the same bits, without the
    wrapper's type dispatch and error-state context, which cost more than the decomposition of
    a 3x3 (the PTP planners' folds make thousands a plan). A decomposition that did not converge
    (NaN singular values) is redone by ``np.linalg.svd``, which raises ``LinAlgError``."""
    u, s, vt = _umath_linalg.svd_s(a, signature="d->ddd")
    if np.isnan(s[-1]):
        return np.linalg.svd(a, full_matrices=False)
    return u, s, vt


def guarded_pinv(a: np.ndarray, what: str, guard: Guard) -> GuardedInverse:
    """Right pseudo-inverse of ``a`` (m x n, m <= n, full row rank expected), damped least
    squares when its smallest singular value is below ``guard.threshold``. ``V diag(g) U^T`` is
    formed as ``(V * g) U^T``: the same entries (a product with a diagonal matrix adds exact
    zeros) without the diagonal matrix."""
    if a.shape[0] > a.shape[1]:
        raise ValueError(f"guarded_pinv inverts square or wide matrices, got {a.shape}")
    u, s, vt = _thin_svd(a)
    sigma_min = float(s[-1])
    if sigma_min >= guard.threshold:
        return GuardedInverse((vt.T * (1.0 / s)) @ u.T, sigma_min, None)
    gains = s / (s**2 + guard.threshold**2)
    fallback = (
        f"{what}: sigma_min {sigma_min:.3g} < {guard.threshold:g} {guard.unit}, "
        f"damped least squares ({guard.threshold:g})"
    )
    return GuardedInverse((vt.T * gains) @ u.T, sigma_min, fallback)


@dataclass(frozen=True)
class JointSplit:
    """Independent joints ``I`` and dependent (compensating) joints ``D`` of eq. (5), 0-based.

    Joints in neither set are held fixed (e.g. the wrist while the arm folds).
    """

    independent: tuple[int, ...]
    dependent: tuple[int, ...]

    def __post_init__(self) -> None:
        if len(self.dependent) < N_DEPENDENT_MIN:
            raise ValueError(f"eq. (5) needs at least {N_DEPENDENT_MIN} dependent joints, got {self.dependent}")
        if set(self.independent) & set(self.dependent):
            raise ValueError(f"joints {set(self.independent) & set(self.dependent)} are both independent and dependent")
        if len({*self.independent, *self.dependent}) != len(self.independent) + len(self.dependent):
            raise ValueError("a joint is listed twice")

    def full(self, dof: int, qdot_independent: np.ndarray, qdot_dependent: np.ndarray) -> np.ndarray:
        """The dof-vector with the independent and dependent rates in place, fixed joints zero."""
        qdot = np.zeros(dof)
        qdot.put(self.independent, qdot_independent)  # ndarray.put: qdot[list] = ... without the indexing
        qdot.put(self.dependent, qdot_dependent)
        return qdot


def reaction_null_space_projector(m_wm: np.ndarray) -> tuple[np.ndarray, GuardedInverse]:
    """Eq. (4): ``P_RNS = E - M~wm^+ M~wm``; any ``P_RNS qdot_a`` is reactionless."""
    inverse = guarded_pinv(m_wm, "M~wm (eq. 4)", INERTIA_GUARD)
    return np.eye(m_wm.shape[1]) - inverse.matrix @ m_wm, inverse


def null_space_joint_rates(
    model: SpaceRobotModel, actuated: Sequence[int], rates: np.ndarray, absorb_momentum: bool = True
) -> JointRateCommand:
    """The held (``null_space``) action mode's law for one hold of ``rates`` (of the ``actuated``
    joints): a command ``command(q, qdot, w_base)`` giving its joint rates (rad/s, all joints) at
    one measured state, on the analytic ``model`` only.

    ``rates`` are projected into the reaction null space of ``M~wmA = M~wm[:, actuated]`` at
    ``q`` (eq. 4, ``P rates``). With ``absorb_momentum`` the actuated joints also take up the
    whole measured angular momentum ``h = M~w w_base + M~wm qdot`` (base frame, from the measured
    base rate and joint rates): ``qdot_cmd = P rates + M~wmA^+ h``, with the guarded
    pseudo-inverse of eq. (4). Since the momentum stays at ``h``, the base rate
    ``M~w^-1 (h - M~wm qdot_cmd)`` this command leaves is zero: whatever momentum the integrator
    or the model error put into the base is handed to the arm instead of turning the base on.
    ``P rates`` alone keeps any such momentum in the base.

    In closed form, from the momentum that ``rates`` leave over, ``h - M~wmA rates``:
    ``P rates + M~wmA^+ h = rates + M~wmA^T (M~wmA M~wmA^T + d^2 E)^-1 (h - M~wmA rates)``, one
    3x3 solve in place of an SVD. ``V diag(s / (s^2 + d^2)) U^T = A^T (A A^T + d^2 E)^-1``, so
    ``d = 0`` while ``sigma_min >= INERTIA_GUARD.threshold`` gives the exact pseudo-inverse and
    ``d = threshold`` below it the same damped least squares as :func:`guarded_pinv`; the guard
    ``sigma_min^2 >= threshold^2`` is the smallest eigenvalue of ``M~wmA M~wmA^T`` against it.

    Evaluated at every physics substep with the package's own measurements, so nothing is
    checked; what depends on ``rates`` alone is made here, once per hold, and the arithmetic of
    one substep is one compiled call (:func:`rn_gym.control.held_kernel.held_joint_rates`). The
    command's rates are one array, rewritten at every call: the simulator's servo reads them at
    once.
    """
    dof = model.dof
    columns = np.array([3 + joint for joint in actuated])
    laid = np.zeros(3 + dof)
    laid[columns] = rates
    rates = np.array(rates, dtype=float)
    unmeasured = (0.0,) * (3 + dof)  # without absorb_momentum: the rates projected, no momentum handed over
    out = np.zeros(dof)  # the joints not actuated stay at zero
    angular_momentum_map = model.angular_momentum_map

    def command(q: Sequence[float], qdot: Sequence[float], w_base: Sequence[float]) -> np.ndarray:
        measured = (*w_base, *qdot) if absorb_momentum else unmeasured
        held_joint_rates(angular_momentum_map(q), measured, laid, columns, rates, _GUARD_SQUARED, out)
        return out

    return command


def compensation_map(m_wm: np.ndarray, split: JointSplit) -> tuple[np.ndarray, GuardedInverse]:
    """Eq. (5) as a matrix: ``qdot_D = K qdot_I`` with ``K = -M~wmD^+ M~wmI``."""
    inverse = guarded_pinv(m_wm.take(split.dependent, axis=1), "M~wmD (eq. 5)", INERTIA_GUARD)
    return -inverse.matrix @ m_wm.take(split.independent, axis=1), inverse


def partitioned_compensation(
    m_wm: np.ndarray, split: JointSplit, qdot_independent: np.ndarray
) -> tuple[np.ndarray, GuardedInverse]:
    """Eq. (5): the full joint-rate vector whose dependent joints cancel the independent
    joints' interference angular momentum."""
    k, inverse = compensation_map(m_wm, split)
    return split.full(m_wm.shape[1], qdot_independent, k @ qdot_independent), inverse


def extended_jacobian_rates(
    jw: np.ndarray, m_wm: np.ndarray, w_ref_base: np.ndarray
) -> tuple[np.ndarray, GuardedInverse]:
    """Eq. (7): ``qdot = [Jw; M~wm]^+ [w_ref; 0]``, tool angular velocity with zero reaction.

    The inverse returned is that of ``[Jw; M~wm / INERTIA_PER_JACOBIAN_GUARD]``, dimensionless."""
    stacked = np.vstack([jw, m_wm / INERTIA_PER_JACOBIAN_GUARD])
    inverse = guarded_pinv(stacked, f"[Jw; M~wm / {INERTIA_PER_JACOBIAN_GUARD:g} N m s] (eq. 7)", JACOBIAN_GUARD)
    return inverse.matrix @ np.concatenate([w_ref_base, np.zeros(3)]), inverse


def inspection_rates(
    jw: np.ndarray, m_wm: np.ndarray, split: JointSplit, w_ref_base: np.ndarray
) -> tuple[np.ndarray, tuple[GuardedInverse, GuardedInverse]]:
    """Eq. (8): ``qdot_I = (JwI + JwD K)^-1 w_ref`` with K of eq. (5), then ``qdot_D = K qdot_I``.

    ``split`` has 3 independent joints (the paper: the wrist, joints 5-7).
    """
    k, inverse_d = compensation_map(m_wm, split)
    jw_effective = jw[:, list(split.independent)] + jw[:, list(split.dependent)] @ k
    inverse_i = guarded_pinv(jw_effective, "JwI - JwD M~wmD^+ M~wmI (eq. 8)", JACOBIAN_GUARD)
    qdot_independent = inverse_i.matrix @ w_ref_base
    return split.full(m_wm.shape[1], qdot_independent, k @ qdot_independent), (inverse_d, inverse_i)


def null_space_direction(m_wm_d: np.ndarray) -> tuple[np.ndarray | None, float]:
    """Unit basis vector of the 1-D null space of a 3x4 ``M~wmD`` (paper 4.2), and the smallest
    nonzero singular value; ``None`` when that value is below ``INERTIA_GUARD`` (the null space
    is then 2-D or nearly so and has no single direction: the caller stops)."""
    if m_wm_d.shape[0] + 1 != m_wm_d.shape[1]:
        raise ValueError(f"a 1-D null space needs a 3x4 matrix, got {m_wm_d.shape}")
    _, s, vt = np.linalg.svd(m_wm_d)
    sigma_min = float(s[-1])
    return (vt[-1] if sigma_min >= INERTIA_GUARD.threshold else None), sigma_min


def fallback_text(*inverses: GuardedInverse) -> str | None:
    """The fallbacks taken by a step's inverses joined, ``None`` when all were exact."""
    texts = [inv.fallback for inv in inverses if inv.fallback]
    return "; ".join(texts) if texts else None


INSPECTION_SPLIT = JointSplit(independent=WRIST_JOINTS, dependent=ARM_JOINTS)
"""Paper 4.1, eq. (8): the wrist (joints 5-7) turns the camera, joints 1-4 compensate."""

FOLD_SPLIT = JointSplit(independent=ARM_JOINTS[3:], dependent=ARM_JOINTS[:3])
"""Paper 4.3: joint 4 folds the arm, joints 1-3 compensate, the wrist is fixed."""
