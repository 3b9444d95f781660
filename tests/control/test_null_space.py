"""Reaction null-space tools (eqs. 4, 5, 7, 8), their guarded inverses, and the
reactionless controllers' commands at random and at near-singular configurations."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace

import numpy as np
import pytest

from rn_gym.baselines import CONTROLLERS, ControlInput, Controller, RNSDeploy, RNSInspection
from rn_gym.control.held_kernel import held_joint_rates
from rn_gym.control.reaction_null_space import (
    FOLD_SPLIT,
    INERTIA_GUARD,
    INSPECTION_SPLIT,
    JACOBIAN_GUARD,
    Guard,
    JointSplit,
    extended_jacobian_rates,
    guarded_pinv,
    inspection_rates,
    null_space_direction,
    partitioned_compensation,
    reaction_null_space_projector,
)
from rn_gym.control.scenarios import paper_scenarios
from rn_gym.physics.model import SpaceRobotModel
from rn_gym.physics.params import ARM_JOINTS as DEPLOY_JOINTS
from tests.readme_blocks import check_block

REACTION_RATIO_MAX = 1e-9  # the project's bound: ||M~wm qdot|| / ||qdot|| (N m s) away from singularities
REGULAR_MARGIN = 2.0  # "away from singularities": every inverted matrix has sigma_min >= this x its guard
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


def regular(sigma: float, guard: Guard) -> bool:
    return sigma >= REGULAR_MARGIN * guard.threshold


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
        if not regular(sigma_min(m_wm[:, list(split.dependent)]), INERTIA_GUARD):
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
    """Also: dividing M~wm's rows by the guard scale leaves eq. (7)'s exact solution unchanged."""
    checked = 0
    for q in random_configurations(rng, N_SAMPLES):
        _, m_wm = model.interference_inertia(q)
        _, jw = model.tool_jacobian(q)
        w_ref_base = rng.normal(size=3)
        qdot, inverse = extended_jacobian_rates(jw, m_wm, w_ref_base)
        if not regular(inverse.sigma_min, JACOBIAN_GUARD):
            continue
        assert inverse.fallback is None
        np.testing.assert_allclose(jw @ qdot, w_ref_base, atol=1e-9)
        assert reaction_ratio(m_wm, qdot) < REACTION_RATIO_MAX
        unscaled = np.linalg.pinv(np.vstack([jw, m_wm])) @ np.concatenate([w_ref_base, np.zeros(3)])
        np.testing.assert_allclose(qdot, unscaled, atol=1e-9)
        checked += 1
    assert checked >= N_SAMPLES // 2


def test_inspection_law_eq8_any_three_independent(model: SpaceRobotModel, rng: np.random.Generator) -> None:
    checked = 0
    for q in random_configurations(rng, N_SAMPLES):
        split = random_split(rng, model.dof, n_independent=3)
        _, m_wm = model.interference_inertia(q)
        _, jw = model.tool_jacobian(q)
        w_ref_base = rng.normal(size=3)
        qdot, (inverse_d, inverse_i) = inspection_rates(jw, m_wm, split, w_ref_base)
        if not (regular(inverse_d.sigma_min, INERTIA_GUARD) and regular(inverse_i.sigma_min, JACOBIAN_GUARD)):
            continue
        assert inverse_d.fallback is None and inverse_i.fallback is None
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
    inverse = guarded_pinv(singular, "test matrix", JACOBIAN_GUARD)
    assert inverse.fallback is not None and "test matrix" in inverse.fallback
    assert np.all(np.isfinite(inverse.matrix))
    assert np.max(np.abs(inverse.matrix)) <= 1.0 / (2 * JACOBIAN_GUARD.threshold)  # bounded, unlike 1e7
    assert guarded_pinv(singular[:2], "regular", JACOBIAN_GUARD).fallback is None


def test_guards_judge_each_matrix_in_its_units() -> None:
    """0.3 is a regular singular value for a Jacobian (rad/s per rad/s), a near-singular one
    for an interference inertia (N m s)."""
    a = np.diag([1.0, 1.0, 0.3])
    assert guarded_pinv(a, "Jacobian", JACOBIAN_GUARD).fallback is None
    fallback = guarded_pinv(a, "inertia", INERTIA_GUARD).fallback
    assert fallback is not None and "N m s" in fallback


def test_null_space_direction_stops_on_rank_drop() -> None:
    rank_two = np.array([[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [1.0, 1.0, 0.0, 0.0]])
    direction, sigma = null_space_direction(rank_two)
    assert direction is None and sigma < INERTIA_GUARD.threshold
    regular_matrix = np.hstack([np.eye(3), np.ones((3, 1))])
    direction, _ = null_space_direction(regular_matrix)
    np.testing.assert_allclose(regular_matrix @ direction, 0.0, atol=1e-12)


# ---------------------------------------------------------------------- the controllers' commands
T_COMMAND = 5.0  # s: past rns_deploy's speed ramp, inside three_phase's fold
N_CONFIGURATIONS = 120


def velocity_limit(model: SpaceRobotModel) -> np.ndarray:
    return np.array(model.params.joint_velocity_limit, dtype=float)


def within_limit(model: SpaceRobotModel, qdot: np.ndarray) -> bool:
    return bool(np.all(np.abs(qdot) <= velocity_limit(model) * (1.0 + 1e-12)))


def inspection_input(q: np.ndarray, w_ref_base: np.ndarray, error_base: np.ndarray) -> ControlInput:
    return ControlInput(0.0, q, np.zeros(7), orientation_error_base=error_base, angular_velocity_ref_base=w_ref_base)


def deploy_at_speed_limit(model: SpaceRobotModel) -> RNSDeploy:
    return RNSDeploy(model, joint_speed=min(velocity_limit(model)[list(DEPLOY_JOINTS)]))


def jacobian_and_inertia(model: SpaceRobotModel, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(Jw, M~wm) at ``q``, in the order the laws take them."""
    return model.tool_jacobian(q)[1], model.interference_inertia(q)[1]


