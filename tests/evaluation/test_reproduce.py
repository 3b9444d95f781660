"""`rn-gym reproduce --out DIR`: files and the metrics.json layout.

Its runtime (under 2 minutes on one core) is printed by the command itself, not asserted here.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from rn_gym.cli import main

COMMON = {"peak_base_deviation_deg", "peak_base_deviation_deg_xyz", "final_task_error_deg", "min_clearance_m"}
LAYOUT = {
    "inspect": {
        "conventional": COMMON | {"wrist_displacement_m"},
        "extended_jacobian": COMMON | {"wrist_displacement_m"},
        "rns_inspection": COMMON | {"wrist_displacement_m"},
    },
    "deploy": {"rns_deploy": COMMON | {"tool_distance_gain_m", "min_singular_value"}},
    "ptp": {
        "joint_interpolation": COMMON,
        "three_phase": COMMON | {"phase_base_change_deg"},
        "optimized_ptp": COMMON,
    },
}
FIGURES = (
    "fig6_inspect_reactionless.png",
    "fig7_inspect_conventional.png",
    "fig8_deploy_snapshots.png",
    "fig10_ptp_base_attitude.png",
    "fig11_ptp_peak_per_axis.png",
    "ptp_joint_paths.png",
)


@pytest.fixture(scope="module")
def reproduced(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("reproduce")
    assert main(["reproduce", "--out", str(out)]) == 0
    return out


def test_metrics_json_layout(reproduced: Path) -> None:
    metrics = json.loads((reproduced / "metrics.json").read_text())
    assert {s: {c: set(m) for c, m in by_c.items()} for s, by_c in metrics.items()} == LAYOUT
    for by_controller in metrics.values():
        for values in by_controller.values():
            assert len(values["peak_base_deviation_deg_xyz"]) == 3
            assert np.all(np.isfinite(values["peak_base_deviation_deg_xyz"]))
            total, per_axis = values["peak_base_deviation_deg"], values["peak_base_deviation_deg_xyz"]
            assert max(per_axis) <= total + 1e-12 <= np.linalg.norm(per_axis) + 1e-9
    assert len(metrics["ptp"]["three_phase"]["phase_base_change_deg"]) == 3
    assert metrics["deploy"]["rns_deploy"]["final_task_error_deg"] is None  # deployment has no goal


def test_results_table_lists_every_metric(reproduced: Path) -> None:
    table = (reproduced / "results.md").read_text()
    for scenario, by_controller in LAYOUT.items():
        for controller, names in by_controller.items():
            for name in names:
                assert f"| {scenario} | {controller} | {name} |" in table
    assert "about 0.15" in table  # the paper's value sits next to ours


def test_figures_written(reproduced: Path) -> None:
    for name in FIGURES:
        path = reproduced / name
        assert path.stat().st_size > 10_000, name
