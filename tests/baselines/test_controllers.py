"""The paper's controllers on the simulator at 1 kHz: the project's acceptance bounds.

Every episode of ``rn-gym reproduce`` runs once per module (about 8 s on one core).
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
import pytest

from rn_gym.baselines import CONTROLLERS, ControlInput, ThreePhasePTP
from rn_gym.control.reaction_null_space import JointSplit
from rn_gym.control.scenarios import paper_scenarios
from rn_gym.evaluation.paper.reproduce import PHYSICS_HZ, metrics_table, ratio_lines, run_all
from rn_gym.evaluation.paper.scenario_runner import Recording
from rn_gym.evaluation.paper_bounds import BOUNDS, Bound, Metrics
from rn_gym.physics.model import SpaceRobotModel
from rn_gym.physics.simulator import FreeFloatingSimulator
from tests.readme_blocks import check_block


@pytest.fixture(scope="module")
def results(model: SpaceRobotModel) -> Iterator[tuple[Metrics, dict[tuple[str, str], Recording]]]:
    with FreeFloatingSimulator(physics_hz=PHYSICS_HZ) as sim:
        yield run_all(sim, model)


@pytest.fixture(scope="module")
def metrics(results: tuple[Metrics, dict]) -> Metrics:
    return results[0]


def test_registry_names() -> None:
    assert set(CONTROLLERS) == {
        "conventional",
        "extended_jacobian",
        "rns_inspection",
        "rns_deploy",
        "joint_interpolation",
        "three_phase",
        "optimized_ptp",
    }
    assert all(cls.name == name for name, cls in CONTROLLERS.items())


@pytest.mark.parametrize(
    ("name", "options", "match"),
    [
        ("rns_deploy", {"joint_speed": 0.0}, "joint_speed"),
        ("rns_deploy", {"joint_speed": np.nan}, "joint_speed"),
        ("rns_deploy", {"joint_speed": 2.0}, "joint_speed"),  # above the joints' 1 rad/s limit
        ("rns_deploy", {"ramp_s": 0.0}, "ramp_s"),
        ("rns_deploy", {"ramp_s": np.inf}, "ramp_s"),
        ("rns_deploy", {"r_slow": -0.3}, "r_slow"),
        ("rns_deploy", {"r_slow": np.nan}, "r_slow"),
        ("joint_interpolation", {"duration": 0.0}, "duration"),
        ("joint_interpolation", {"duration": np.nan}, "duration"),
        ("three_phase", {"duration": -30.0}, "duration"),
        ("three_phase", {"q4_fold": np.inf}, "q4_fold"),
        ("three_phase", {"phase_durations": (10.0, 0.0, 20.0)}, "transfer duration"),
        ("three_phase", {"phase_durations": (np.inf, 10.0, 10.0)}, "fold duration"),
        ("three_phase", {"phase_durations": (15.0, 15.0)}, "fold, transfer, unfold"),
        ("three_phase", {"phase_durations": (10.0, 10.0, 5.0)}, "add up"),
        ("rns_inspection", {"split": JointSplit((3,), (0, 1, 2))}, "3 independent"),
    ],
)
def test_constructor_arguments_validated(model: SpaceRobotModel, name: str, options: dict, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        CONTROLLERS[name](model, **options)


# ---------------------------------------------------------------------- inspection (paper 4.1)
def test_inspection_axis_is_not_joint7_axis(model: SpaceRobotModel) -> None:
    ins = paper_scenarios().inspect
    _, tool_rotation_base = model.tool_pose(ins.q_start)
    assert abs(ins.axis_base @ tool_rotation_base[:, 2]) < np.cos(np.radians(10.0))


@pytest.mark.parametrize("bound", BOUNDS, ids=lambda b: f"{b.scenario}-{b.controller}-{b.metric}")
def test_paper_bound_holds(metrics: Metrics, bound: Bound) -> None:
    """Each of the project's bounds (rn_gym.evaluation.paper_bounds), on the reproduced scenarios."""
    assert bound.holds(metrics), f"{bound.metric} = {metrics[bound.scenario][bound.controller][bound.metric]}"


def test_readme_shows_the_reproduced_table(metrics: Metrics) -> None:
    check_block("reproduce", metrics_table(metrics) + "\n\n" + ratio_lines(metrics), page="docs/site/paper.md")


