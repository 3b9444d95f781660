"""`rn-gym reproduce`: the paper's three scenarios (section 4) on the simulator, figures and table.

Runs every controller of :data:`rn_gym.baselines.CONTROLLERS` on its task's scenario of
``configs/scenarios.yaml`` with physics at 1 kHz and control at
:data:`rn_gym.evaluation.paper.scenario_runner.CONTROL_HZ`, then writes into ``out``:

- ``metrics.json``: ``{"inspect" | "deploy" | "ptp": {controller: {metric: value}}}``;
- ``results.md``: the metrics next to the paper's values and the project's acceptance bounds
  (:mod:`rn_gym.evaluation.paper_bounds`), with whether each holds;
- ``fig6_inspect_reactionless.png`` (base and end-effector attitude under eq. 8 and eq. 7),
  ``fig7_inspect_conventional.png``, ``fig8_deploy_snapshots.png``, ``fig10_ptp_base_attitude.png``
  and ``fig11_ptp_peak_per_axis.png``: the analogues of the paper's figures for our robot.
"""

from __future__ import annotations

import itertools
import json
import time
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from rn_gym.baselines import CONTROLLERS, TASKS, controllers_for
from rn_gym.baselines.ptp import PathTracker
from rn_gym.control.references import AttitudeReference, FreeReference, GoalReference, Reference
from rn_gym.control.scenarios import paper_scenarios
from rn_gym.evaluation.figures import save_figures
from rn_gym.evaluation.paper.scenario_runner import (
    Recording,
    common_metrics,
    min_singular_value,
    phase_base_change_deg,
    run_scenario,
    tool_distance_gain_m,
    wrist_displacement_m,
)
from rn_gym.evaluation.paper_bounds import BOUNDS, Metrics
from rn_gym.physics.model import SpaceRobotModel
from rn_gym.physics.params import ARM_JOINTS
from rn_gym.physics.rotations import rotation_vector
from rn_gym.physics.simulator import FreeFloatingSimulator
from rn_gym.util.files import write_text_whole
from rn_gym.util.progress import progress_bar

if TYPE_CHECKING:
    from matplotlib.axes import Axes

PHYSICS_HZ = 1000.0
FIGURE_DPI = 110
AXES = ("x (roll)", "y (pitch)", "z (yaw)")


@dataclass(frozen=True)
class Episode:
    """One controller on one scenario."""

    scenario: str
    controller: str
    reference: Reference
    q_start: np.ndarray
    duration: float


def paper_episodes(model: SpaceRobotModel) -> list[Episode]:
    """The paper's section 4 as episodes: every controller on its task's scenario."""
    paper = paper_scenarios()
    ins, dep, ptp = paper.inspect, paper.deploy, paper.ptp
    # at reset the base frame is the world frame, so the base-frame axis is the world axis
    cases: dict[str, tuple[Reference, np.ndarray, float]] = {
        "inspect": (
            AttitudeReference(model.tool_pose(ins.q_start)[1], ins.axis_base, ins.angle, ins.duration),
            ins.q_start,
            ins.duration,
        ),
        "deploy": (FreeReference(), dep.q_stowed, dep.duration),
        "ptp": (GoalReference(ptp.q_goal), ptp.q_start, ptp.duration),
    }
    return [Episode(task, name, *cases[task]) for task in TASKS for name in controllers_for(task)]


def episode_metrics(
    model: SpaceRobotModel, episode: Episode, recording: Recording, phase_ends: list[float]
) -> dict[str, float | list[float] | None]:
    """The metrics of one episode: the common ones and its scenario's own."""
    metrics = common_metrics(recording)
    if episode.scenario == "inspect":
        metrics["wrist_displacement_m"] = wrist_displacement_m(recording)
    elif episode.scenario == "deploy":
        metrics["tool_distance_gain_m"] = tool_distance_gain_m(recording)
        metrics["min_singular_value"] = min_singular_value(model, recording, ARM_JOINTS)
    elif len(phase_ends) > 1:
        metrics["phase_base_change_deg"] = phase_base_change_deg(recording, phase_ends)
    return metrics


