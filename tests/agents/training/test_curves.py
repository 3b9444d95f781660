"""Learning curves: points on fixed validation episodes during training, and `rn-gym curves`."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from rn_gym.agents.training.config import load_config
from rn_gym.agents.training.curve_figure import aggregate, steps_to_reach
from rn_gym.agents.training.learning_curve import read_curve
from rn_gym.agents.training.train import train
from rn_gym.cli import main
from tests.agents.training.test_agents import TINY as AGENTS_TINY

# episodes that end at once (any base motion above 1e-6 deg), so 20 validation episodes are cheap
TINY = {**AGENTS_TINY, "curve_freq": 128, "env_kwargs": {"max_base_deviation_deg": 1e-6}}


@pytest.fixture(scope="module")
def runs(tmp_path_factory: pytest.TempPathFactory) -> list[Path]:
    root = tmp_path_factory.mktemp("runs")
    return [train(load_config("ppo", "rn_gym/Inspect-v1", TINY), seed=seed, root=root) for seed in (0, 1)]


def test_a_run_records_its_curve_on_the_validation_episodes(runs: list[Path]) -> None:
    points = read_curve(runs[0] / "curve.jsonl")
    assert [p["env_steps"] for p in points] == [0, 128, 256]  # the untrained policy, every 128 steps, the end
    assert all(set(p) >= {"success_rate", "mean_peak_base_deviation_deg", "expert_queries"} for p in points)


def test_curves_command_aggregates_seeds(runs: list[Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["curves", runs[0].as_posix(), "--out", str(tmp_path / "one")]) == 0
    assert "ppo (joint_velocity): 1 seed, " in capsys.readouterr().out
    assert main(["curves", *map(str, runs), "--out", str(tmp_path)]) == 0
    assert "ppo (joint_velocity): 2 seeds, " in capsys.readouterr().out
    curves = json.loads((tmp_path / "curves.json").read_text())
    (method,) = curves["rn_gym/Inspect-v1"]
    assert method == "ppo (joint_velocity)" and curves["rn_gym/Inspect-v1"][method]["seeds"] == [0, 1]
    assert (tmp_path / "Inspect-v1_curves.png").read_bytes()[:4] == b"\x89PNG"


def test_aggregate_is_the_mean_and_spread_over_seeds() -> None:
    seeds = [
        (
            0,
            [
                {"env_steps": 0, "success_rate": 0.0, "mean_peak_base_deviation_deg": 1.0},
                {"env_steps": 100, "success_rate": 1.0, "mean_peak_base_deviation_deg": 0.5},
            ],
        ),
        (
            1,
            [
                {"env_steps": 0, "success_rate": 0.0, "mean_peak_base_deviation_deg": 3.0},
                {"env_steps": 50, "success_rate": 0.5, "mean_peak_base_deviation_deg": 1.0},
            ],
        ),
    ]
    curve = aggregate(seeds)
    x = np.array(curve["env_steps"])
    assert x[0] == 0 and x[-1] == 100
    at_50 = int(np.argmin(np.abs(x - 50)))
    assert curve["success_rate"]["mean"][at_50] == pytest.approx((x[at_50] / 100 + 0.5) / 2, abs=0.02)
    assert curve["success_rate"]["max"][-1] == 1.0 and curve["success_rate"]["min"][-1] == 0.5  # held at its end
    assert curve["mean_peak_base_deviation_deg"]["mean"][0] == 2.0
    assert curve["env_steps_to_reach"] is None  # the mean peaks at 0.75, at 100 steps
    assert steps_to_reach(seeds, level=0.75) == 100 and steps_to_reach(seeds, level=0.5) == 50


def test_a_folder_without_a_curve_is_refused(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["curves", str(tmp_path), "--out", str(tmp_path / "out")]) == 2
    assert "has no curve.jsonl" in capsys.readouterr().err


def test_readme_shows_the_committed_learning_results(tmp_path: Path) -> None:
    """The README's table is `rn-gym curves` on the committed run summaries."""
    from rn_gym.agents.training.curve_figure import markdown_table, write_curves
    from tests.readme_blocks import check_block

    runs = sorted((Path(__file__).resolve().parents[3] / "docs/results/runs").iterdir())
    check_block("learning", markdown_table(write_curves(runs, tmp_path)), page="docs/site/agents.md")