def inspection_margin(model: SpaceRobotModel, q: np.ndarray, split: JointSplit) -> float:
    """Smallest sigma_min / guard of eq. (8)'s two inverses."""
    inverse_d, inverse_i = inspection_rates(*jacobian_and_inertia(model, q), split, np.zeros(3))[1]
    return min(inverse_d.sigma_min / INERTIA_GUARD.threshold, inverse_i.sigma_min / JACOBIAN_GUARD.threshold)


def eq7_sigma(model: SpaceRobotModel, q: np.ndarray) -> float:
    """sigma_min of eq. (7)'s stacked matrix (rows of M~wm scaled as the law scales them)."""
    return extended_jacobian_rates(*jacobian_and_inertia(model, q), np.zeros(3))[1].sigma_min


def block_sigma(joints: tuple[int, ...]) -> Callable[[SpaceRobotModel, np.ndarray], float]:
    """sigma_min of M~wm restricted to ``joints``."""
    return lambda model, q: sigma_min(model.interference_inertia(q)[1][:, list(joints)])


# name -> (build the controller for one configuration, its guard margin at q, its ControlInput)
RandomCase = tuple[
    Callable[[SpaceRobotModel, np.random.Generator], Controller],
    Callable[[SpaceRobotModel, np.ndarray, Controller], float],
    Callable[[np.ndarray, np.random.Generator], ControlInput],
]


def random_inspection_input(q: np.ndarray, rng: np.random.Generator) -> ControlInput:
    """Reference rates from 0.1 to 10 rad/s, so the speed-limit scaling is often active."""
    return inspection_input(q, rng.normal(size=3) * 10 ** rng.uniform(-1.0, 1.0), 0.01 * rng.normal(size=3))


RANDOM_CASES: dict[str, RandomCase] = {
    "rns_inspection": (
        lambda model, rng: RNSInspection(model, split=random_split(rng, model.dof, n_independent=3)),
        lambda model, q, c: inspection_margin(model, q, c.split),
        random_inspection_input,
    ),
    "extended_jacobian": (
        lambda model, rng: CONTROLLERS["extended_jacobian"](model),
        lambda model, q, c: eq7_sigma(model, q) / JACOBIAN_GUARD.threshold,
        random_inspection_input,
    ),
    "rns_deploy": (
        lambda model, rng: deploy_at_speed_limit(model),
        lambda model, q, c: block_sigma(DEPLOY_JOINTS)(model, q) / INERTIA_GUARD.threshold,
        lambda q, rng: ControlInput(0.0, q, np.zeros(7)),
    ),
}