def run_all(sim: FreeFloatingSimulator, model: SpaceRobotModel) -> tuple[Metrics, dict[tuple[str, str], Recording]]:
    """Run every paper episode; metrics as in ``metrics.json`` and the recordings."""
    metrics: Metrics = {}
    recordings: dict[tuple[str, str], Recording] = {}
    for episode in (bar := progress_bar(paper_episodes(model), desc="reproduce", unit="episode")):
        bar.set_postfix_str(f"{episode.scenario}/{episode.controller}")
        controller = CONTROLLERS[episode.controller](model)
        recording = run_scenario(sim, controller, episode.reference, episode.q_start, episode.duration)
        phase_ends = controller.phase_ends if isinstance(controller, PathTracker) else []
        metrics.setdefault(episode.scenario, {})[episode.controller] = episode_metrics(
            model, episode, recording, phase_ends
        )
        recordings[episode.scenario, episode.controller] = recording
    return metrics, recordings


# ---------------------------------------------------------------------- table
def _format(value: float | list[float] | None) -> str:
    if value is None:
        return "n/a"
    if isinstance(value, list):
        return ", ".join(f"{v:.4g}" for v in value)
    return f"{value:.4g}"


def metrics_table(metrics: Metrics) -> str:
    """Every metric as a markdown table, with the paper's value, the project's bound where one
    applies and whether it holds."""
    bounds = {(b.scenario, b.controller, b.metric): b for b in BOUNDS}
    lines = ["| scenario | controller | metric | ours | paper | bound | holds |", "|---|---|---|---|---|---|---|"]
    for scenario, by_controller in metrics.items():
        for controller, values in by_controller.items():
            for metric, value in values.items():
                bound = bounds.get((scenario, controller, metric))
                paper, text = (bound.paper, bound.text) if bound else ("", "")
                holds = ("yes" if bound.holds(metrics) else "**no**") if bound else ""
                cells = (scenario, controller, metric, _format(value), paper, text, holds)
                lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def ratio_lines(metrics: Metrics) -> str:
    """The ratios the paper claims, as markdown bullets: reactionless against conventional
    inspection, three-phase against joint-interpolation PTP (total and per base axis); and the
    optimised PTP against the three-phase one (beyond the paper)."""
    inspect, ptp = metrics["inspect"], metrics["ptp"]
    peak = "peak_base_deviation_deg"
    per_axis = [
        ours / theirs
        for ours, theirs in zip(
            ptp["three_phase"][f"{peak}_xyz"], ptp["joint_interpolation"][f"{peak}_xyz"], strict=True
        )
    ]
    return "\n".join(
        [
            f"- `rns_inspection` / `conventional`, peak base deviation: "
            f"{inspect['rns_inspection'][peak] / inspect['conventional'][peak]:.2g}",
            f"- `three_phase` / `joint_interpolation`, peak base deviation: "
            f"{ptp['three_phase'][peak] / ptp['joint_interpolation'][peak]:.2f} in total, "
            + ", ".join(f"{r:.2f}" for r in per_axis)
            + " per axis (x, y, z)",
            f"- `optimized_ptp` / `three_phase`, peak base deviation: "
            f"{ptp['optimized_ptp'][peak] / ptp['three_phase'][peak]:.2f} (beyond the paper)",
        ]
    )


def results_table(metrics: Metrics, recordings: dict[tuple[str, str], Recording]) -> str:
    """``results.md``: the metrics table and the guarded inverses' fallbacks."""
    lines = [
        "# Reproducing the paper: our robot on the three scenarios",
        "",
        f"Physics {PHYSICS_HZ:g} Hz. Angles in deg, lengths in m, singular values in N m s.",
        "",
        metrics_table(metrics),
        "",
        ratio_lines(metrics),
    ]
    fallbacks = [
        f"- {s}/{c}: {len(r.fallbacks)} steps, first at t = {r.fallbacks[0][0]:.2f} s: {r.fallbacks[0][1]}"
        for (s, c), r in recordings.items()
        if r.fallbacks
    ]
    lines += ["", "## Guarded inverses", "", *(fallbacks or ["No controller step needed a fallback."])]
    return "\n".join(lines) + "\n"


