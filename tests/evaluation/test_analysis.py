"""The paper's reaction analysis (Figs. 3 and 4) holds for our robot; `rn-gym analyze` works."""

from __future__ import annotations

import itertools
import json
from pathlib import Path

import numpy as np

from rn_gym.cli import main
from rn_gym.control.reaction_null_space import FOLD_SPLIT, JointSplit, compensation_map
from rn_gym.evaluation.paper.analysis import analyze, markdown_summary
from rn_gym.physics.model import SpaceRobotModel
from tests.readme_blocks import check_block


def test_fig3_joints_1_and_2_react_most_and_the_wrist_little(model: SpaceRobotModel) -> None:
    norms = np.array(analyze(model).interference_norm_per_joint)
    assert set(np.argsort(-norms)[:2]) == {0, 1}
    assert np.all(norms[4:] <= norms.max() / 4)


def test_fig4_translational_moment_dominates(model: SpaceRobotModel) -> None:
    result = analyze(model)
    assert result.translational_norm >= 10 * result.rotational_norm


def test_recommended_partition_is_the_papers_and_compensates_with_the_least_motion(model: SpaceRobotModel) -> None:
    """The recommended dependent joints are those the controllers compensate with (the fold's
    joints 1-3), and cancelling the reaction of any of joints 4-7 with them takes less motion
    than with any other three joints whose M~wmD is regular (eq. 5: qdot_D = K qdot_I,
    K = -M~wmD^+ M~wmI; a near-singular M~wmD is damped, not a compensation)."""
    result = analyze(model)
    assert result.dependent_joints == [j + 1 for j in FOLD_SPLIT.dependent]
    assert sorted(result.dependent_joints + result.independent_joints) == list(range(1, 8))
    _, m_wm = model.interference_inertia(np.zeros(7))
    for independent in (3, 4, 5, 6):
        speeds = {}
        for dependent in itertools.combinations([j for j in range(7) if j != independent], 3):
            k, inverse = compensation_map(m_wm, JointSplit(independent=(independent,), dependent=dependent))
            if inverse.fallback is None:
                speeds[dependent] = float(np.linalg.norm(k))
        assert min(speeds, key=speeds.__getitem__) == FOLD_SPLIT.dependent, (independent, speeds)


def test_readme_shows_the_analysis(model: SpaceRobotModel) -> None:
    check_block("analyze", markdown_summary(analyze(model)), page="docs/site/paper.md")


def test_analyze_command_writes_table_json_and_plots(tmp_path: Path, capsys) -> None:
    assert main(["analyze", "--out", str(tmp_path)]) == 0
    printed = capsys.readouterr().out
    assert "Fig. 3" in printed and "Fig. 4" in printed
    record = json.loads((tmp_path / "analysis.json").read_text())
    assert (tmp_path / "analysis.md").read_text() == markdown_summary(analyze(SpaceRobotModel.default())) + "\n"
    assert len(record["interference_norm_per_joint"]) == 7
    assert record["translational_to_rotational"] > 10
    for name in ("fig3_interference_per_joint.png", "fig4_rotational_vs_translational.png"):
        assert (tmp_path / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