@pytest.mark.parametrize("name", list(RANDOM_CASES))
def test_commands_reactionless_within_limits_at_random_configurations(
    model: SpaceRobotModel, rng: np.random.Generator, name: str
) -> None:
    """||M~wm qdot|| / ||qdot|| < 1e-9 on the controllers' commands, speed limits kept,
    at random configurations (and, for rns_inspection, random 3-independent splits; about 60% of
    those leave wrist joints among the compensating ones, which are near-singular and skipped)."""
    make, margin, make_input = RANDOM_CASES[name]
    ratios, at_limit = [], 0
    for q in random_configurations(rng, N_CONFIGURATIONS):
        controller = make(model, rng)
        if margin(model, q, controller) < REGULAR_MARGIN:
            continue
        inp = make_input(q, rng)
        controller.reset(inp)
        qdot = controller.command(replace(inp, t=T_COMMAND))
        assert controller.last_fallback is None
        assert np.all(np.isfinite(qdot)) and within_limit(model, qdot)
        if not np.any(qdot):  # rns_deploy: already at a maximum of the tool distance
            continue
        ratios.append(reaction_ratio(model.interference_inertia(q)[1], qdot))
        at_limit += bool(np.isclose(np.max(np.abs(qdot) / velocity_limit(model)), 1.0))
    assert len(ratios) >= N_CONFIGURATIONS // 4, f"only {len(ratios)} regular configurations with a command"
    assert at_limit >= len(ratios) // 4, f"the speed limit was reached only {at_limit} times"
    assert max(ratios) < REACTION_RATIO_MAX


def compass_search(
    f: Callable[[np.ndarray], float], q0: np.ndarray, target: float, step: float = 0.2, min_step: float = 1e-4
) -> tuple[np.ndarray, float]:
    """Gradient-free (compass) search from ``q0`` lowering ``f`` below ``target``: take the first
    joint step of +-``step`` that lowers it, halve the step when none does."""
    q, fq = np.array(q0, dtype=float), f(q0)
    while fq >= target and step > min_step:
        trials = (q + s * e for e in np.eye(len(q)) for s in (step, -step))
        better = next(((t, ft) for t in trials if (ft := f(t)) < fq), None)
        if better is None:
            step /= 2
        else:
            q, fq = better
    return q, fq


def wrist_jacobian_sigma(model: SpaceRobotModel, q: np.ndarray) -> float:
    return sigma_min(model.generalized_jacobian(q)[1][:, list(INSPECTION_SPLIT.independent)])


def eq8_jacobian_sigma(model: SpaceRobotModel, q: np.ndarray) -> float:
    return inspection_rates(*jacobian_and_inertia(model, q), INSPECTION_SPLIT, np.zeros(3))[1][1].sigma_min


def wrist_at_90(q: np.ndarray) -> np.ndarray:
    """Joint 6 at 90 deg aligns the axes of joints 5 and 7: the wrist Jacobian is singular."""
    return np.concatenate([q[:5], [np.pi / 2], q[6:]])


WRIST_COMPENSATES = JointSplit(independent=(0, 1, 3), dependent=(4, 5, 6))
"""Joint 7 turns a symmetric link about its own axis: M~wmD has a tiny singular value (about
link 7's Iz, 0.03 N m s) by construction."""

_PAPER = paper_scenarios()
# (controller, options, matrix it inverts as sigma_min(model, q), its guard, search start)
NEAR_SINGULAR = {
    "conventional at q6 = 90 deg": (
        "conventional",
        {},
        wrist_jacobian_sigma,
        JACOBIAN_GUARD,
        wrist_at_90(_PAPER.inspect.q_start),
    ),
    "extended_jacobian, [Jw; M~wm] rank drop": (
        "extended_jacobian",
        {},
        eq7_sigma,
        JACOBIAN_GUARD,
        _PAPER.inspect.q_start,
    ),
    "rns_inspection, eq. (8) Jacobian": (
        "rns_inspection",
        {},
        eq8_jacobian_sigma,
        JACOBIAN_GUARD,
        _PAPER.inspect.q_start,
    ),
    "rns_inspection, wrist compensating": (
        "rns_inspection",
        {"split": WRIST_COMPENSATES},
        block_sigma(WRIST_COMPENSATES.dependent),
        INERTIA_GUARD,
        _PAPER.inspect.q_start,
    ),
    "rns_deploy, M~wmD of joints 1-4": (
        "rns_deploy",
        {},
        block_sigma(DEPLOY_JOINTS),
        INERTIA_GUARD,
        _PAPER.deploy.q_stowed,
    ),
    "three_phase, fold M~wmD of joints 1-3": (
        "three_phase",
        {},
        block_sigma(FOLD_SPLIT.dependent),
        INERTIA_GUARD,
        _PAPER.ptp.q_start,
    ),
}


