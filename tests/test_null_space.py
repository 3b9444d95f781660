"""Reaction null-space tools (eqs. 4, 5, 7, 8) and their guarded inverses (issue 3)."""

from __future__ import annotations

import numpy as np
import pytest

from rn_gym.baselines import CONTROLLERS, ControlInput
from rn_gym.model import SpaceRobotModel
from rn_gym.reaction_null_space import (
    SIGMA_GUARD,
    JointSplit,
    extended_jacobian_rates,
    guarded_pinv,
    inspection_rates,
    null_space_direction,
    partitioned_compensation,
    reaction_null_space_projector,
)
from rn_gym.scenarios import paper_scenarios

REACTION_RATIO_MAX = 1e-9  # issue 3: ||M~wm qdot|| / ||qdot|| away from singularities
REGULAR_SIGMA = 1.0  # "away from singularities": every inverted matrix has sigma_min >= this
N_SAMPLES = 60


def reaction_ratio(m_wm: np.ndarray, qdot: np.ndarray) -> float:
    return float(np.linalg.norm(m_wm @ qdot) / np.linalg.norm(qdot))


def random_split(rng: np.random.Generator, dof: int, n_independent: int | None = None) -> JointSplit:
    """A random valid split: >= 3 dependent joints, >= 1 independent, the rest fixed."""
    joints = rng.permutation(dof)
    n_dependent = int(rng.integers(3, dof)) if n_independent is None else dof - n_independent
    dependent = joints[:n_dependent]
    rest = joints[n_dependent:]
    independent = rest if n_independent is not None else rest[: int(rng.integers(1, len(rest) + 1))]
    return JointSplit(tuple(int(j) for j in independent), tuple(int(j) for j in dependent))


def random_configurations(rng: np.random.Generator, n: int, dof: int = 7) -> list[np.ndarray]:
    return [rng.uniform(-np.pi, np.pi, dof) for _ in range(n)]


def sigma_min(a: np.ndarray) -> float:
    return float(np.linalg.svd(a, compute_uv=False)[-1])


def test_projector_eq4_is_reactionless(model: SpaceRobotModel, rng: np.random.Generator) -> None:
    for q in random_configurations(rng, N_SAMPLES):
        _, m_wm = model.interference_inertia(q)
        projector, inverse = reaction_null_space_projector(m_wm)
        assert inverse.fallback is None
        qdot = projector @ rng.normal(size=model.dof)
        assert reaction_ratio(m_wm, qdot) < REACTION_RATIO_MAX
        np.testing.assert_allclose(projector @ projector, projector, atol=1e-12)


def test_partitioned_compensation_eq5_any_split(model: SpaceRobotModel, rng: np.random.Generator) -> None:
    checked = 0
    for q in random_configurations(rng, N_SAMPLES):
        split = random_split(rng, model.dof)
        _, m_wm = model.interference_inertia(q)
        if sigma_min(m_wm[:, list(split.dependent)]) < REGULAR_SIGMA:
            continue
        qdot_independent = rng.normal(size=len(split.independent))
        qdot, inverse = partitioned_compensation(m_wm, split, qdot_independent)
        assert inverse.fallback is None
        np.testing.assert_array_equal(qdot[list(split.independent)], qdot_independent)
        fixed = sorted(set(range(model.dof)) - set(split.independent) - set(split.dependent))
        np.testing.assert_array_equal(qdot[fixed], 0.0)
        assert reaction_ratio(m_wm, qdot) < REACTION_RATIO_MAX
        checked += 1
    assert checked >= N_SAMPLES // 2


def test_extended_jacobian_eq7_tracks_and_is_reactionless(model: SpaceRobotModel, rng: np.random.Generator) -> None:
    for q in random_configurations(rng, N_SAMPLES):
        _, m_wm = model.interference_inertia(q)
        _, jw = model.tool_jacobian(q)
        if sigma_min(np.vstack([jw, m_wm])) < REGULAR_SIGMA * 0.1:  # Jacobian rows are O(1)
            continue
        w_ref_base = rng.normal(size=3)
        qdot, inverse = extended_jacobian_rates(jw, m_wm, w_ref_base)
        assert inverse.fallback is None
        np.testing.assert_allclose(jw @ qdot, w_ref_base, atol=1e-9)
        assert reaction_ratio(m_wm, qdot) < REACTION_RATIO_MAX


