"""The benchmark's aggregates on summaries of known scores: rliable's IQM and mean with intervals
that contain them, the probability of improvement over the best controller, PTP's lower-is-better
score; and the README's results table against the committed ``results.json``."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from rn_gym.agents.benchmark.grid import Grid, load_grid
from rn_gym.agents.benchmark.results import aggregate, primary_score, results_table, write_results
from rn_gym.agents.benchmark.store import read_summaries
from tests.agents.benchmark.test_benchmark_grid import write_grid
from tests.readme_blocks import check_block

COMMITTED = Path(__file__).resolve().parents[3] / "docs" / "results" / "benchmark"
GRID = {
    "evaluation": {"episodes": 2},
    "envs": ["rn_gym/Deploy-v1", "rn_gym/PTP-v1"],
    "methods": {
        "controllers": {"policy": "controllers"},
        "learner": {"algo": "ppo", "seeds": 5},
        "failing": {"algo": "ppo", "seeds": 2},
    },
}
# per env and method, each seed's episodes as (success, peak base deviation in deg)
EPISODES = {
    "rn_gym/Deploy-v1": {
        "controller:rns_deploy": [[(1, 0.1), (0, 0.1)]],
        "learner": [[(0, 1), (0, 1)], [(1, 1), (0, 1)], [(0, 1), (1, 1)], [(1, 1), (1, 1)], [(1, 1), (1, 1)]],
        "failing": [[(0, 1), (0, 1)], [(0, 1), (0, 1)]],
    },
    "rn_gym/PTP-v1": {
        "controller:three_phase": [[(1, 8.0), (1, 8.0)]],
        "controller:joint_interpolation": [[(1, 18.0), (1, 16.0)]],
        # no success: three_phase stays the best controller the figures below are counted against
        "controller:optimized_ptp": [[(0, 1.0), (0, 1.0)]],
        "learner": [
            [(1, 7.0), (0, 99.0)],
            [(1, 9.0), (1, 9.0)],
            [(1, 6.0), (1, 8.0)],
            [(0, 1.0), (0, 1.0)],
            [(1, 10.0), (1, 12.0)],
        ],
        "failing": [[(0, 1.0), (0, 1.0)], [(0, 1.0), (0, 1.0)]],
    },
}


def _summary(run_id: str, env_id: str, seed: int, episodes: list[tuple[int, float]]) -> dict[str, Any]:
    success = [float(s) for s, _ in episodes]
    peak = [float(p) for _, p in episodes]
    return {
        "run_id": run_id,
        "env_id": env_id,
        "seed": seed,
        "episodes": {"success_rate": success, "peak_base_deviation_deg": peak},
        "metrics": {
            "success_rate": {"mean": float(np.mean(success))},
            "peak_base_deviation_deg": {"mean": float(np.mean(peak))},
        },
        "env_steps": 1000,
        "cpu_s": 60.0,
    }


@pytest.fixture(scope="module")
def grid_and_summaries(tmp_path_factory: pytest.TempPathFactory) -> tuple[Grid, dict[str, dict[str, Any]]]:
    grid = load_grid(write_grid(tmp_path_factory.mktemp("grid"), GRID))
    summaries = {}
    for run in grid.runs:
        index = [r.run_id for r in grid.runs if (r.env_id, r.method) == (run.env_id, run.method)].index(run.run_id)
        summaries[run.run_id] = _summary(run.run_id, run.env_id, run.seed, EPISODES[run.env_id][run.method][index])
    return grid, summaries


@pytest.fixture(scope="module")
def results(
    grid_and_summaries: tuple[Grid, dict[str, dict[str, Any]]], tmp_path_factory: pytest.TempPathFactory
) -> dict[str, Any]:
    grid, summaries = grid_and_summaries
    return aggregate(grid, summaries, tmp_path_factory.mktemp("out"), "rn-gym benchmark grid.yaml")


def test_the_primary_score_is_success_or_the_peak_over_successful_episodes(
    grid_and_summaries: tuple[Grid, dict[str, dict[str, Any]]],
) -> None:
    _, summaries = grid_and_summaries
    ptp = [primary_score(s) for s in summaries.values() if s["run_id"].startswith("PTP-v1_learner")]
    assert ptp == [7.0, 9.0, 7.0, None, 11.0]  # seed 3 has no successful episode
    deploy = [primary_score(s) for s in summaries.values() if s["run_id"].startswith("Deploy-v1_learner")]
    assert deploy == [0.0, 0.5, 0.5, 1.0, 1.0]


def test_iqm_and_mean_with_intervals_containing_them(results: dict[str, Any]) -> None:
    """Deploy's learner scores 0, 0.5, 0.5, 1, 1 over its seeds: IQM (the middle three, a quarter
    trimmed from each end) 2/3, mean 0.6. On PTP the seed without a success is left out: 7, 7, 9,
    11 give IQM 8 (the middle two) and mean 8.5."""
    deploy = results["envs"]["rn_gym/Deploy-v1"]["methods"]["learner"]
    ptp = results["envs"]["rn_gym/PTP-v1"]["methods"]["learner"]
    for row, iqm, mean in ((deploy, 2 / 3, 0.6), (ptp, 8.0, 8.5)):
        assert row["iqm"]["mean"] == pytest.approx(iqm) and row["mean"]["mean"] == pytest.approx(mean)
        for key in ("iqm", "mean"):
            low, high = row[key]["ci95"]
            assert low <= row[key]["mean"] <= high and low < high
    assert ptp["runs_with_score"] == 4 and len(ptp["scores"]) == 5


def test_probability_of_improvement_over_the_best_controller(results: dict[str, Any]) -> None:
    """Deploy: against rns_deploy's 0.5, two seeds win and two tie: (2 + 2/2) / 5 = 0.6. PTP:
    three_phase (8 deg) is the best controller; 7, 7 win, 9, 11 lose, the seed without a success
    loses: 2/5. A method that never succeeds is never better."""
    deploy, ptp = results["envs"]["rn_gym/Deploy-v1"], results["envs"]["rn_gym/PTP-v1"]
    assert deploy["best_controller"] == "controller:rns_deploy" and ptp["best_controller"] == "controller:three_phase"
    assert deploy["methods"]["learner"]["probability_of_improvement"]["mean"] == pytest.approx(0.6)
    assert ptp["methods"]["learner"]["probability_of_improvement"]["mean"] == pytest.approx(0.4)
    for env in (deploy, ptp):
        poi = env["methods"]["learner"]["probability_of_improvement"]
        assert poi["ci95"][0] <= poi["mean"] <= poi["ci95"][1]
    assert ptp["methods"]["failing"]["probability_of_improvement"]["mean"] == 0.0
    assert "iqm" not in ptp["methods"]["failing"]
    assert ptp["methods"]["controller:joint_interpolation"]["probability_of_improvement"]["mean"] == 0.0


def test_the_intervals_are_the_same_whatever_numpy_s_global_generator_holds(
    grid_and_summaries: tuple[Grid, dict[str, dict[str, Any]]], tmp_path: Path
) -> None:
    """rliable draws its resamples from NumPy's global generator: the aggregates seed it, so a
    rerun gives the same intervals, and leave it as they found it."""
    envs = []
    for seed in (1, 2):
        np.random.seed(seed)
        before = np.random.get_state()[1].copy()
        envs.append(aggregate(*grid_and_summaries, tmp_path, "rn-gym benchmark")["envs"])
        assert np.array_equal(np.random.get_state()[1], before)
    assert envs[0] == envs[1]


def test_the_results_record_the_commit_of_the_code_wherever_the_command_runs(
    grid_and_summaries: tuple[Grid, dict[str, dict[str, Any]]], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The commit is rn-gym's, not that of the repository (or none) the command runs in."""
    repository = Path(__file__).resolve().parents[3]
    head = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True, cwd=repository)
    if head.returncode != 0:
        pytest.skip("rn-gym is not a git checkout here")
    subprocess.run(["git", "init", "-q", str(tmp_path)], check=True)
    monkeypatch.chdir(tmp_path)  # a repository without commits: `git rev-parse HEAD` fails in it
    assert aggregate(*grid_and_summaries, tmp_path, "rn-gym benchmark")["commit"] == head.stdout.strip()