# ---------------------------------------------------------------------- figures
def _plot_base_attitude(ax: Axes, recording: Recording, title: str) -> None:
    deviation = np.array(recording.base_deviation_deg)
    for axis, label in enumerate(AXES):
        ax.plot(recording.t, deviation[:, axis], label=label)
    ax.set(title=title, xlabel="time (s)", ylabel="base attitude (deg)")
    ax.legend(fontsize=7)


def _tool_rotation_about_axis_deg(recording: Recording, axis_world: np.ndarray) -> np.ndarray:
    """The tool's rotation since its start about the inspection axis (deg), summed from the
    rotation between consecutive samples so that it runs past 180 deg."""
    rotations = recording.tool_rotation_world
    steps = [rotation_vector(b @ a.T) @ axis_world for a, b in itertools.pairwise(rotations)]
    return np.degrees(np.concatenate([[0.0], np.cumsum(steps)]))


def plot_inspection(recordings: dict[tuple[str, str], Recording], axis_world: np.ndarray, out: Path) -> list[Path]:
    """Figs. 6 and 7: base attitude per axis, and the tool's rotation about the inspection axis."""
    import matplotlib.pyplot as plt

    names = controllers_for("inspect")
    reactionless = [name for name in names if name != "conventional"]
    fig6, axes = plt.subplots(2, 2, figsize=(10, 6.5))
    for ax, name in zip(axes[0], reactionless, strict=True):
        _plot_base_attitude(ax, recordings["inspect", name], f"Fig. 6 analogue: base attitude, {name}")
    for name in names:
        rec = recordings["inspect", name]
        axes[1, 0].plot(rec.t, _tool_rotation_about_axis_deg(rec, axis_world), label=name)
        axes[1, 1].plot(rec.t, rec.task_error_deg, label=name)
    axes[1, 0].set(title="end-effector rotation about the inspection axis", xlabel="time (s)", ylabel="deg")
    axes[1, 1].set(title="end-effector orientation error", xlabel="time (s)", ylabel="deg")
    for ax in axes[1]:
        ax.legend(fontsize=7)
    fig7, ax7 = plt.subplots(figsize=(5.5, 3.5))
    _plot_base_attitude(ax7, recordings["inspect", "conventional"], "Fig. 7 analogue: base attitude, conventional")
    return save_figures(
        {fig6: out / "fig6_inspect_reactionless.png", fig7: out / "fig7_inspect_conventional.png"}, dpi=FIGURE_DPI
    )


