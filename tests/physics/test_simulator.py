"""Physics of the free-floating simulator, with tolerances derived from the integrator.

pybullet's semi-implicit Euler conserves momentum to O(dt), not exactly: the error tracks
dt * d(A(q) qdot)/dt, so it scales with the physics step and with the joint rate. Each bound
below holds with margin at the rates used and is checked at two physics rates.
"""

from __future__ import annotations

import numpy as np
import pytest

from rn_gym.control.scenarios import paper_scenarios
from rn_gym.physics.model import SpaceRobotModel
from rn_gym.physics.params import DEFAULT_ROBOT
from rn_gym.physics.rotations import axis_angle_matrix
from rn_gym.physics.simulator import FreeFloatingSimulator, _servo_torques
from tests.readme_blocks import check_block

Q0 = paper_scenarios().inspect.q_start
BASE_INERTIA = np.diag(DEFAULT_ROBOT.base.inertia_diag)


def sinusoid_rates(t: float, amplitude: float = 0.1) -> np.ndarray:
    """Non-reactionless joint motion, each joint on its own frequency, free of self-contact
    (contact impulses do not conserve momentum in pybullet's solver)."""
    return amplitude * np.sin(np.pi * t / 10.0 * np.arange(1, 8) + 0.3)


def run_free_motion(model: SpaceRobotModel, physics_hz: float, amplitude: float = 0.1) -> dict[str, float]:
    """10 s of non-reactionless motion: eq. (3) prediction error and momentum drift."""
    with FreeFloatingSimulator(physics_hz=physics_hz) as sim:
        sim.reset(Q0)
        w_err, w_peak, l_peak, l_base_peak, clearance = 0.0, 0.0, 0.0, 0.0, np.inf
        for k in range(int(10 * physics_hz)):
            sim.step(sinusoid_rates(k / physics_hz, amplitude))
            if k % 20 == 0:
                clearance = min(clearance, sim.clearance())
            q, qdot = sim.joint_states()
            w_sim = sim.base_angular_velocity_base()
            w_err = max(w_err, float(np.linalg.norm(model.base_angular_velocity(q, qdot) - w_sim)))
            w_peak = max(w_peak, float(np.linalg.norm(w_sim)))
            l_peak = max(l_peak, float(np.linalg.norm(sim.momentum()[1])))
            l_base_peak = max(l_base_peak, float(np.linalg.norm(BASE_INERTIA @ w_sim)))
        return {
            "w_err": w_err / w_peak,
            "momentum": l_peak / l_base_peak,
            "clearance": clearance,
            "deviation_deg": float(np.linalg.norm(sim.attitude_deviation(np.eye(3)))),
        }


RATES_HZ = (240.0, 1000.0)


@pytest.fixture(scope="module")
def free_motion(model: SpaceRobotModel) -> dict[float, dict[str, float]]:
    return {hz: run_free_motion(model, hz) for hz in RATES_HZ}


@pytest.fixture(scope="module")
def fast_free_motion(model: SpaceRobotModel) -> dict[float, dict[str, float]]:
    """The same motion at joint rates of 0.2 rad/s."""
    return {hz: run_free_motion(model, hz, amplitude=0.2) for hz in RATES_HZ}


@pytest.fixture(scope="module")
def reactionless(model: SpaceRobotModel) -> dict[tuple[float, bool], tuple[float, float]]:
    return {(hz, project): run_reactionless(model, project, hz) for hz in RATES_HZ for project in (True, False)}


@pytest.mark.parametrize("hz", [240.0, 1000.0])
def test_eq3_predicts_the_simulated_base_rate(free_motion: dict, hz: float) -> None:
    assert free_motion[hz]["w_err"] < 0.01
    assert free_motion[hz]["deviation_deg"] > 1.0  # the motion really rotates the base


@pytest.mark.parametrize("hz", [240.0, 1000.0])
def test_total_angular_momentum_stays_near_zero(free_motion: dict, hz: float) -> None:
    """At joint rates up to 0.1 rad/s; the error grows with dt times the rate (at 0.2 rad/s,
    240 Hz gives about 1.3e-3: see the README)."""
    assert free_motion[hz]["clearance"] > 0.02
    assert free_motion[hz]["momentum"] < 1e-3