def test_every_bound_can_fail(metrics: Metrics) -> None:
    """A bound's check reads its metric: scaling that metric far off, or shifting it far off (a
    metric near zero, such as a final error of 1e-7 deg, scales to no other verdict), breaks it."""
    import copy

    changes = [lambda v, f=f: v * f for f in (1e3, 1e-3)] + [lambda v, d=d: v + d for d in (1e3, -1e3)]
    for bound in BOUNDS:
        broken = copy.deepcopy(metrics)
        value = broken[bound.scenario][bound.controller][bound.metric]
        for change in changes:
            broken[bound.scenario][bound.controller][bound.metric] = (
                [change(v) for v in value] if isinstance(value, list) else change(value)
            )
            if not bound.holds(broken):
                break
        else:
            pytest.fail(f"{bound.metric} of {bound.controller}: no change of the metric breaks its bound")


# ---------------------------------------------------------------------- deployment (paper 4.2)
def test_deploy_stops_at_maximum_tool_distance_with_wrist_fixed(results: tuple[Metrics, dict]) -> None:
    recording = results[1]["deploy", "rns_deploy"]
    distance = np.linalg.norm(recording.tool_position_base, axis=1)
    assert distance[-1] >= distance.max() - 1e-3
    q = np.array(recording.q)
    assert distance[50] > distance[0] + 0.001  # started away from the base
    np.testing.assert_allclose(q[-1, 4:], q[0, 4:], atol=np.radians(0.5))  # the servo, not the plan, moves it


def test_deploy_keeps_null_space_sign(model: SpaceRobotModel) -> None:
    """n . n_prev > 0 from step to step along the whole deployment, integrated on the model."""
    controller = CONTROLLERS["rns_deploy"](model)
    q, dt = paper_scenarios().deploy.q_stowed.copy(), 0.05
    controller.reset(ControlInput(0.0, q, np.zeros(7)))
    previous = None
    for k in range(1000):
        qdot = controller.command(ControlInput(k * dt, q, np.zeros(7)))
        if controller.stopped:
            break
        if previous is not None and np.any(previous):
            assert qdot @ previous > 0
        previous, q = qdot, q + qdot * dt
    assert controller.stopped == "maximum tool distance reached"


# ---------------------------------------------------------------------- PTP (paper 4.3)
def test_three_phase_plan(model: SpaceRobotModel) -> None:
    """Fold: joint 4 to the fold angle, wrist fixed; unfold ends on the goal exactly; the
    phases are contiguous; fold and unfold are reactionless on the model."""
    ptp = paper_scenarios().ptp
    controller = ThreePhasePTP(model)
    controller.reset(ControlInput(0.0, ptp.q_start, np.zeros(7), q_goal=ptp.q_goal))
    fold, transfer, unfold = controller.phases
    np.testing.assert_allclose(fold.q[-1, 3], controller.q4_fold, atol=1e-12)
    np.testing.assert_allclose(fold.q[:, 4:], np.tile(ptp.q_start[4:], (len(fold.t), 1)))
    np.testing.assert_allclose(unfold.q[-1], ptp.q_goal, atol=1e-12)
    np.testing.assert_allclose(transfer.q[[0, -1]], [fold.q[-1], unfold.q[0]], atol=1e-12)
    assert controller.phase_ends == pytest.approx([10.0, 20.0, 30.0])
    for path in (fold, unfold):
        for q, qdot in zip(path.q[::100], path.qdot[::100], strict=True):
            reaction = model.interference_inertia(q)[1] @ qdot
            assert np.linalg.norm(reaction) <= 1e-9 * max(np.linalg.norm(qdot), 1e-12)


def test_a_plan_made_as_reached_commands_what_the_whole_plan_commands(model: SpaceRobotModel) -> None:
    """``plan_as_reached`` (the residual mode's expert) plans nothing at reset and commands, at
    every time of the episode and past its end, what the plan made whole at reset commands, bit
    for bit; the fold is integrated only as far as it has been read."""
    ptp = paper_scenarios().ptp
    start = ControlInput(0.0, ptp.q_start, np.zeros(7), q_goal=ptp.q_goal)
    whole, as_reached = ThreePhasePTP(model), ThreePhasePTP(model, plan_as_reached=True)
    for controller in (whole, as_reached):
        controller.reset(start)
    fold = as_reached.phases[0]
    assert fold.fold.samples == 1 and as_reached.phase_ends == whole.phase_ends
    rng = np.random.default_rng(0)
    for t in np.arange(0.0, 32.0, 0.05) + 0.025:
        inp = ControlInput(float(t), ptp.q_start + rng.uniform(-0.1, 0.1, 7), np.zeros(7), q_goal=ptp.q_goal)
        np.testing.assert_array_equal(as_reached.command(inp), whole.command(inp))
        assert as_reached.last_fallback == whole.last_fallback
        if t < 5.0:
            assert fold.fold.samples <= round(t / 0.01) + 2
