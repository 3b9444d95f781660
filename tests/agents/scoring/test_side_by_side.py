"""Policies side by side (``rn-gym evaluate --policy ...``): identical episodes, per-episode
metrics against hand computations, intervals, outputs and refusals."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest

from rn_gym.agents.scoring.side_by_side import evaluate_side_by_side, side_by_side_metrics, write_side_by_side
from rn_gym.evaluation.episodes import METRICS
from rn_gym.evaluation.trajectory import episode_metrics
from tests.cli.test_cli import assert_refused, run_cli

DEPLOY = "rn_gym/Deploy-v1"
SPECS = ["controller:rns_deploy", "random", "pretrained:deploy"]


@pytest.fixture(scope="module")
def results() -> dict:
    return evaluate_side_by_side(DEPLOY, SPECS, 2, 1_000_000, env_kwargs={"model_error": 0.2})


def test_every_policy_meets_the_same_starts_and_the_same_perturbed_robots(results: dict) -> None:
    assert list(results) == SPECS
    for episode in range(2):
        runs = [results[spec][episode] for spec in SPECS]
        assert len({run.robot_digest for run in runs}) == 1
        assert all(np.array_equal(run.reset_observation, runs[0].reset_observation) for run in runs)
        assert all(run.seed == 1_000_000 + episode for run in runs)
    assert results[SPECS[0]][0].robot_digest != results[SPECS[0]][1].robot_digest  # a new robot per episode


def test_episode_metrics_follow_their_definitions(results: dict) -> None:
    run = results["controller:rns_deploy"][0]
    metrics = episode_metrics(run)
    total = np.linalg.norm(run.base_deviation_deg_xyz[1:], axis=1)
    assert metrics["peak_base_deviation_deg"] == pytest.approx(total.max())
    assert metrics["peak_base_deviation_deg_z"] == pytest.approx(np.abs(run.base_deviation_deg_xyz[1:, 2]).max())
    assert metrics["rms_base_deviation_deg"] <= metrics["peak_base_deviation_deg"]
    assert metrics["fraction_within_tolerance"] == pytest.approx(np.mean(total <= 0.05))
    assert metrics["episode_length"] == run.length == len(run.t) - 1
    travelled = sum(abs(b - a) for a, b in zip(run.q[:-1].ravel(), run.q[1:].ravel(), strict=True))
    assert metrics["joint_path_length_rad"] == pytest.approx(travelled)
    effort = sum(float(qd @ qd) * 0.05 for qd in run.qdot[1:])  # 20 Hz control
    assert metrics["control_effort"] == pytest.approx(effort, rel=1e-6)
    assert metrics["success_rate"] == 1.0 and metrics["final_task_error"] >= 1.0  # deployed: 1 m of tool gain


def test_the_outputs_hold_every_metric_with_an_interval_around_its_mean(results: dict, tmp_path: Path) -> None:
    metrics = write_side_by_side(results, tmp_path, DEPLOY)
    assert json.loads((tmp_path / "metrics.json").read_text()) == metrics == side_by_side_metrics(results)
    for values in metrics.values():
        assert set(values) == {key for key, _ in METRICS}
        assert all(v["ci95"][0] <= v["mean"] <= v["ci95"][1] for v in values.values())
    rows = list(csv.DictReader((tmp_path / "metrics.csv").open()))
    assert len(rows) == len(SPECS) * len(METRICS)
    assert (tmp_path / "episode_1000000.png").stat().st_size > 10_000


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--policy", "zero"], "--policy needs --env"),
        (["--env", DEPLOY, "--policy", "controller:three_phase"], "three_phase"),
        (["--env", DEPLOY, "--policy", "walker"], "unknown policy 'walker'"),
        (["--env", DEPLOY, "--policy", "pretrained:inspect"], "was trained on rn_gym/Inspect-v1"),
        (["--env", DEPLOY, "--policy", "zero", "--policy", "zero"], "named twice"),
    ],
)
def test_bad_policies_are_refused_in_one_line_before_any_episode(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], argv: list[str], message: str
) -> None:
    code, err = run_cli(["evaluate", *argv, "--out", str(tmp_path / "out")], capsys)
    assert_refused(code, err, message)
    assert not (tmp_path / "out").exists()
