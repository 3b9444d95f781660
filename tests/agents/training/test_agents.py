"""Training and evaluating learned agents from the command line (rn_gym.agents)."""

from __future__ import annotations

import io
import json
import signal
from pathlib import Path

import numpy as np
import pytest
import yaml
from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

from rn_gym.agents.scoring.evaluate import evaluate_policy_on, load_agent
from rn_gym.agents.signals import handled
from rn_gym.agents.training import train as train_module
from rn_gym.agents.training.config import load_config, parse_overrides
from rn_gym.agents.training.run_folder import saved_timesteps, write_whole
from rn_gym.agents.training.train import train
from rn_gym.cli import main

TINY = {
    "n_timesteps": 256,
    "n_envs": 2,
    "n_steps": 64,
    "batch_size": 32,
    "n_epochs": 1,
    "eval_freq": 128,
    "n_eval_episodes": 1,
    "checkpoint_freq": 128,
}


def test_config_layers_default_env_and_overrides() -> None:
    config = load_config("ppo", "rn_gym/PTP-v1", parse_overrides(["n_steps:64", "policy_kwargs:{net_arch: [8]}"]))
    assert config.algo_kwargs["gamma"] == 0.995  # the env's own entry
    assert config.algo_kwargs["n_steps"] == 64  # the override
    assert config.algo_kwargs["policy_kwargs"] == {"net_arch": [8]}
    assert config.algo_kwargs["learning_rate"] == 3.0e-4  # the default
    assert "n_timesteps" not in config.algo_kwargs and config.n_timesteps == 300000


def test_an_exponent_without_a_dot_is_a_number() -> None:
    """YAML 1.1 (PyYAML's) reads ``3e-4`` as a string, which SB3 would refuse only once the model
    is built; rn-gym reads YAML 1.2's floats."""
    config = load_config("ppo", "rn_gym/PTP-v1", parse_overrides(["learning_rate:3e-4", "ent_coef:1E-2"]))
    assert config.algo_kwargs["learning_rate"] == 3e-4 and config.algo_kwargs["ent_coef"] == 0.01


@pytest.mark.parametrize("algo", ["sac", "td3"])
def test_a_replay_buffer_is_no_larger_than_the_run(algo: str) -> None:
    config = load_config(algo, "rn_gym/PTP-v1", {"n_timesteps": 2_000, "learning_starts": 100, "n_envs": 1})
    model = train_module._new_model(config, seed=0, verbose=0)
    try:
        assert model.replay_buffer is not None and model.replay_buffer.buffer_size == 2_000
        assert config.algo_kwargs.get("buffer_size") != 2_000  # the configuration is left as it was
    finally:
        model.get_env().close()


