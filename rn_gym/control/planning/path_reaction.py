"""The base rotation a joint path leaves, on the analytic model, and its gradient.

Under zero momentum the base rate is linear in the joint rates, ``w_base = G(q) qdot`` with
``G = -M~w^-1 M~wm`` (eq. 3, base frame). The rotation a path leaves therefore depends on the
path's shape in joint space, not on its timing. Along a piecewise-linear path through knots
``q_0 .. q_N`` each segment turns the base by ``Exp(phi_k)``, ``phi_k = G(q_mid) (q_{k+1} - q_k)``
(midpoint rule), and the base attitude after ``k`` segments is the product
``R_k = Exp(phi_0) ... Exp(phi_{k-1})`` (body-frame increments: the exact composition of
rotations, not a sum of angles). Its deviation is the rotation angle of ``R_k``.

Gradients: ``G`` and its derivative come from pinocchio's centroidal map and its analytic
derivative (the zero-momentum condition ``A_g(q) v = 0`` differentiated implicitly); an angle's
gradient through the product uses ``d angle(R Exp(e)) = u . e`` (``u`` the axis of ``R``) and the
right Jacobian of SO(3).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from rn_gym.physics.model import SpaceRobotModel

_NB = 6  # free-flyer velocity size (pinocchio: linear first, then angular)
_ANG = slice(3, 6)


def skew_batch(v: np.ndarray) -> np.ndarray:
    """[v x] for each row of ``v`` (n, 3) -> (n, 3, 3)."""
    out = np.zeros((*v.shape[:-1], 3, 3))
    out[..., 0, 1], out[..., 0, 2], out[..., 1, 2] = -v[..., 2], v[..., 1], -v[..., 0]
    out[..., 1, 0], out[..., 2, 0], out[..., 2, 1] = v[..., 2], -v[..., 1], v[..., 0]
    return out


def _series(angle: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """sin(t)/t, (1 - cos t)/t^2 and (t - sin t)/t^3, by their series below 1e-4 rad."""
    small = angle < 1e-4
    t = np.where(small, 1.0, angle)
    t2 = angle**2
    a = np.where(small, 1.0 - t2 / 6.0, np.sin(t) / t)
    b = np.where(small, 0.5 - t2 / 24.0, (1.0 - np.cos(t)) / t**2)
    c = np.where(small, 1.0 / 6.0 - t2 / 120.0, (t - np.sin(t)) / t**3)
    return a, b, c


def so3_exp(phi: np.ndarray) -> np.ndarray:
    """Rotation matrices ``Exp(phi)`` of rotation vectors ``phi`` (n, 3) (Rodrigues)."""
    a, b, _ = _series(np.linalg.norm(phi, axis=-1))
    k = skew_batch(phi)
    return np.eye(3) + a[:, None, None] * k + b[:, None, None] * k @ k


def right_jacobian(phi: np.ndarray) -> np.ndarray:
    """SO(3)'s right Jacobian ``Jr(phi)``: ``Exp(phi + d) = Exp(phi) Exp(Jr(phi) d)`` to first order."""
    _, b, c = _series(np.linalg.norm(phi, axis=-1))
    k = skew_batch(phi)
    return np.eye(3) - b[:, None, None] * k + c[:, None, None] * k @ k