def test_momentum_error_is_first_order_in_dt(free_motion: dict) -> None:
    ratio = free_motion[240.0]["momentum"] / free_motion[1000.0]["momentum"]
    assert 2.0 < ratio < 6.0  # dt ratio 4.17


def run_reactionless(model: SpaceRobotModel, project: bool, physics_hz: float = 1000.0) -> tuple[float, float]:
    """10 s at joint speeds of 0.2 rad/s, the command recomputed about every 4 ms; with
    ``project`` it is projected into the reaction null space (eq. 4). Returns (base deviation
    deg, travel rad)."""
    direction = np.random.default_rng(0).normal(size=7)
    substeps = max(1, round(0.004 * physics_hz))
    with FreeFloatingSimulator(physics_hz=physics_hz) as sim:
        sim.reset(Q0)
        for _ in range(int(10 * physics_hz / substeps)):
            q, _ = sim.joint_states()
            _, m_wm = model.interference_inertia(q)
            qdot = (np.eye(7) - np.linalg.pinv(m_wm) @ m_wm) @ direction if project else direction
            sim.step(0.2 * qdot / np.abs(qdot).max(), substeps=substeps)
        q, _ = sim.joint_states()
        return float(np.linalg.norm(sim.attitude_deviation(np.eye(3)))), float(np.abs(q - Q0).max())


@pytest.mark.parametrize("hz", RATES_HZ)
def test_reactionless_motion_leaves_the_base_still(reactionless: dict, hz: float) -> None:
    (still, travel), (moved, _) = reactionless[hz, True], reactionless[hz, False]
    assert travel >= 1.0
    assert still <= 0.001
    assert moved >= 100 * still


def test_faster_joint_rates_grow_the_momentum_error(free_motion: dict, fast_free_motion: dict) -> None:
    """The integrator's error tracks dt times the joint rate: doubling the rate about doubles it."""
    for hz in RATES_HZ:
        assert 1.5 < fast_free_motion[hz]["momentum"] / free_motion[hz]["momentum"] < 3.0


def simulator_table(free_motion: dict, fast_free_motion: dict, reactionless: dict) -> str:
    def row(label: str, values: list[str], bound: str) -> str:
        return f"| {label} | {' | '.join(values)} | {bound} |"

    return "\n".join(
        [
            "| check | 240 Hz | 1 kHz | bound |",
            "|---|---|---|---|",
            row(
                "eq. (3) prediction vs simulated base rate, max error / peak (joint rates 0.1 rad/s, 7 frequencies)",
                [f"{free_motion[hz]['w_err']:.1e}" for hz in RATES_HZ],
                "1e-2",
            ),
            row(
                "total angular momentum / peak base angular momentum (same run)",
                [f"{free_motion[hz]['momentum']:.1e}" for hz in RATES_HZ],
                "1e-3",
            ),
            row(
                "the same at joint rates of 0.2 rad/s",
                [f"{fast_free_motion[hz]['momentum']:.1e}" for hz in RATES_HZ],
                "reported",
            ),
            row(
                "reactionless motion at 0.2 rad/s, null space recomputed about every 4 ms: base deviation",
                [f"{reactionless[hz, True][0]:.1e} deg" for hz in RATES_HZ],
                "0.001 deg",
            ),
            row(
                "the same joint speeds without the projection",
                [f"{reactionless[hz, False][0]:.3g} deg" for hz in RATES_HZ],
                ">= 100x",
            ),
        ]
    )


def test_readme_shows_these_measurements(free_motion: dict, fast_free_motion: dict, reactionless: dict) -> None:
    check_block("simulator", simulator_table(free_motion, fast_free_motion, reactionless), page="docs/site/robot.md")


