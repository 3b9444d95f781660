"""The shipped agents: loaded by name with stock SB3, from the source tree and from a built wheel."""

from __future__ import annotations

import subprocess
import sys
import zipfile
from pathlib import Path

import pytest
from stable_baselines3 import PPO

from rn_gym.agents.pretrained import load_pretrained, pretrained_names, pretrained_path
from rn_gym.cli import main
from rn_gym.evaluation.episodes import evaluate

ROOT = Path(__file__).resolve().parents[1]


def test_every_task_has_a_shipped_agent() -> None:
    assert {"inspect", "deploy", "ptp"} <= set(pretrained_names())


@pytest.mark.parametrize("name", pretrained_names())
def test_a_shipped_agent_loads_with_stock_sb3_and_acts_on_its_own_env(name: str) -> None:
    agent = load_pretrained(name)
    assert isinstance(PPO.load(pretrained_path(name), device="cpu"), PPO)  # no custom_objects
    assert "action_mode" in agent.env_kwargs
    with agent.make_env() as env:
        assert env.unwrapped.action_mode == agent.env_kwargs["action_mode"]
        assert env.observation_space.shape == agent.model.observation_space.shape
        result = evaluate(agent.model, env, 1, seed=1_000_000)
    assert result.episodes[0].length >= 1
    with agent.make_env(model_error=0.2) as env:
        assert env.unwrapped.model_error == 0.2


def test_evaluate_scores_a_shipped_agent_by_name(tmp_path: Path) -> None:
    out = tmp_path / "deploy.json"
    assert main(["evaluate", "--model", "pretrained:deploy", "--episodes", "1", "--out", str(out)]) == 0
    assert '"pretrained:deploy"' in out.read_text()


def test_an_unknown_shipped_agent_is_one_line(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["evaluate", "--model", "pretrained:walker"]) == 2
    assert "no shipped agent 'walker'" in capsys.readouterr().err


def test_a_built_wheel_carries_the_shipped_agents_and_loads_them(tmp_path: Path) -> None:
    """Package data is easy to lose: build the wheel, unpack it, load every agent from there."""
    subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "wheel",
            "--no-deps",
            "--no-build-isolation",
            "-q",
            "-w",
            str(tmp_path),
            str(ROOT),
        ],
        check=True,
    )
    (wheel,) = tmp_path.glob("rn_gym-*.whl")
    with zipfile.ZipFile(wheel) as archive:
        names = archive.namelist()
        archive.extractall(tmp_path / "site")
    for name in pretrained_names():
        assert f"rn_gym/agents/pretrained/{name}/model.zip" in names
    code = (
        "import rn_gym.agents.pretrained as p; assert p.__file__.startswith(%r), p.__file__; "
        "print(sorted(p.pretrained_names())); [p.load_pretrained(n) for n in p.pretrained_names()]"
    )
    out = subprocess.run(
        [sys.executable, "-c", code % str(tmp_path / "site")],
        capture_output=True,
        text=True,
        check=True,
        env={"PYTHONPATH": str(tmp_path / "site"), "PATH": ""},
        cwd=tmp_path,
    ).stdout
    assert out.strip() == str(sorted(pretrained_names()))


def shipped_table(root: Path) -> str:
    """The README's table of the shipped agents and the analytic controllers on the same test
    episodes, from the evaluation files of ``rn-gym evaluate``."""
    import json

    rows = [
        "| policy | env | action mode | episodes | success | collision | peak base deviation (deg, mean) |",
        "|---|---|---|---|---|---|---|",
    ]
    files = [(f"`pretrained:{name}`", pretrained_path(name).parent / "evaluation.json") for name in pretrained_names()]
    files += [
        (f"`{path.stem.split('_', 1)[1]}` (analytic)", path)
        for path in sorted((root / "docs/results/test_episodes").glob("*.json"))
    ]
    for label, path in files:
        summary = json.loads(path.read_text())
        mode = summary["env_kwargs"].get("action_mode", "joint_velocity")
        rows.append(
            f"| {label} | {summary['env_id']} | {mode} | {summary['episodes']} from {summary['first_seed']} | "
            f"{summary['success_rate']:.0%} | {summary['collision_rate']:.0%} | "
            f"{summary['mean_peak_base_deviation_deg']:.2g} |"
        )
    return "\n".join(rows)


def test_readme_shows_the_shipped_agents_scores() -> None:
    from tests.readme_blocks import check_block

    check_block("pretrained", shipped_table(ROOT))