def test_inspection_law_eq8_any_three_independent(model: SpaceRobotModel, rng: np.random.Generator) -> None:
    checked = 0
    for q in random_configurations(rng, N_SAMPLES):
        split = random_split(rng, model.dof, n_independent=3)
        _, m_wm = model.interference_inertia(q)
        _, jw = model.tool_jacobian(q)
        w_ref_base = rng.normal(size=3)
        qdot, inverses = inspection_rates(jw, m_wm, split, w_ref_base)
        if min(inv.sigma_min for inv in inverses) < 0.1 * REGULAR_SIGMA:
            continue
        assert all(inv.fallback is None for inv in inverses)
        np.testing.assert_allclose(jw @ qdot, w_ref_base, atol=1e-9)
        assert reaction_ratio(m_wm, qdot) < REACTION_RATIO_MAX
        checked += 1
    assert checked >= N_SAMPLES // 3


def test_split_validation() -> None:
    with pytest.raises(ValueError, match="at least 3"):
        JointSplit((0, 1), (2, 3))
    with pytest.raises(ValueError, match="both"):
        JointSplit((0, 1), (1, 2, 3))


def test_guarded_pinv_falls_back_to_damped_least_squares() -> None:
    singular = np.array([[1.0, 0.0, 0.0, 0.0], [0.0, 2.0, 0.0, 0.0], [0.0, 0.0, 1e-7, 0.0]])
    inverse = guarded_pinv(singular, "test matrix")
    assert inverse.fallback is not None and "test matrix" in inverse.fallback
    assert np.all(np.isfinite(inverse.matrix))
    assert np.max(np.abs(inverse.matrix)) < 1.0 / SIGMA_GUARD  # bounded, unlike 1e7
    assert guarded_pinv(singular[:2], "regular").fallback is None


def test_null_space_direction_stops_on_rank_drop() -> None:
    rank_two = np.array([[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [1.0, 1.0, 0.0, 0.0]])
    direction, sigma = null_space_direction(rank_two)
    assert direction is None and sigma < SIGMA_GUARD
    regular = np.hstack([np.eye(3), np.ones((3, 1))])
    direction, _ = null_space_direction(regular)
    np.testing.assert_allclose(regular @ direction, 0.0, atol=1e-12)


def _assert_reported_and_bounded(model: SpaceRobotModel, controller_name: str, inp: ControlInput,
                                 **options: object) -> None:
    controller = CONTROLLERS[controller_name](model, **options)
    controller.reset(inp)
    qdot = controller.command(inp)
    assert controller.last_fallback, f"{controller_name}: no fallback reported near the singularity"
    assert np.all(np.isfinite(qdot))
    assert np.all(np.abs(qdot) <= np.array(model.params.joint_velocity_limit) + 1e-12)


def _inspection_input(q: np.ndarray) -> ControlInput:
    return ControlInput(0.0, q, np.zeros(7), orientation_error_base=np.zeros(3),
                        angular_velocity_ref_base=np.array([0.0, 0.5, -0.3]))


def test_wrist_singularity_reported(model: SpaceRobotModel) -> None:
    """Joint 6 at 90 deg aligns the axes of joints 5 and 7: the wrist Jacobian is singular."""
    q = paper_scenarios().inspect.q_start.copy()
    q[5] = np.pi / 2
    _, jw_star = model.generalized_jacobian(q)
    assert sigma_min(jw_star[:, 4:]) < SIGMA_GUARD
    _assert_reported_and_bounded(model, "conventional", _inspection_input(q))


def test_compensation_singularity_reported(model: SpaceRobotModel) -> None:
    """Compensating with the wrist alone: joint 7 turns a symmetric link about its own axis, so
    M~wmD has a tiny singular value (about link 7's Iz, 0.03 N m s) and eq. (5) must not blow up."""
    q = paper_scenarios().inspect.q_start
    split = JointSplit(independent=(0, 1, 3), dependent=(4, 5, 6))
    _, m_wm = model.interference_inertia(q)
    assert sigma_min(m_wm[:, list(split.dependent)]) < SIGMA_GUARD
    _assert_reported_and_bounded(model, "rns_inspection", _inspection_input(q), split=split)
    qdot, inverse = partitioned_compensation(m_wm, split, np.ones(3))
    assert inverse.fallback and np.all(np.isfinite(qdot))