def test_results_are_written_with_figures(results: dict[str, Any], tmp_path: Path) -> None:
    paths = write_results(results, tmp_path)
    assert {path.name for path in paths} == {"results.json", "results.md", "Deploy-v1.png", "PTP-v1.png"}
    assert json.loads((tmp_path / "results.json").read_text())["runs"]["finished"] == 18
    table = (tmp_path / "results.md").read_text()
    assert (
        "| learner | 5/5 (4 scored) |" in table
        and "| failing | 2/2 (0 scored) | 1,000 | - | - | 0.00 [0.00, 0.00] |" in table
    )


def test_the_readme_results_table_is_the_committed_benchmark() -> None:
    """The README's table is generated from the committed results.json of configs/benchmark.yaml:
    the grid's current runs (its config hash), and the summaries beside it."""
    results = json.loads((COMMITTED / "results.json").read_text())
    grid = load_grid("benchmark")
    assert results["config_hash"] == grid.config_hash
    finished = {run.run_id for run in grid.runs if (COMMITTED / f"{run.run_id}.json").is_file()}
    assert results["runs"]["finished"] == len(finished)
    assert set(results["runs"]["missing"]) == {run.run_id for run in grid.runs} - finished
    check_block("benchmark-results", results_table(results), page="docs/site/benchmark.md")


def test_the_committed_results_are_the_aggregate_of_the_committed_summaries() -> None:
    """results.json is not stale: aggregating the summaries beside it again gives its figures."""
    results = json.loads((COMMITTED / "results.json").read_text())
    grid = load_grid("benchmark")
    again = aggregate(grid, read_summaries(grid, COMMITTED), COMMITTED, results["command"])
    assert again["envs"] == results["envs"] and again["cpu_s"] == pytest.approx(results["cpu_s"])