def near_singular_input(name: str, q: np.ndarray) -> ControlInput:
    if name in ("conventional", "extended_jacobian", "rns_inspection"):
        return inspection_input(q, np.array([0.0, 5.0, -3.0]), np.zeros(3))  # rad/s: scaled to the limit
    return ControlInput(0.0, q, np.zeros(7), q_goal=_PAPER.ptp.q_goal)


@pytest.mark.parametrize("case", list(NEAR_SINGULAR))
def test_fallback_reported_and_bounded_near_singularities(model: SpaceRobotModel, case: str) -> None:
    """Near a singularity (found by search, half the guard or closer) every controller
    reports its fallback (damped least squares, or rns_deploy's stop) and commands finite rates
    within the speed limits."""
    name, options, sigma, guard, q_start = NEAR_SINGULAR[case]
    q, sigma_found = compass_search(lambda q: sigma(model, q), q_start, guard.threshold / 2)
    assert sigma_found < guard.threshold / 2, f"{case}: search stopped at sigma_min {sigma_found:.3g}"
    controller = CONTROLLERS[name](model, **options)
    inp = near_singular_input(name, q)
    controller.reset(inp)
    qdot = controller.command(replace(inp, t=T_COMMAND))
    assert controller.last_fallback, f"{case}: no fallback reported at sigma_min {sigma_found:.3g}"
    assert np.all(np.isfinite(qdot)) and within_limit(model, qdot)


def test_readme_states_the_guards() -> None:
    check_block(
        "guards",
        "\n".join(
            [
                f"- angular Jacobians, eq. (8)'s effective Jacobian and eq. (7)'s stack: smallest singular value "
                f"{JACOBIAN_GUARD.threshold:g} {JACOBIAN_GUARD.unit};",
                f"- `M~wm` and its column blocks `M~wmD`: {INERTIA_GUARD.threshold:g} {INERTIA_GUARD.unit}.",
            ]
        ),
        page="docs/site/paper.md",
    )


@pytest.mark.parametrize("sigma_min", [30.0, 0.6, 0.4, 1e-3], ids=["regular", "above", "below", "singular"])
@pytest.mark.parametrize("actuated", [tuple(range(7)), (0, 2, 3, 5)], ids=["all joints", "joints 1, 3, 4, 6"])
def test_the_held_kernel_is_the_guarded_projection_handing_over_the_momentum(
    sigma_min: float, actuated: tuple[int, ...]
) -> None:
    """The held mode's compiled substep (one 3x3 solve) is ``P rates + M~wmA^+ h`` with the SVD
    inverse of eq. (4), ``h = M~w w_base + M~wm qdot``, on either side of the guard: exact above
    it, the same damped least squares below; the joints not actuated are left at zero."""
    rng = np.random.default_rng(0)
    u, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    v, _ = np.linalg.qr(rng.normal(size=(len(actuated), 3)))
    m_wm = rng.normal(scale=50.0, size=(3, 7))
    m_wm[:, list(actuated)] = u @ np.diag([400.0, 40.0, sigma_min]) @ v.T
    angular = np.hstack([np.diag([900.0, 1100.0, 700.0]), m_wm])  # [M~w M~wm]
    w_base, qdot, rates = rng.uniform(-1e-3, 1e-3, 3), rng.uniform(-0.1, 0.1, 7), rng.uniform(-1, 1, len(actuated))
    columns = np.array([3 + joint for joint in actuated])
    laid = np.zeros(10)
    laid[columns] = rates
    out = np.zeros(7)
    held_joint_rates(angular, (*w_base, *qdot), laid, columns, rates, INERTIA_GUARD.threshold**2, out)
    projector, inverse = reaction_null_space_projector(m_wm[:, list(actuated)])
    assert (inverse.fallback is None) == (sigma_min >= INERTIA_GUARD.threshold)
    expected = projector @ rates + inverse.matrix @ (angular @ np.concatenate([w_base, qdot]))
    np.testing.assert_allclose(out[list(actuated)], expected, rtol=0, atol=1e-9 * max(1.0, np.abs(expected).max()))
    assert not np.delete(out, list(actuated)).any()
