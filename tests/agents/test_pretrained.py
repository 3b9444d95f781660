"""The shipped agents: loaded by name (the SB3 ones with stock SB3), from the source tree and from a built wheel."""

from __future__ import annotations

import os
import subprocess
import sys
import sysconfig
import zipfile
from pathlib import Path

import pytest
from stable_baselines3 import PPO

from rn_gym.agents.pretrained import (
    MODEL_FILE,
    load_pretrained,
    pretrained_file,
    pretrained_names,
    pretrained_path,
    resolve_model,
)
from rn_gym.cli import main
from rn_gym.evaluation.episodes import evaluate

ROOT = Path(__file__).resolve().parents[2]


def test_every_task_has_a_shipped_agent() -> None:
    assert {"inspect", "deploy", "ptp"} <= set(pretrained_names())


SB3_AGENTS = [name for name in pretrained_names() if pretrained_file(name).name == MODEL_FILE]


@pytest.mark.parametrize("name", SB3_AGENTS)
def test_a_shipped_sb3_agent_loads_with_stock_sb3_and_acts_on_its_own_env(name: str) -> None:
    agent = load_pretrained(name)
    assert agent.model is not None
    assert isinstance(PPO.load(pretrained_path(name), device="cpu"), PPO)  # no custom_objects
    assert "action_mode" in agent.env_kwargs
    with agent.make_env() as env:
        assert env.unwrapped.action_mode == agent.env_kwargs["action_mode"]
        assert env.observation_space.shape == agent.model.observation_space.shape
        result = evaluate(agent.policy(env), env, 1, seed=1_000_000)
    assert result.episodes[0].length >= 1
    with agent.make_env(model_error=0.2) as env:
        assert env.unwrapped.model_error == 0.2


def test_the_shipped_ptp_agent_is_the_plan_generator_and_the_three_phase_clone_keeps_a_name_of_its_own() -> None:
    """``pretrained:ptp`` plans nothing and acts on PTP through the same evaluator; it has no SB3
    model, so asking for one (``--init``, ``--model`` as a file) names the problem."""
    agent = load_pretrained("ptp")
    assert agent.model is None and agent.env_id == "rn_gym/PTP-v1"
    with agent.make_env() as env:
        result = evaluate(agent.policy(env), env, 1, seed=1_000_000)
    assert result.episodes[0].success and not result.episodes[0].collision
    assert result.episodes[0].peak_base_deviation_deg < 3.0  # the three_phase clone's is above 6
    with pytest.raises(ValueError, match="pretrained:ptp is a plan generator, not an SB3 model"):
        resolve_model("pretrained:ptp")
    assert load_pretrained("ptp-three-phase").model is not None


def test_an_rl_run_refuses_to_start_from_the_plan_generator(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.chdir(tmp_path)
    assert main(["train", "--algo", "ppo", "--env", "rn_gym/PTP-v1", "--init", "pretrained:ptp"]) == 2
    assert "pretrained:ptp is a plan generator, not an SB3 model" in capsys.readouterr().err
    assert not any(tmp_path.iterdir())  # no run folder begun


def test_evaluate_scores_a_shipped_agent_by_name(tmp_path: Path) -> None:
    out = tmp_path / "deploy"
    assert main(["evaluate", "--model", "pretrained:deploy", "--episodes", "1", "--out", str(out)]) == 0
    assert '"pretrained:deploy"' in (out / "metrics.json").read_text()


def test_an_unknown_shipped_agent_is_one_line(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["evaluate", "--model", "pretrained:walker"]) == 2
    assert "no shipped agent 'walker'" in capsys.readouterr().err


def test_a_wheel_installed_in_a_fresh_venv_carries_the_shipped_agents(tmp_path: Path) -> None:
    """Package data is easy to lose: build the wheel, install it alone in a new venv (the
    dependencies reached through a path file to this environment's site-packages, after the
    venv's own), load and run every agent from the installed copy."""
    pip_wheel = [sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q", "-w", str(tmp_path)]
    subprocess.run([*pip_wheel, str(ROOT)], check=True)
    (wheel,) = tmp_path.glob("rn_gym-*.whl")
    with zipfile.ZipFile(wheel) as archive:
        names = archive.namelist()
    for name in pretrained_names():
        assert f"rn_gym/agents/pretrained/{name}/{pretrained_file(name).name}" in names
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
    python = venv / "bin" / "python"
    site = subprocess.run(
        [python, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"], capture_output=True, text=True
    ).stdout.strip()
    dependencies = sysconfig.get_paths()["purelib"]  # a site dir: its own path files (pinocchio's) apply
    (Path(site) / "dependencies.pth").write_text(f"import site; site.addsitedir({dependencies!r})\n")
    alone = {key: value for key, value in os.environ.items() if key != "PYTHONPATH"}  # no source tree on the path
    subprocess.run([python, "-m", "pip", "install", "--no-deps", "--no-index", "-q", str(wheel)], check=True, env=alone)
    code = (
        "import rn_gym.agents.pretrained as p; assert p.__file__.startswith(%r), p.__file__; "
        "from rn_gym.evaluation.episodes import evaluate; print(sorted(p.pretrained_names())); "
        "[evaluate(a.policy(e), e, 1, seed=1_000_000) for a in map(p.load_pretrained, p.pretrained_names()) "
        "for e in [a.make_env()]]"
    )
    out = subprocess.run(
        [python, "-c", code % site], capture_output=True, text=True, check=True, env={"PATH": ""}, cwd=tmp_path
    ).stdout
    assert str(sorted(pretrained_names())) in out.splitlines()  # beside pybullet's own "argv[0]=" lines


def shipped_table(root: Path) -> str:
    """The README's table of the shipped agents and the analytic controllers on the same test
    episodes, from their committed evaluation files (the evaluator's summary,
    :meth:`~rn_gym.evaluation.episodes.Evaluation.summary`)."""
    import json

    rows = [
        "| policy | env | action mode | model_error | episodes | success | collision "
        "| peak base deviation (deg, mean) |",
        "|---|---|---|---|---|---|---|---|",
    ]
    files = [(f"`pretrained:{name}`", pretrained_file(name).parent / "evaluation.json") for name in pretrained_names()]
    files += [
        (f"`{path.stem.split('_', 1)[1]}` (analytic)", path)
        for path in sorted((root / "docs/results/test_episodes").glob("*.json"))
    ]
    for label, path in files:
        summary = json.loads(path.read_text())
        mode = summary["env_kwargs"].get("action_mode", "joint_velocity")
        rows.append(
            f"| {label} | {summary['env_id']} | {mode} | {summary['env_kwargs'].get('model_error', 0)} | "
            f"{summary['episodes']} from {summary['first_seed']} | "
            f"{summary['success_rate']:.0%} | {summary['collision_rate']:.0%} | "
            f"{summary['mean_peak_base_deviation_deg']:.2g} |"
        )
    return "\n".join(rows)


def test_readme_shows_the_shipped_agents_scores() -> None:
    from tests.readme_blocks import check_block

    check_block("pretrained", shipped_table(ROOT), page="docs/site/agents.md")
