"""Crashes leave something to go on from: ``rn-gym train`` killed with SIGKILL (out of memory,
a lost node) goes on with ``--resume`` from its last checkpoint, written on a step or time
budget for every algorithm, or starts again cleanly when it had saved none; a damaged model,
dataset or summary is named in one line; the benchmark runs a run whose summary does not parse
again."""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import time
import zipfile
from pathlib import Path

import gymnasium as gym
import pytest

from rn_gym.agents.benchmark.driver import benchmark, list_runs, runs_to_do
from rn_gym.agents.benchmark.grid import load_grid
from rn_gym.agents.benchmark.store import damaged_summaries, summary_path
from rn_gym.agents.datasets.aggregate import Dataset
from rn_gym.agents.training.run_folder import CHECKPOINTS, latest_model, saved_models, saved_timesteps
from rn_gym.agents.training.train import resume
from rn_gym.cli import main
from tests.agents.benchmark.test_benchmark_grid import GRID, write_grid
from tests.cli.test_cli import run_cli

TOTAL = 4096  # long enough (seconds) that the run cannot end before its first timed checkpoint
TRAIN = [
    *("train", "--algo", "ppo", "--env", "rn_gym/Inspect-v1", "--seed", "1", "--timesteps", str(TOTAL), "-params"),
    *("n_envs:1", "n_steps:64", "batch_size:64", "n_epochs:1", "eval_freq:100000", "n_eval_episodes:1"),
    *("checkpoint_freq:100000", "policy_kwargs:{net_arch: [8]}"),
]


def _killed_run(runs: Path, checkpoint_s: float, until: str) -> Path:
    """The folder of a real ``rn-gym train`` subprocess killed with SIGKILL once its folder holds
    a file matching ``until``."""
    command = [sys.executable, "-m", "rn_gym.cli", *TRAIN, f"checkpoint_s:{checkpoint_s}", "--runs", str(runs)]
    process = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 120
        while not list(runs.glob(f"*/{until}")):
            assert process.poll() is None, "train ended before it was killed"
            assert time.monotonic() < deadline, f"no {until} within 120 s"
            time.sleep(0.05)
        os.kill(process.pid, signal.SIGKILL)
    finally:
        process.kill()
        process.wait()
    (run_dir,) = runs.iterdir()
    return run_dir


def test_a_killed_ppo_run_goes_on_from_its_last_checkpoint(tmp_path: Path) -> None:
    run_dir = _killed_run(tmp_path, 0.5, f"{CHECKPOINTS}/ppo_*_steps.zip")
    assert not (run_dir / "final_model.zip").exists() and not (run_dir / "interrupted_model.zip").exists()
    checkpoint = latest_model(run_dir)  # every checkpoint there is whole: each one reads
    assert all(saved_timesteps(path) > 0 for path in saved_models(run_dir))
    resume(run_dir, command="rn-gym train --resume")
    assert saved_timesteps(run_dir / "final_model.zip") >= TOTAL
    assert (run_dir / "monitor" / "resume1").is_dir() and checkpoint.is_file()


def test_a_run_killed_before_its_first_checkpoint_starts_again_on_resume(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    run_dir = _killed_run(tmp_path, 3600.0, "command.txt")
    assert not saved_models(run_dir)
    assert main(["train", "--resume", str(run_dir)]) == 0
    assert "holds no model: training it again from its first step" in capsys.readouterr().err
    assert saved_timesteps(run_dir / "final_model.zip") >= TOTAL
    assert not (run_dir / "monitor" / "resume1").exists()  # a first segment, not a resumed one
    assert len((run_dir / "command.txt").read_text().splitlines()) == 2


def _damaged(path: Path) -> None:
    """``path``, a model zip, with its policy weights replaced by noise (its ``data`` still reads)."""
    with zipfile.ZipFile(path) as archive:
        members = {name: archive.read(name) for name in archive.namelist()}
    with zipfile.ZipFile(path, "w") as archive:
        for name, data in members.items():
            archive.writestr(name, b"noise" if name.endswith(".pth") else data)


@pytest.fixture(scope="module")
def short_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A finished run of 64 steps."""
    runs = tmp_path_factory.mktemp("runs")
    assert main([*TRAIN, "checkpoint_s:3600", "--timesteps", "64", "--runs", str(runs)]) == 0
    (run_dir,) = runs.iterdir()
    return run_dir


def _stopped_copy(run_dir: Path, tmp_path: Path) -> Path:
    """A copy of ``run_dir`` as if it had been interrupted: its model ``interrupted_model.zip``."""
    copy = Path(shutil.copytree(run_dir, tmp_path / run_dir.name))
    (copy / "final_model.zip").rename(copy / "interrupted_model.zip")
    return copy


def test_a_damaged_model_is_named_in_one_line(
    short_run: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    run_dir = _stopped_copy(short_run, tmp_path)
    _damaged(run_dir / "interrupted_model.zip")
    (run_dir / "best_model.zip").unlink()
    for argv in (["train", "--resume", str(run_dir), "--timesteps", "128"], ["evaluate", "--model", str(run_dir)]):
        status, err = run_cli(argv, capsys)
        assert status == 2 and len(err.strip().splitlines()) == 1
        assert "interrupted_model.zip cannot be loaded as a PPO model" in err


def test_damaged_evaluations_are_named_in_one_line(
    short_run: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    run_dir = _stopped_copy(short_run, tmp_path)
    evaluations = run_dir / "evaluations.npz"
    evaluations.write_bytes(evaluations.read_bytes()[:100])
    status, err = run_cli(["train", "--resume", str(run_dir), "--timesteps", "128"], capsys)
    assert status == 2 and len(err.strip().splitlines()) == 1
    assert "evaluations.npz is not the evaluations of a run" in err


@pytest.mark.parametrize("damage", [lambda b: b[: len(b) // 2], lambda b: b[:60] + b"x" * 20 + b[80:]])
def test_a_damaged_dataset_is_named(tmp_path: Path, damage) -> None:
    with gym.make("rn_gym/Inspect-v1") as env:
        dataset = Dataset()
        obs = env.observation_space.sample()[None].repeat(3, 0)
        dataset.add(obs, env.action_space.sample()[None].repeat(3, 0), 0)
        path = tmp_path / "dataset.npz"
        dataset.save(path)
        path.write_bytes(damage(path.read_bytes()))
        with pytest.raises(ValueError, match=r"dataset\.npz is not a dataset of an imitation run"):
            Dataset.load(path, env)


def test_a_summary_that_does_not_parse_is_run_again(tmp_path: Path) -> None:
    grid = load_grid(write_grid(tmp_path, GRID))
    out, runs = tmp_path / "out", tmp_path / "runs"
    out.mkdir()
    policy_runs = [run for run in grid.runs if run.kind == "policy"]
    for run in policy_runs:
        summary_path(out, run.run_id).write_text('{"run_id": "cut off')
    todo = {run.run_id for run in runs_to_do(grid, out, runs)}
    assert {run.run_id for run in policy_runs} <= todo
    assert f"to do  {policy_runs[0].run_id}" in list_runs(grid.source, out, runs).splitlines()
    assert damaged_summaries(grid, out) == [summary_path(out, run.run_id) for run in policy_runs]
    with pytest.raises(ValueError, match=r"\.json does not parse as a run summary"):
        benchmark(grid.source, out, runs, aggregate_only=True)
