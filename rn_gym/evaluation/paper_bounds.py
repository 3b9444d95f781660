"""The project's acceptance bounds on the paper's scenarios, each defined once.

``rn-gym reproduce`` prints every :data:`BOUNDS` entry beside its metric in ``results.md`` (with
whether it holds), the tests assert each holds, and the env-level checks read the same
constants. Metrics are those of ``metrics.json``: ``{scenario: {controller: {metric: value}}}``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

Metrics = dict[str, dict[str, dict[str, Any]]]

REACTIONLESS_PEAK_DEG = 0.005
"""Peak base deviation (deg) of a reactionless controller on its paper case: inspection per
axis, deployment in total, also through the envs at their defaults."""
CONVENTIONAL_MIN_PEAK_DEG = 0.1
"""The conventional inspection turns the base at least this much (deg): the reaction is real."""
RNS_TO_CONVENTIONAL_MAX = 0.02
"""Reactionless over conventional inspection, peak base deviation."""
TRACKING_MAX_ERROR_DEG = 0.01
"""Final orientation error (deg) of the reactionless inspection laws."""
WRIST_DISPLACEMENT_RANGE_M = (0.05, 0.25)
"""Wrist travel of eq. (8)'s inspection (m): the paper's is about 0.10."""
EXTENDED_JACOBIAN_WRIST_MIN_RATIO = 2.0
"""Eq. (7) moves the wrist at least this many times more than eq. (8): "it moves a lot"."""
DEPLOY_MIN_GAIN_M = 1.0
"""Tool distance gain (m) of the deployment."""
DEPLOY_MIN_SIGMA = 1.0
"""Smallest singular value (N m s) of M~wmD along the deployment."""
MIN_CLEARANCE_M = 0.02
"""Clearance (m) between non-adjacent parts along the reactionless deploy and PTP motions."""
THREE_PHASE_TO_INTERPOLATION_MAX = 0.6
"""Three-phase PTP over joint interpolation, peak base deviation."""
THREE_PHASE_PER_AXIS_MAX = 0.65
"""The same per base axis, on the axes where joint interpolation exceeds PER_AXIS_MIN_DEG."""
PER_AXIS_MIN_DEG = 1.0
FOLD_UNFOLD_MAX_DEG = 0.02
"""Base rotation (deg) during the three-phase PTP's reactionless fold and unfold."""
PTP_MAX_FINAL_ERROR_DEG = 0.05
"""Final worst-joint error (deg) of the three-phase and the optimised PTP."""
OPTIMIZED_PTP_MAX_DEG = 2.0
"""Peak base deviation (deg) of the optimised PTP on the paper's case: beyond the paper."""
OPTIMIZED_TO_THREE_PHASE_MAX = 0.35
"""Optimised over three-phase PTP, peak base deviation, on the paper's case and on every test
episode of the PTP env."""
OPTIMIZED_PTP_MIN_CLEARANCE_M = 0.015
"""Clearance (m) of the optimised PTP's motion (pybullet's closest points): it plans with a
margin on the robot's own collision geometry."""
LEARNED_PTP_TO_OPTIMIZED_MAX = 1.25
"""A learned PTP policy's mean peak base deviation over the optimised PTP's, on the same test
episodes: learning it may cost a quarter more base rotation, no more."""
LEARNED_PTP_MIN_SUCCESS = 0.9
"""A learned PTP policy's success rate on the test episodes."""


@dataclass(frozen=True)
class Bound:
    """One acceptance bound: the metric it reads, what the paper says, the bound as text, and
    the test of it on the metrics."""

    scenario: str
    controller: str
    metric: str
    paper: str
    text: str
    holds: Callable[[Metrics], bool]


def _value(scenario: str, controller: str, metric: str) -> Callable[[Metrics], Any]:
    return lambda m: m[scenario][controller][metric]


def _at_most(scenario: str, controller: str, metric: str, paper: str, limit: float) -> Bound:
    return Bound(
        scenario, controller, metric, paper, f"<= {limit}", lambda m: _value(scenario, controller, metric)(m) <= limit
    )