@pytest.mark.parametrize(
    "call, match",
    [
        (lambda: load_config("a2c", "rn_gym/PTP-v1"), "unknown algorithm"),
        (lambda: load_config("ppo", "CartPole-v1"), "no entry"),
        (lambda: load_config("ppo", "rn_gym/PTP-v1", {"n_timesteps": 0}), "n_timesteps"),
        (lambda: parse_overrides(["n_steps=64"]), "key:value"),
        (lambda: load_config("ppo", "rn_gym/PTP-v1", {"learning_rat": 1e-3}), "did you mean learning_rate"),
        (lambda: load_config("sac", "rn_gym/PTP-v1", {"n_timesteps": 100}), "learning_starts"),
    ],
)
def test_bad_configuration_is_refused(call, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        call()


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    config = load_config("ppo", "rn_gym/Deploy-v1", TINY)
    return train(config, seed=3, root=tmp_path_factory.mktemp("runs"))


def test_a_run_folder_holds_config_monitors_evaluations_models_and_tensorboard_logs(tiny_run: Path) -> None:
    record = yaml.safe_load((tiny_run / "config.yaml").read_text())
    assert record["seed"] == 3 and record["algo"] == "ppo" and record["algo_kwargs"]["n_steps"] == 64
    assert len(list((tiny_run / "monitor").glob("*.monitor.csv"))) == 2
    assert len((tiny_run / "command.txt").read_text().splitlines()) == 1
    (events,) = (tiny_run / "tb").rglob("events.out.tfevents.*")
    accumulator = EventAccumulator(str(events))
    accumulator.Reload()
    assert {"rollout/peak_base_deviation_deg", "rollout/success_rate"} <= set(accumulator.Tags()["scalars"])
    evaluations = np.load(tiny_run / "evaluations.npz")
    assert list(evaluations["timesteps"]) == [128, 256]
    assert evaluations["successes"].shape == (2, 1)
    for name in ("best_model.zip", "final_model.zip", "checkpoints/ppo_256_steps.zip"):
        assert (tiny_run / name).is_file()


def test_a_trained_agent_is_scored_by_the_common_evaluator(tiny_run: Path) -> None:
    agent = load_agent(tiny_run)
    assert agent.path == tiny_run / "best_model.zip" and agent.env_id == "rn_gym/Deploy-v1"
    result = evaluate_policy_on(agent.model, agent.env_id, n_episodes=2, seed=11, env_kwargs=agent.env_kwargs)
    assert [e.seed for e in result.episodes] == [11, 12]
    assert all(e.length >= 1 for e in result.episodes)


def test_an_interrupted_run_keeps_its_model(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    def interrupt(self: train_module.ProgressBar) -> bool:
        if self.num_timesteps >= 64:
            raise KeyboardInterrupt
        return True

    monkeypatch.setattr(train_module.ProgressBar, "_on_step", interrupt)
    with pytest.raises(KeyboardInterrupt):
        train(load_config("ppo", "rn_gym/Deploy-v1", TINY), seed=0, root=tmp_path)
    (run_dir,) = tmp_path.iterdir()
    assert (run_dir / "interrupted_model.zip").is_file()
    assert not (run_dir / "final_model.zip").exists()


def test_a_second_ctrl_c_while_the_interrupted_model_is_saved_does_not_cut_it(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A Ctrl-C pressed again (or Ray's cancellation repeated) while the model is written is
    raised once the file is whole: the run keeps a model it can go on from."""
    from stable_baselines3 import PPO

    def interrupt(self: train_module.ProgressBar) -> bool:
        if self.num_timesteps >= 64:
            raise KeyboardInterrupt
        return True

    save = PPO.save

    def interrupted_save(self: PPO, path: object, *args: object, **kwargs: object) -> None:
        signal.raise_signal(signal.SIGINT)  # the second Ctrl-C, as the saving starts
        save(self, path, *args, **kwargs)

    monkeypatch.setattr(train_module.ProgressBar, "_on_step", interrupt)
    monkeypatch.setattr(PPO, "save", interrupted_save)
    # Python's own handler: a test run in the background inherits SIGINT ignored
    with handled(signal.SIGINT, signal.default_int_handler), pytest.raises(KeyboardInterrupt):
        train(load_config("ppo", "rn_gym/Deploy-v1", TINY), seed=0, root=tmp_path)
    (run_dir,) = tmp_path.iterdir()
    assert saved_timesteps(run_dir / "interrupted_model.zip") >= 64
    assert not list(run_dir.glob("*.partial*"))


def test_a_file_written_whole_keeps_the_old_one_when_writing_fails(tmp_path: Path) -> None:
    path = tmp_path / "final_model.zip"
    path.write_bytes(b"old")

    def failing(buffer: io.BytesIO) -> None:
        buffer.write(b"half of a new one")
        raise OSError("disk full")

    with pytest.raises(OSError, match="disk full"):
        write_whole(path, failing)
    assert path.read_bytes() == b"old" and [p.name for p in tmp_path.iterdir()] == ["final_model.zip"]
    write_whole(path, lambda buffer: buffer.write(b"new"))
    assert path.read_bytes() == b"new"


def test_evaluate_command_scores_an_analytic_controller(tmp_path: Path) -> None:
    argv = ["--env", "rn_gym/Deploy-v1", "--controller", "rns_deploy", "--episodes", "1", "--scenario", "paper"]
    assert main(["evaluate", *argv, "--out", str(tmp_path)]) == 0
    scored = json.loads((tmp_path / "metrics.json").read_text())["controller:rns_deploy"]  # --policy's name
    assert scored["success_rate"]["mean"] == 1.0
    assert scored["peak_base_deviation_deg"]["ci95"][1] <= 0.005


def test_evaluate_command_needs_exactly_one_policy() -> None:
    assert main(["evaluate", "--env", "rn_gym/Deploy-v1"]) == 2


def test_runs_started_in_the_same_second_get_their_own_folders(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from rn_gym.agents.training import run_folder

    monkeypatch.setattr(run_folder.time, "strftime", lambda _: "20261214-080000")
    config = load_config("ppo", "rn_gym/Deploy-v1")
    folders = [run_folder.new_run_dir(tmp_path, config.env_id, config.algo, 0) for _ in range(3)]
    assert [f.name for f in folders] == [
        "Deploy-v1_ppo_seed0_20261214-080000",
        "Deploy-v1_ppo_seed0_20261214-080000-2",
        "Deploy-v1_ppo_seed0_20261214-080000-3",
    ]
    assert all(f.is_dir() and not any(f.iterdir()) for f in folders)
