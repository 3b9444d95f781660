"""The model-error comparison (rn_gym.agents.scoring.model_error_comparison): controllers feedforward and
through the held null_space mode, and the shipped agents, on the same perturbed episodes."""

from __future__ import annotations

import numpy as np
import pytest

from rn_gym.agents.scoring.model_error_comparison import FEEDFORWARD, HELD, compare_under_model_error, comparison_table

DEPLOY = "rn_gym/Deploy-v1"


@pytest.fixture(scope="module")
def rows() -> list[dict]:
    return compare_under_model_error(0.2, 3, seed=1_000_000, env_ids=(DEPLOY,))


def test_each_controller_runs_both_ways_and_each_agent_on_its_own_mode(rows: list[dict]) -> None:
    runs = [(r["policy"], r["how"]) for r in rows]
    assert runs == [("rns_deploy", FEEDFORWARD), ("rns_deploy", HELD), ("pretrained:deploy", "learned (null_space)")]
    assert all(len(r["peak_base_deviation_deg_per_episode"]) == 3 and r["model_error"] == 0.2 for r in rows)


def test_the_paired_difference_is_taken_episode_by_episode_against_the_expert_feedforward(rows: list[dict]) -> None:
    expert, *others = rows
    assert "peak_minus_expert_feedforward_deg" not in expert
    reference = np.array(expert["peak_base_deviation_deg_per_episode"])
    for row in others:
        difference = row["peak_minus_expert_feedforward_deg"]
        assert difference["mean"] == pytest.approx(np.mean(row["peak_base_deviation_deg_per_episode"] - reference))
        low, high = difference["ci95"]
        assert low <= difference["mean"] <= high
    learned = rows[2]["peak_minus_expert_held_deg"]
    held_peaks = np.array(rows[1]["peak_base_deviation_deg_per_episode"])
    assert learned["mean"] == pytest.approx(np.mean(rows[2]["peak_base_deviation_deg_per_episode"] - held_peaks))
    assert "peak_minus_expert_held_deg" not in rows[1]  # only the agents get the second comparison
    held = rows[1]["peak_base_deviation_deg"]["mean"]
    assert held < 0.2 * expert["peak_base_deviation_deg"]["mean"]  # the mode's momentum feedback


def test_the_table_marks_the_reference_and_gives_every_interval(rows: list[dict]) -> None:
    table = comparison_table(rows).splitlines()
    assert len(table) == 2 + len(rows)
    assert "(reference)" in table[2] and table[3].count("[") == 3