def test_hidden_damping_is_off(sim_240: FreeFloatingSimulator) -> None:
    """A base spinning with the arm held still keeps its momentum (0.04 damping loses ~7% in 2 s)."""
    sim_240.reset(Q0)
    sim_240.client.resetBaseVelocity(sim_240.body, [0.0, 0.0, 0.0], [0.01, 0.02, 0.03])
    sim_240.client.stepSimulation()
    _, l_start = sim_240.momentum()
    for _ in range(480):
        sim_240.step(np.zeros(7))
    _, l_end = sim_240.momentum()
    assert np.linalg.norm(l_end - l_start) < 1e-3 * np.linalg.norm(l_start)


def test_servo_tracks_and_scales_commands_as_a_whole(sim_240: FreeFloatingSimulator) -> None:
    sim_240.reset(Q0)
    cmd = np.array([0.05, -0.04, 0.03, 0.02, -0.1, 0.1, 0.2])
    for _ in range(24):
        sim_240.step(cmd, 1)
    np.testing.assert_allclose(sim_240.joint_states()[1], cmd, atol=2e-3)
    sim_240.step(cmd * 100, 1)
    assert sim_240.last_command_scale == pytest.approx(1.0 / (100 * 0.2 / 1.0))


def test_a_saturated_servo_keeps_the_command_direction(sim_240: FreeFloatingSimulator) -> None:
    """From rest, a 0.8 rad/s command needs far more than the torque limit in one 240 Hz step:
    the torque is scaled as a whole, so the joint rates move along the command (and a
    reactionless command stays reactionless)."""
    sim_240.reset(Q0)
    cmd = np.array([0.8, -0.6, 0.4, 0.3, -0.2, 0.5, 0.7])
    sim_240.step(cmd, 1)
    assert sim_240.last_torque_scale < 0.5
    qdot = sim_240.joint_states()[1]
    assert qdot @ cmd / (np.linalg.norm(qdot) * np.linalg.norm(cmd)) > 1 - 1e-4


@pytest.mark.parametrize("size", [0.1, 10.0], ids=["within the limits", "beyond them"])
def test_the_compiled_servo_is_the_dead_beat_law_scaled_as_a_whole(size: float) -> None:
    """The servo's compiled substep scales the command as a whole to the speed limit (by the
    largest ``|cmd_i| / limit_i`` where that is above 1), takes ``tau = gain (cmd - qdot)`` and
    scales it as a whole to the torque limit; it returns both ratios (1.0 when within)."""
    rng = np.random.default_rng(0)
    gain = rng.normal(size=(7, 7)) * 100.0
    cmd, qdot = rng.uniform(-size, size, 7), rng.uniform(-0.1, 0.1, 7)
    speed_limit, torque_limit = rng.uniform(0.5, 1.5, 7), rng.uniform(20.0, 60.0, 7)
    tau = np.zeros(7)
    speed_ratio, torque_ratio = _servo_torques(gain, cmd, tuple(qdot), speed_limit, torque_limit, tau)
    assert speed_ratio == pytest.approx(max(1.0, np.max(np.abs(cmd) / speed_limit)), rel=1e-15)
    expected = gain @ (cmd / speed_ratio - qdot)
    assert torque_ratio == pytest.approx(max(1.0, np.max(np.abs(expected) / torque_limit)), rel=1e-12)
    assert (speed_ratio > 1.0) == (torque_ratio > 1.0) == (size > 1.0)
    np.testing.assert_allclose(tau, expected / torque_ratio, rtol=1e-12, atol=1e-9)


def test_attitude_deviation_is_a_rotation_vector_in_the_reference_frame(sim_240: FreeFloatingSimulator) -> None:
    reference = axis_angle_matrix(np.array([1.0, 0.0, 0.0]), 0.3)
    sim_240.reset(Q0, base_rotation=reference @ axis_angle_matrix(np.array([0.0, 0.0, 1.0]), np.radians(0.05)))
    np.testing.assert_allclose(sim_240.attitude_deviation(reference), [0.0, 0.0, 0.05], atol=1e-9)