def rotation_angle_axis(rotations: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Angles (rad, in [0, pi]) and unit axes of rotations (n, 3, 3); the axis is 0 at angle 0."""
    vee = 0.5 * np.stack(
        [
            rotations[:, 2, 1] - rotations[:, 1, 2],
            rotations[:, 0, 2] - rotations[:, 2, 0],
            rotations[:, 1, 0] - rotations[:, 0, 1],
        ],
        axis=-1,
    )
    sine = np.linalg.norm(vee, axis=-1)
    cosine = 0.5 * (np.trace(rotations, axis1=1, axis2=2) - 1.0)
    axis = np.divide(vee, sine[:, None], out=np.zeros_like(vee), where=sine[:, None] > 1e-300)
    return np.arctan2(sine, cosine), axis


class BaseRateMap:
    """``G(q) = -M~w^-1 M~wm`` (3x7, eq. 3) and its derivative, from pinocchio's centroidal map
    ``A_g``: zero momentum ``A_g v = 0`` gives the base twist per joint rate ``-A_gb^-1 A_gm``, and
    its derivative at fixed joint rates ``-A_gb^-1 d(A_g v)/dq`` (pinocchio's analytic centroidal
    derivatives).

    Batched over configurations and unchecked: the planner calls it on hundreds of
    configurations per evaluation, on values it made itself.
    """

    def __init__(self, model: SpaceRobotModel) -> None:
        self._model = model.model
        self._data = self._model.createData()
        self._q_full = pin.neutral(self._model)
        self._zero_acceleration = np.zeros(self._model.nv)

    def _centroidal_maps(self, qs: np.ndarray) -> np.ndarray:
        maps = np.empty((len(qs), 6, self._model.nv))
        for k, q in enumerate(qs):
            self._q_full[7:] = q
            maps[k] = pin.computeCentroidalMap(self._model, self._data, self._q_full)
        return maps

    def rate_maps(self, qs: np.ndarray) -> np.ndarray:
        """G (n, 3, 7) at configurations ``qs`` (n, 7): base angular velocity (base frame) per
        joint rate under zero momentum."""
        maps = self._centroidal_maps(qs)
        return -np.linalg.solve(maps[:, :, :_NB], maps[:, :, _NB:])[:, _ANG]

    def rates_and_derivatives(self, qs: np.ndarray, qdots: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(G, G qdot, d(G qdot)/dq at fixed qdot) at each row of ``qs`` and ``qdots`` (n, 7):
        the maps (n, 3, 7), the base rates (n, 3) and their gradients (n, 3, 7)."""
        maps = self._centroidal_maps(qs)
        base_blocks = maps[:, :, :_NB]
        base_per_joint = -np.linalg.solve(base_blocks, maps[:, :, _NB:])
        v_base = np.einsum("kij,kj->ki", base_per_joint, qdots)
        dh_dq = np.empty((len(qs), 6, len(qs[0])))
        for k, (q, v, qdot) in enumerate(zip(qs, v_base, qdots, strict=True)):
            self._q_full[7:] = q
            velocity = np.concatenate([v, qdot])
            dh_dq[k] = pin.computeCentroidalDynamicsDerivatives(
                self._model, self._data, self._q_full, velocity, self._zero_acceleration
            )[0][:, _NB:]
        derivative = -np.linalg.solve(base_blocks, dh_dq)
        return base_per_joint[:, _ANG], v_base[:, _ANG], derivative[:, _ANG]


@dataclass(frozen=True)
class PathRotation:
    """The base's attitude along a piecewise-linear joint path of ``N`` segments.

    ``increments_base`` (N, 3): each segment's rotation vector ``phi_k`` (rad, base frame);
    ``rotations`` (N+1, 3, 3): the attitude at each knot in the initial base frame (the first is
    the identity); ``angles_rad`` (N+1,): their deviation angles; ``axes`` (N+1, 3): their axes.
    """

    increments_base: np.ndarray
    rotations: np.ndarray
    angles_rad: np.ndarray
    axes: np.ndarray

    @property
    def peak_deg(self) -> float:
        """The largest deviation at a knot (deg)."""
        return float(np.degrees(self.angles_rad.max()))


def compose(increments_base: np.ndarray) -> PathRotation:
    """The attitudes ``R_k = Exp(phi_0) ... Exp(phi_{k-1})`` of body-frame increments (N, 3)."""
    steps = so3_exp(increments_base)
    rotations = np.empty((len(steps) + 1, 3, 3))
    rotations[0] = np.eye(3)
    for k, step in enumerate(steps):
        rotations[k + 1] = rotations[k] @ step
    angles, axes = rotation_angle_axis(rotations)
    return PathRotation(increments_base, rotations, angles, axes)


def path_rotation(rate_map: BaseRateMap, knots: np.ndarray) -> PathRotation:
    """The base attitude along the piecewise-linear path through ``knots`` (N+1, 7)."""
    deltas = np.diff(knots, axis=0)
    maps = rate_map.rate_maps(0.5 * (knots[:-1] + knots[1:]))
    return compose(np.einsum("kij,kj->ki", maps, deltas))


def increment_gradients(rate_map: BaseRateMap, knots: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Each segment's increment ``phi_k`` (N, 3) and its Jacobians with respect to the knot it
    starts at and the one it ends at (N, 3, 7 each)."""
    deltas = np.diff(knots, axis=0)
    maps, increments, d_mid = rate_map.rates_and_derivatives(0.5 * (knots[:-1] + knots[1:]), deltas)
    return increments, 0.5 * d_mid - maps, 0.5 * d_mid + maps


def angle_gradient_per_increment(rotation: PathRotation, angle_weights: np.ndarray) -> np.ndarray:
    """Gradient (N, 3) of ``sum_m w_m angle_m`` (``angle_weights`` (N+1,)) with respect to each
    increment: ``Jr(phi_k)^T R_{k+1}^T sum_{m > k} w_m u_m``."""
    weighted_axes = angle_weights[:, None] * rotation.axes
    later = np.cumsum(weighted_axes[::-1], axis=0)[::-1]  # later[m] = sum over knots >= m
    in_body = np.einsum("kji,kj->ki", rotation.rotations[1:], later[1:])
    return np.einsum("kji,kj->ki", right_jacobian(rotation.increments_base), in_body)
