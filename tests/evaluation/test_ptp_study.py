"""`rn-gym ptp-study`: its summaries and tables, the committed study of the test episodes and of
the planner's limits (the optimised PTP's acceptance), and the README blocks made from them."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest

from rn_gym.cli import main
from rn_gym.control.planning.ptp_planner import PlannerOptions
from rn_gym.evaluation.paper_bounds import OPTIMIZED_PTP_MAX_DEG, OPTIMIZED_TO_THREE_PHASE_MAX
from rn_gym.evaluation.ptp_study import (
    PLANNER,
    REFERENCE,
    episodes_summary,
    episodes_table,
    limits_cases,
    limits_table,
    plot_episodes,
)
from tests.readme_blocks import check_block

RESULTS = Path(__file__).resolve().parents[2] / "docs" / "results" / "optimized_ptp"
PTP_MEAN_MAX_DEG = 2.5  # the project's bound on the optimised PTP's mean peak over the test episodes
MIN_CLEARANCE_M = 0.015  # pybullet's clearance along every test episode


def _row(seed: int, controller: str, peak: float, cpu: float | str = "") -> dict:
    return {
        "seed": seed,
        "controller": controller,
        "success": True,
        "collision": False,
        "peak_base_deviation_deg": peak,
        "final_task_error_deg": 0.1,
        "min_clearance_m": 0.02,
        "predicted_peak_deg": peak if cpu != "" else "",
        "plan_cpu_s": cpu,
    }


def test_the_summary_pairs_each_episode_with_the_reference(tmp_path: Path) -> None:
    rows = [_row(1, REFERENCE, 8.0), _row(1, PLANNER, 2.0, 30.0), _row(2, REFERENCE, 4.0), _row(2, PLANNER, 2.0, 10.0)]
    summary = episodes_summary(rows)
    assert summary["episodes"] == 2
    assert summary["ratio_to_reference"] == {"mean": pytest.approx(0.375), "max": pytest.approx(0.5)}
    assert summary["plan_cpu_s"] == {PLANNER: {"median": 20.0, "mean": 20.0, "max": 30.0}}
    assert summary["controllers"][PLANNER]["mean_peak_deg"] == pytest.approx(2.0)
    assert "largest 0.500" in episodes_table(summary)
    assert [path.name for path in plot_episodes(rows, tmp_path)] == ["test_episodes.png"]


def test_a_learned_policy_is_measured_against_the_planner() -> None:
    rows = [_row(1, REFERENCE, 8.0), _row(1, PLANNER, 2.0, 30.0), _row(1, "generated_ptp", 2.4, 0.5)]
    summary = episodes_summary(rows)
    assert summary["learned_over_planner"] == {"generated_ptp": pytest.approx(1.2)}
    assert set(summary["plan_cpu_s"]) == {PLANNER, "generated_ptp"}
    table = episodes_table(summary)
    assert "`generated_ptp`'s mean peak over `optimized_ptp`'s: 1.200" in table
    assert "`generated_ptp`: CPU per plan, one core: median 0.5 s" in table


def test_the_limits_vary_margin_and_duration_and_drop_the_clearance_once() -> None:
    cases = limits_cases()
    assert [value for varied, value, _ in cases if varied == "margin_m"] == [0.005, 0.01, 0.015, 0.02, 0.025, 0.03]
    assert [value for varied, value, _ in cases if varied == "duration_s"] == [20.0, 30.0, 45.0]
    assert next(options for varied, _, options in cases if varied == "no_clearance")["clearance_weight"] == 0.0
    row = {
        "varied": "margin_m",
        "value": 0.01,
        "peak_base_deviation_deg": 1.0,
        "predicted_peak_deg": 0.9,
        "min_clearance_m": 0.008,
        "plan_cpu_s": 20.0,
    }
    assert "| margin_m | 1 cm | 1.000 | 0.900 | 0.80 | 20 |" in limits_table([row])


@pytest.mark.parametrize("flag", [["--jobs", "0"], ["--episodes", "0"], ["--options", "[1, 2]"]])
def test_a_bad_value_is_one_line_before_any_plan(
    flag: list[str], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    study = "plans" if flag[0] == "--options" else "episodes"
    assert main(["ptp-study", study, *flag, "--out", str(tmp_path / "out")]) == 2
    assert len(capsys.readouterr().err.strip().splitlines()) == 1
    assert not (tmp_path / "out").exists()


def _committed(name: str) -> list[dict[str, str]]:
    with (RESULTS / name).open() as file:
        return list(csv.DictReader(file))


def test_the_optimised_ptp_meets_its_bounds_on_every_test_episode() -> None:
    """The committed study of the 50 test episodes: success without contact on every one,
    pybullet's clearance kept, each peak at most 0.35 of three_phase's on the same episode."""
    rows = _committed("episodes/test_episodes.csv")
    planner = [row for row in rows if row["controller"] == PLANNER]
    reference = {row["seed"]: float(row["peak_base_deviation_deg"]) for row in rows if row["controller"] == REFERENCE}
    assert len(planner) == len(reference) == 50
    assert all(row["success"] == "True" and row["collision"] == "False" for row in planner)
    assert min(float(row["min_clearance_m"]) for row in planner) >= MIN_CLEARANCE_M
    ratios = [float(row["peak_base_deviation_deg"]) / reference[row["seed"]] for row in planner]
    assert max(ratios) <= OPTIMIZED_TO_THREE_PHASE_MAX
    assert np.mean([float(row["peak_base_deviation_deg"]) for row in planner]) <= PTP_MEAN_MAX_DEG
    summary = json.loads((RESULTS / "episodes" / "test_episodes.json").read_text())
    assert summary["ratio_to_reference"]["max"] == pytest.approx(max(ratios))
    check_block(
        "optimized-ptp-episodes",
        (RESULTS / "episodes" / "test_episodes.md").read_text(),
        page="docs/site/beyond-the-paper.md",
    )


def test_the_committed_limits_study_is_shown() -> None:
    rows = _committed("limits/limits.csv")
    margin = PlannerOptions().margin
    default = next(row for row in rows if row["varied"] == "margin_m" and float(row["value"]) == margin)
    assert float(default["peak_base_deviation_deg"]) <= OPTIMIZED_PTP_MAX_DEG
    bound = next(row for row in rows if row["varied"] == "no_clearance")
    assert float(bound["predicted_peak_deg"]) < float(default["predicted_peak_deg"])
    check_block(
        "optimized-ptp-limits", (RESULTS / "limits" / "limits.md").read_text(), page="docs/site/beyond-the-paper.md"
    )


def test_the_committed_model_error_study_is_shown() -> None:
    """Under model error the planner still plans on the nominal model: its summary is shown as
    measured, beside three_phase's, with no bound of its own."""
    summary = json.loads((RESULTS / "model_error_0.2" / "episodes" / "test_episodes.json").read_text())
    assert summary["env_kwargs"] == {"model_error": 0.2} and summary["episodes"] == 50
    check_block(
        "optimized-ptp-model-error",
        (RESULTS / "model_error_0.2" / "episodes" / "test_episodes.md").read_text(),
        page="docs/site/beyond-the-paper.md",
    )
