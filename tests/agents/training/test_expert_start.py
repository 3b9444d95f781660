"""Expert-started RL (rn_gym.agents.training.expert_start): PPO, SAC and TD3 started from an imitation
run's policy, the critic warmed up first, and a replay buffer preloaded with demonstrations."""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import torch
import yaml
from stable_baselines3 import PPO, SAC, TD3

from rn_gym.agents.training.config import load_config
from rn_gym.agents.training.curve_figure import method_of
from rn_gym.agents.training.expert_start import actor_parameters, copy_ppo_actor, distill_actor, preload_demos
from rn_gym.agents.training.learning_curve import read_curve
from rn_gym.agents.training.train import train
from rn_gym.cli import main
from tests.cli.test_cli import assert_refused, run_cli

DEPLOY = "rn_gym/Deploy-v1"
SHORT = "env_kwargs:{max_base_deviation_deg: 0.02}"
NET = "policy_kwargs:{net_arch: [16]}"


@pytest.fixture(scope="module")
def bc_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A tiny behaviour-cloning run: one demonstration, a 16-unit actor."""
    runs = tmp_path_factory.mktemp("runs")
    assert (
        main(
            [
                "train",
                "--algo",
                "bc",
                "--env",
                DEPLOY,
                "--runs",
                str(runs),
                "-params",
                "n_demos:1",
                "epochs:2",
                NET,
                SHORT,
            ]
        )
        == 0
    )
    (run,) = runs.iterdir()
    return run


def _observations(env: gym.Env, n: int) -> np.ndarray:
    return np.stack([env.observation_space.sample() * 0.01 for _ in range(n)]).astype(np.float32)


def test_ppo_started_from_a_clone_acts_as_the_clone_with_small_noise(bc_run: Path) -> None:
    source = PPO.load(bc_run / "final_model.zip", device="cpu")
    with gym.make(DEPLOY) as env:
        target = PPO("MlpPolicy", env, policy_kwargs={"net_arch": [16]}, seed=3, device="cpu")
        obs = _observations(env, 32)
    before = target.predict(obs, deterministic=True)[0]
    copy_ppo_actor(source, target, -4.0)
    after = target.predict(obs, deterministic=True)[0]
    np.testing.assert_array_equal(after, source.predict(obs, deterministic=True)[0])
    assert not np.allclose(before, after)
    assert torch.all(target.policy.log_std == -4.0)


def test_an_actor_of_another_shape_is_refused(bc_run: Path) -> None:
    source = PPO.load(bc_run / "final_model.zip", device="cpu")
    with gym.make(DEPLOY) as env:
        target = PPO("MlpPolicy", env, policy_kwargs={"net_arch": [32]}, device="cpu")
    with pytest.raises(ValueError, match="give policy_kwargs the source's net_arch"):
        copy_ppo_actor(source, target, -3.0)


@pytest.mark.parametrize("cls", [SAC, TD3])
def test_a_squashed_actor_is_fitted_to_the_clone(bc_run: Path, cls: type[SAC] | type[TD3]) -> None:
    source = PPO.load(bc_run / "final_model.zip", device="cpu")
    with gym.make(DEPLOY, max_base_deviation_deg=0.02) as env:
        target = cls("MlpPolicy", env, policy_kwargs={"net_arch": [64]}, seed=0, device="cpu")
        obs = _observations(env, 64)
        error_before = np.mean((target.predict(obs, deterministic=True)[0] - source.predict(obs)[0]) ** 2)
        loss = distill_actor(source, target, env, 2, -4.0, seed=0)
    assert loss < 0.2 * error_before
    if cls is SAC:
        _, log_std, _ = target.actor.get_action_dist_params(torch.as_tensor(obs))
        assert torch.allclose(log_std, torch.full_like(log_std, -4.0))
    else:
        assert all(
            torch.equal(a, b) for a, b in zip(target.actor.parameters(), target.actor_target.parameters(), strict=True)
        )


def test_the_critic_warms_up_while_the_actor_holds_still(bc_run: Path, tmp_path: Path) -> None:
    overrides = {
        "init": str(bc_run),
        "critic_warmup_steps": 512,  # longer than the run: no update moves the actor
        "n_timesteps": 256,
        "n_envs": 1,
        "n_steps": 128,
        "batch_size": 64,
        "eval_freq": 256,
        "curve_freq": 256,
        "n_eval_episodes": 1,
        "policy_kwargs": {"net_arch": [16]},
        "env_kwargs": {"max_base_deviation_deg": 0.02},
    }
    run = train(load_config("ppo", DEPLOY, overrides), 0, tmp_path)
    source, final = PPO.load(bc_run / "final_model.zip", device="cpu"), PPO.load(run / "final_model.zip", device="cpu")
    source_actor = dict(source.policy.named_parameters())
    for name, value in final.policy.named_parameters():
        if name.startswith(("mlp_extractor.policy_net", "action_net")):
            assert torch.equal(value, source_actor[name]), name
        elif name.startswith(("mlp_extractor.value_net", "value_net")):
            assert not torch.equal(value, source_actor[name]), name
    assert all(p.requires_grad for p in actor_parameters(final))  # a reloaded model learns again
    spent = yaml.safe_load((run / "config.yaml").read_text())["init_env_steps"]
    assert spent == source.num_timesteps > 0  # the clone's demonstration steps
    points = read_curve(run / "curve.jsonl")
    assert [p["env_steps"] for p in points] == [spent, spent + 256]  # before the first update, then at the end
    assert method_of(yaml.safe_load((run / "config.yaml").read_text())) == "ppo (joint_velocity) from bc"


def test_demos_fill_the_replay_buffer_and_a_truncation_is_not_terminal(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    minari = pytest.importorskip("minari")
    from rn_gym.agents.datasets.minari_demos import record_demos

    monkeypatch.setenv("MINARI_DATASETS_PATH", str(tmp_path))
    dataset_id = "rn_gym/deploy/short-v0"
    record_demos(DEPLOY, None, 2, dataset_id, env_kwargs={"max_episode_steps": 30, "max_base_deviation_deg": 0.5})
    with gym.make(DEPLOY, max_episode_steps=30, max_base_deviation_deg=0.5) as env:
        model = SAC("MlpPolicy", env, buffer_size=1000, device="cpu")
        count = preload_demos(model, dataset_id, env)
    episodes = list(minari.load_dataset(dataset_id).iterate_episodes())
    assert count == model.replay_buffer.size() == sum(len(e.actions) for e in episodes) == 60
    buffer = model.replay_buffer
    np.testing.assert_allclose(buffer.actions[:30, 0], episodes[0].actions)
    ends = np.flatnonzero(buffer.dones[:count, 0])
    assert list(ends) == [29, 59] and np.all(buffer.timeouts[ends, 0])  # truncated: bootstrapped, not terminal


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--algo", "ppo", "--init", "{bc}"], "give policy_kwargs the source's net_arch"),
        (["--algo", "ppo", "--env", "rn_gym/Inspect-v1", "--init", "{bc}", "-params", NET], "acts on rn_gym/Deploy-v1"),
        (
            ["--algo", "ppo", "--init", "{bc}", "-params", NET, "env_kwargs:{action_mode: null_space}"],
            "acts in action_mode joint_velocity",
        ),
        (["--algo", "ppo", "--init", "{tmp}/nowhere"], "does not exist"),
        (["--algo", "ppo", "--demos", "rn_gym/deploy/x-v0"], "PPO has none"),
        (["--algo", "bc", "--init", "{bc}"], "--init, --demos and --config go with an RL run"),
        (["--algo", "ppo", "-params", "init_log_std:5"], "init_log_std must be"),
        (["--algo", "sac", "--demos", "rn_gym/deploy/none-v0"], "no dataset rn_gym/deploy/none-v0"),
        (["--algo", "ppo", "--config", "nowhere"], "no configs/nowhere.yaml; the configs are"),
    ],
)
def test_a_bad_start_is_one_line_and_leaves_no_folder(
    bc_run: Path,
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    argv: list[str],
    message: str,
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    pytest.importorskip("minari")
    monkeypatch.setenv("MINARI_DATASETS_PATH", str(tmp_path / "minari"))
    argv = [a.replace("{bc}", str(bc_run)).replace("{tmp}", str(tmp_path)) for a in argv]
    code, err = run_cli(["train", "--runs", str(tmp_path / "runs"), *argv], capsys)
    assert_refused(code, err, message)
    assert not (tmp_path / "runs").exists()


@pytest.mark.parametrize("env_id", ["rn_gym/Inspect-v1", DEPLOY, "rn_gym/PTP-v1"])
def test_the_fine_tune_and_residual_configs_resolve_on_every_env(env_id: str) -> None:
    finetune = load_config("ppo", env_id, config="ppo_finetune")
    assert finetune.critic_warmup_steps > 0 and finetune.algo_kwargs["policy_kwargs"] == {"net_arch": [256, 256]}
    residual = load_config("ppo", env_id, config="ppo_residual")
    assert residual.env_kwargs["action_mode"] == "residual" and residual.init is None
