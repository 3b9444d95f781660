"""The paper's reaction analysis (Figs. 3 and 4) holds for our robot; `rn-gym analyze` works."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from rn_gym.cli import main
from rn_gym.evaluation.analysis import analyze
from rn_gym.physics.model import SpaceRobotModel


def test_fig3_joints_1_and_2_react_most_and_the_wrist_little(model: SpaceRobotModel) -> None:
    norms = np.array(analyze(model).interference_norm_per_joint)
    assert set(np.argsort(-norms)[:2]) == {0, 1}
    assert np.all(norms[4:] <= norms.max() / 4)


def test_fig4_translational_moment_dominates(model: SpaceRobotModel) -> None:
    result = analyze(model)
    assert result.translational_norm >= 10 * result.rotational_norm


def test_recommended_partition_compensates_with_joints_1_and_2(model: SpaceRobotModel) -> None:
    result = analyze(model)
    assert {1, 2} <= set(result.dependent_joints)
    assert {5, 6, 7} <= set(result.independent_joints)
    assert sorted(result.dependent_joints + result.independent_joints) == list(range(1, 8))


def test_analyze_command_writes_table_json_and_plots(tmp_path: Path, capsys) -> None:
    assert main(["analyze", "--out", str(tmp_path)]) == 0
    printed = capsys.readouterr().out
    assert "Fig. 3" in printed and "Fig. 4" in printed
    record = json.loads((tmp_path / "analysis.json").read_text())
    assert len(record["interference_norm_per_joint"]) == 7
    assert record["translational_to_rotational"] > 10
    for name in ("fig3_interference_per_joint.png", "fig4_rotational_vs_translational.png"):
        assert (tmp_path / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