def plot_deployment(sim: FreeFloatingSimulator, recording: Recording, out: Path, n_snapshots: int = 7) -> list[Path]:
    """Fig. 8: offscreen renders of the deployment from the stowed configuration, and the
    tool distance from the base centre over time."""
    import matplotlib.pyplot as plt

    q = np.array(recording.q)
    moving = np.flatnonzero(np.any(np.abs(np.diff(q, axis=0)) > 1e-9, axis=1))
    last = int(moving[-1]) + 1 if moving.size else len(q) - 1
    picks = np.linspace(0, last, n_snapshots).round().astype(int)
    fig, axes = plt.subplots(2, n_snapshots // 2 + 1, figsize=(13, 5.5))
    for ax, i in zip(axes.flat, picks, strict=False):
        sim.reset(q[i], base_rotation=recording.base_rotation_world[i])
        ax.imshow(sim.render(400, 300))
        ax.set(title=f"t = {recording.t[i]:.1f} s", xticks=[], yticks=[])
    ax_distance = axes.flat[-1]
    ax_distance.plot(recording.t, np.linalg.norm(recording.tool_position_base, axis=1))
    ax_distance.set(title="tool distance from base centre", xlabel="time (s)", ylabel="m")
    for ax in axes.flat[len(picks) : -1]:
        ax.axis("off")
    fig.suptitle("Fig. 8 analogue: reactionless deployment from the stowed configuration")
    return save_figures({fig: out / "fig8_deploy_snapshots.png"}, dpi=FIGURE_DPI)


def plot_ptp(recordings: dict[tuple[str, str], Recording], metrics: dict[str, dict[str, Any]], out: Path) -> list[Path]:
    """Figs. 10 and 11 for every PTP controller: base attitude per axis against time and its peak
    per axis; and the joint paths each one takes from start to goal."""
    import matplotlib.pyplot as plt

    names = controllers_for("ptp")
    styles = dict(zip(names, ("-", "-.", "--"), strict=False))
    fig10, axes = plt.subplots(1, 3, figsize=(13, 3.6), sharey=True)
    for name in names:
        deviation = np.array(recordings["ptp", name].base_deviation_deg)
        for axis, ax in enumerate(axes):
            ax.plot(recordings["ptp", name].t, deviation[:, axis], styles[name], label=name)
    for ax, label in zip(axes, AXES, strict=True):
        ax.set(title=f"base attitude about {label}", xlabel="time (s)")
        ax.legend(fontsize=7)
    axes[0].set_ylabel("deg")
    fig11, ax11 = plt.subplots(figsize=(5.5, 3.5))
    x, width = np.arange(3), 0.8 / len(names)
    for k, name in enumerate(names):
        offset = (k - (len(names) - 1) / 2) * width
        ax11.bar(x + offset, metrics[name]["peak_base_deviation_deg_xyz"], width, label=name)
    ax11.set(xticks=x, xticklabels=AXES, ylabel="peak |attitude| (deg)", title="Fig. 11 analogue: peak per axis")
    ax11.legend(fontsize=7)
    fig_paths, path_axes = plt.subplots(1, len(names), figsize=(4.4 * len(names), 3.6), sharey=True)
    for ax, name in zip(np.atleast_1d(path_axes), names, strict=True):
        q = np.degrees(np.array(recordings["ptp", name].q))
        for joint in range(q.shape[1]):
            ax.plot(recordings["ptp", name].t, q[:, joint], label=f"joint {joint + 1}")
        ax.set(title=f"joint paths, {name}", xlabel="time (s)")
    np.atleast_1d(path_axes)[0].set_ylabel("deg")
    np.atleast_1d(path_axes)[-1].legend(fontsize=7, ncol=2)
    return save_figures(
        {
            fig10: out / "fig10_ptp_base_attitude.png",
            fig11: out / "fig11_ptp_peak_per_axis.png",
            fig_paths: out / "ptp_joint_paths.png",
        },
        dpi=FIGURE_DPI,
    )


# ---------------------------------------------------------------------- entry point
def run(out: Path) -> Metrics:
    """`rn-gym reproduce`: run the scenarios, write ``metrics.json``, ``results.md`` and the figures."""
    import matplotlib

    matplotlib.use("Agg")
    start = time.perf_counter()
    out.mkdir(parents=True, exist_ok=True)
    model = SpaceRobotModel.default()
    with FreeFloatingSimulator(physics_hz=PHYSICS_HZ) as sim:
        metrics, recordings = run_all(sim, model)
        figures = [
            *plot_inspection(recordings, paper_scenarios().inspect.axis_base, out),
            *plot_deployment(sim, recordings["deploy", "rns_deploy"], out),
            *plot_ptp(recordings, metrics["ptp"], out),
        ]
    write_text_whole(out / "metrics.json", json.dumps(metrics, indent=2))
    write_text_whole(out / "results.md", results_table(metrics, recordings))
    for path in [*figures, out / "metrics.json", out / "results.md"]:
        print(f"wrote {path}")
    print(f"reproduce finished in {time.perf_counter() - start:.1f} s")
    return metrics