def _at_least(scenario: str, controller: str, metric: str, paper: str, limit: float) -> Bound:
    return Bound(
        scenario, controller, metric, paper, f">= {limit}", lambda m: _value(scenario, controller, metric)(m) >= limit
    )


def _per_axis_ratios_hold(m: Metrics) -> bool:
    pairs = zip(
        m["ptp"]["three_phase"]["peak_base_deviation_deg_xyz"],
        m["ptp"]["joint_interpolation"]["peak_base_deviation_deg_xyz"],
        strict=True,
    )
    compared = [(ours, theirs) for ours, theirs in pairs if theirs > PER_AXIS_MIN_DEG]
    return bool(compared) and all(ours <= THREE_PHASE_PER_AXIS_MAX * theirs for ours, theirs in compared)


_ins_rns, _ins_conv = ("inspect", "rns_inspection"), ("inspect", "conventional")
_ptp_3p, _ptp_ji, _ptp_opt = ("ptp", "three_phase"), ("ptp", "joint_interpolation"), ("ptp", "optimized_ptp")

BOUNDS: tuple[Bound, ...] = (
    Bound(
        *_ins_rns,
        "peak_base_deviation_deg_xyz",
        "reactionless (Fig. 6)",
        f"<= {REACTIONLESS_PEAK_DEG} per axis",
        lambda m: max(_value(*_ins_rns, "peak_base_deviation_deg_xyz")(m)) <= REACTIONLESS_PEAK_DEG,
    ),
    Bound(
        *_ins_rns,
        "peak_base_deviation_deg",
        "",
        f"<= {RNS_TO_CONVENTIONAL_MAX} x conventional",
        lambda m: (
            _value(*_ins_rns, "peak_base_deviation_deg")(m)
            <= RNS_TO_CONVENTIONAL_MAX * _value(*_ins_conv, "peak_base_deviation_deg")(m)
        ),
    ),
    Bound(
        *_ins_conv,
        "peak_base_deviation_deg",
        "about 0.15 (Fig. 7)",
        f">= {CONVENTIONAL_MIN_PEAK_DEG}",
        lambda m: _value(*_ins_conv, "peak_base_deviation_deg")(m) >= CONVENTIONAL_MIN_PEAK_DEG,
    ),
    Bound(
        *_ins_rns,
        "final_task_error_deg",
        "tracked (Fig. 6)",
        f"<= {TRACKING_MAX_ERROR_DEG}",
        lambda m: _value(*_ins_rns, "final_task_error_deg")(m) <= TRACKING_MAX_ERROR_DEG,
    ),
    Bound(
        "inspect",
        "extended_jacobian",
        "final_task_error_deg",
        "",
        f"<= {TRACKING_MAX_ERROR_DEG}",
        lambda m: _value("inspect", "extended_jacobian", "final_task_error_deg")(m) <= TRACKING_MAX_ERROR_DEG,
    ),
    Bound(
        "inspect",
        "extended_jacobian",
        "peak_base_deviation_deg_xyz",
        "reactionless (eq. 7)",
        f"<= {REACTIONLESS_PEAK_DEG} per axis",
        lambda m: (
            max(_value("inspect", "extended_jacobian", "peak_base_deviation_deg_xyz")(m)) <= REACTIONLESS_PEAK_DEG
        ),
    ),
    Bound(
        "inspect",
        "extended_jacobian",
        "wrist_displacement_m",
        "moves a lot",
        f">= {EXTENDED_JACOBIAN_WRIST_MIN_RATIO:g} x rns_inspection",
        lambda m: (
            _value("inspect", "extended_jacobian", "wrist_displacement_m")(m)
            >= EXTENDED_JACOBIAN_WRIST_MIN_RATIO * _value(*_ins_rns, "wrist_displacement_m")(m)
        ),
    ),
    Bound(
        *_ins_rns,
        "wrist_displacement_m",
        "about 0.10",
        f"{WRIST_DISPLACEMENT_RANGE_M[0]} to {WRIST_DISPLACEMENT_RANGE_M[1]}",
        lambda m: (
            WRIST_DISPLACEMENT_RANGE_M[0]
            <= _value(*_ins_rns, "wrist_displacement_m")(m)
            <= WRIST_DISPLACEMENT_RANGE_M[1]
        ),
    ),
    Bound(
        "deploy",
        "rns_deploy",
        "peak_base_deviation_deg",
        "reactionless",
        f"<= {REACTIONLESS_PEAK_DEG}",
        lambda m: _value("deploy", "rns_deploy", "peak_base_deviation_deg")(m) <= REACTIONLESS_PEAK_DEG,
    ),
    Bound(
        "deploy",
        "rns_deploy",
        "tool_distance_gain_m",
        "deploys (Fig. 8)",
        f">= {DEPLOY_MIN_GAIN_M}",
        lambda m: _value("deploy", "rns_deploy", "tool_distance_gain_m")(m) >= DEPLOY_MIN_GAIN_M,
    ),
    Bound(
        "deploy",
        "rns_deploy",
        "min_singular_value",
        "not treated",
        f">= {DEPLOY_MIN_SIGMA}",
        lambda m: _value("deploy", "rns_deploy", "min_singular_value")(m) >= DEPLOY_MIN_SIGMA,
    ),
    Bound(
        "deploy",
        "rns_deploy",
        "min_clearance_m",
        "passes near the surface",
        f">= {MIN_CLEARANCE_M}",
        lambda m: _value("deploy", "rns_deploy", "min_clearance_m")(m) >= MIN_CLEARANCE_M,
    ),
    Bound(
        *_ptp_3p,
        "peak_base_deviation_deg",
        "below joint interpolation (Fig. 10)",
        f"<= {THREE_PHASE_TO_INTERPOLATION_MAX} x joint_interpolation",
        lambda m: (
            _value(*_ptp_3p, "peak_base_deviation_deg")(m)
            <= THREE_PHASE_TO_INTERPOLATION_MAX * _value(*_ptp_ji, "peak_base_deviation_deg")(m)
        ),
    ),
    Bound(
        *_ptp_3p,
        "peak_base_deviation_deg_xyz",
        "about 50% less on pitch (Fig. 11)",
        f"<= {THREE_PHASE_PER_AXIS_MAX} x per axis > {PER_AXIS_MIN_DEG:g} deg",
        _per_axis_ratios_hold,
    ),
    Bound(
        *_ptp_3p,
        "phase_base_change_deg",
        "fold, unfold reactionless",
        f"fold, unfold <= {FOLD_UNFOLD_MAX_DEG}",
        lambda m: max(_value(*_ptp_3p, "phase_base_change_deg")(m)[::2]) <= FOLD_UNFOLD_MAX_DEG,
    ),
    _at_most(*_ptp_3p, "final_task_error_deg", "goal reached", PTP_MAX_FINAL_ERROR_DEG),
    _at_least(*_ptp_3p, "min_clearance_m", "not treated", MIN_CLEARANCE_M),
    Bound(
        *_ptp_opt,
        "peak_base_deviation_deg",
        "beyond the paper",
        f"<= {OPTIMIZED_PTP_MAX_DEG} and <= {OPTIMIZED_TO_THREE_PHASE_MAX} x three_phase",
        lambda m: (
            _value(*_ptp_opt, "peak_base_deviation_deg")(m)
            <= min(OPTIMIZED_PTP_MAX_DEG, OPTIMIZED_TO_THREE_PHASE_MAX * _value(*_ptp_3p, "peak_base_deviation_deg")(m))
        ),
    ),
    _at_most(*_ptp_opt, "final_task_error_deg", "", PTP_MAX_FINAL_ERROR_DEG),
    _at_least(*_ptp_opt, "min_clearance_m", "", OPTIMIZED_PTP_MIN_CLEARANCE_M),
)
