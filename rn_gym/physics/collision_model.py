"""The robot's own collision geometry on the analytic side: pinocchio's ``GeometryModel`` with coal
(hpp-fcl) distances, built from the same URDF as the simulator, so a planner keeps its clearance
without asking the simulator.

The pairs watched are the simulator's: the base with links 2..7 and every two arm links that are
not adjacent (:func:`watched_pairs`). Distances are signed (negative in penetration), in metres,
between the links' collision boxes; every position is in the base frame (base at the origin,
unrotated), as the rest of the analytic model.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from rn_gym.physics.model import SpaceRobotModel, skew

_NB = 6  # free-flyer velocity size: the joint columns of a Jacobian start here


def watched_pairs(n_parts: int) -> list[tuple[int, int]]:
    """Pairs of parts (0 the base, 1..n_parts-1 the links down the chain) that may touch: every
    two that are not adjacent in the chain."""
    return [(a, b) for a in range(n_parts) for b in range(a + 2, n_parts)]


@dataclass(frozen=True)
class PairDistance:
    """One pair's signed distance (m) and its gradient with respect to the joint angles (m/rad)."""

    pair: tuple[int, int]
    distance: float
    gradient: np.ndarray


class CollisionModel:
    """Signed distances between the robot's parts (coal), and their joint-angle gradients."""

    def __init__(self, model: SpaceRobotModel) -> None:
        self.model = model
        self._pin_model = model.model
        self._data = self._pin_model.createData()
        self.geometry = pin.buildGeomFromUrdf(self._pin_model, str(model.urdf_path), pin.GeometryType.COLLISION)
        n_parts = len(self.geometry.geometryObjects)
        if n_parts != model.dof + 1:
            raise ValueError(f"expected one collision shape per part (base and {model.dof} links), got {n_parts}")
        self.pairs = watched_pairs(n_parts)
        for a, b in self.pairs:
            self.geometry.addCollisionPair(pin.CollisionPair(a, b))
        self._geometry_data = pin.GeometryData(self.geometry)
        self._q_full = pin.neutral(self._pin_model)

    def clearance(self, q: np.ndarray) -> float:
        """Smallest signed distance (m) over the watched pairs at joint angles ``q``."""
        self._q_full[7:] = q
        index = pin.computeDistances(self._pin_model, self._data, self.geometry, self._geometry_data, self._q_full)
        return float(self._geometry_data.distanceResults[index].min_distance)

    def close_pairs(self, q: np.ndarray, within: float) -> list[PairDistance]:
        """Every watched pair closer than ``within`` (m) at ``q``, with its distance gradient
        ``n . (J_b(p_b) - J_a(p_a))``: ``p_a, p_b`` the nearest points, ``n`` the unit normal
        from a to b, ``J`` the points' Jacobians with the base held still."""
        self._q_full[7:] = q
        data, gdata = self._data, self._geometry_data
        index = pin.computeDistances(self._pin_model, data, self.geometry, gdata, self._q_full)
        if gdata.distanceResults[index].min_distance >= within:
            return []
        pin.computeJointJacobians(self._pin_model, data, self._q_full)
        close = []
        for k, (a, b) in enumerate(self.pairs):
            result = gdata.distanceResults[k]
            if result.min_distance < within:
                normal = np.asarray(result.normal)
                gradient = normal @ (
                    self._point_jacobian(b, result.getNearestPoint2())
                    - self._point_jacobian(a, result.getNearestPoint1())
                )
                close.append(PairDistance((a, b), float(result.min_distance), gradient))
        return close

    def _point_jacobian(self, part: int, point: np.ndarray) -> np.ndarray:
        """3x7 Jacobian of a point fixed to ``part`` (base-frame coordinates) per joint rate."""
        joint = self.geometry.geometryObjects[part].parentJoint
        jac = pin.getJointJacobian(self._pin_model, self._data, joint, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        offset = np.asarray(point) - self._data.oMi[joint].translation
        return jac[:3, _NB:] - skew(offset) @ jac[3:, _NB:]