def test_momentum_reader_of_a_spinning_robot(sim_240: FreeFloatingSimulator, model: SpaceRobotModel) -> None:
    """Base spinning, arm rigid: the angular momentum about the CoM is the locked inertia times w."""
    q = np.zeros(7)
    sim_240.reset(q)
    w = np.array([0.0, 0.0, 0.01])
    sim_240.client.resetBaseVelocity(sim_240.body, [0.0, 0.0, 0.0], w.tolist())
    m_w, _ = model.interference_inertia(q)
    linear, angular = sim_240.momentum()
    # the base CoM is at the origin but the system CoM is not: remove the linear momentum's moment
    mass = sim_240.params.system_mass
    com = (
        sum(
            link.mass * np.array(s[0])
            for link, s in zip(
                sim_240.params.links, sim_240.client.getLinkStates(sim_240.body, list(range(7))), strict=True
            )
        )
        / mass
    )
    angular_about_com = angular - np.cross(com, linear)
    np.testing.assert_allclose(angular_about_com, m_w @ w, rtol=1e-6, atol=1e-9)


def test_bad_rates_are_refused() -> None:
    for bad in (0.0, -240.0, float("nan")):
        with pytest.raises(ValueError, match="physics_hz"):
            FreeFloatingSimulator(physics_hz=bad)


def test_close_twice_is_harmless() -> None:
    sim = FreeFloatingSimulator()
    sim.close()
    sim.close()
    with pytest.raises(RuntimeError, match="closed"):
        sim.reset(Q0)


def test_a_closed_simulator_cannot_drive_the_world_that_reuses_its_id() -> None:
    closed = FreeFloatingSimulator()
    closed.close()
    with FreeFloatingSimulator() as other:
        other.reset(Q0)
        for call in (
            lambda: closed.step(np.full(7, 0.1), 2),
            closed.joint_states,
            closed.joint_space_inertia,
            lambda: closed.rebuild(DEFAULT_ROBOT),
        ):
            with pytest.raises(RuntimeError, match="closed"):
                call()
        np.testing.assert_array_equal(other.joint_states()[0], Q0)


@pytest.mark.parametrize(
    "bad", [np.zeros((3, 3)), np.diag([1.0, 1.0, -1.0]), np.eye(2), "identity", np.full((3, 3), np.nan)]
)
def test_bad_base_rotations_are_refused(sim_240: FreeFloatingSimulator, bad: object) -> None:
    with pytest.raises(ValueError, match="base_rotation"):
        sim_240.reset(Q0, base_rotation=bad)


@pytest.mark.parametrize("bad", [0, -3, 2.5])
def test_bad_substeps_are_refused(sim_240: FreeFloatingSimulator, bad: object) -> None:
    sim_240.reset(Q0)
    with pytest.raises(ValueError, match="substeps"):
        sim_240.step(np.zeros(7), bad)  # type: ignore[arg-type]


@pytest.mark.parametrize("callable_command", [False, True], ids=["held rates", "a command of the state"])
def test_a_servo_handed_the_measured_joint_state_steps_as_one_that_reads_it(callable_command: bool) -> None:
    """``servo(..., measured)`` does not read the joint state at the start: handed what is there,
    it leaves the world as ``step`` does, to the last bit; handed other rates, it acts on them."""
    rates = [0.05, -0.04, 0.03, 0.02, -0.1, 0.1, 0.2]

    def following(q: object, qdot: object, w_base: object) -> list[float]:
        return [rate * (1.0 + 0.1 * angle) for rate, angle in zip(rates, q, strict=True)]  # type: ignore[call-overload]

    command = following if callable_command else rates
    with (
        FreeFloatingSimulator(physics_hz=240.0) as reading,
        FreeFloatingSimulator(physics_hz=240.0) as handed,
        FreeFloatingSimulator(physics_hz=240.0) as misled,
    ):
        for sim in (reading, handed, misled):
            sim.reset(Q0, np.full(7, 0.05))
        for _ in range(3):
            q, qdot = handed.joint_states()
            reading.step(command if callable_command else np.array(rates), 12)  # type: ignore[arg-type]
            handed.servo(command, 12, (q.tolist(), tuple(qdot.tolist())))
            misled.servo(command, 12, (q.tolist(), (0.0,) * 7))
        for read, given in zip(reading.robot_reading(), handed.robot_reading(), strict=True):
            np.testing.assert_array_equal(given, read)
        assert not np.array_equal(misled.joint_states()[1], reading.joint_states()[1])
