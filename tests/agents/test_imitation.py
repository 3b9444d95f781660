"""Imitation of the analytic experts (rn_gym.agents.imitation): behaviour cloning and DAgger into
stock SB3 policies, on tiny budgets."""

from __future__ import annotations

import copy
import itertools
import json
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import torch
import yaml
from stable_baselines3 import PPO

from rn_gym.agents.algos import IMITATION
from rn_gym.agents.datasets.aggregate import DATASET, Dataset, collect_episode
from rn_gym.agents.imitation.config import load_imitation_config
from rn_gym.agents.imitation.regression import Normalization, actor_mean, bc_loss, fit_actor, fold_normalization
from rn_gym.agents.training.config import load_config, run_identity
from rn_gym.cli import main
from rn_gym.evaluation.episodes import TRAINING_POOL_SEED
from rn_gym.evaluation.rollout import ExpertMixture
from rn_gym.policies import ControllerPolicy
from tests.cli.test_cli import run_cli

DEPLOY = "rn_gym/Deploy-v1"
# episodes end at 0.02 deg of base deviation: the untrained clone's episodes stay a few steps long
SHORT = "env_kwargs:{max_base_deviation_deg: 0.02}"
TINY = [
    "-params",
    "n_demos:1",
    "n_rounds:1",
    "episodes_per_round:1",
    "epochs:2",
    "policy_kwargs:{net_arch: [16]}",
    SHORT,
]


@pytest.fixture(scope="module")
def dagger_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    runs = tmp_path_factory.mktemp("runs")
    assert main(["train", "--algo", "dagger", "--env", DEPLOY, "--runs", str(runs), "--seed", "1", *TINY]) == 0
    (run,) = runs.iterdir()
    return run


def test_a_dagger_run_folder_records_its_configuration_curve_and_data(dagger_run: Path) -> None:
    record = yaml.safe_load((dagger_run / "config.yaml").read_text())
    assert record["algo"] == "dagger" and record["expert"] == "rns_deploy" and record["seed"] == 1
    assert record["n_rounds"] == 1 and record["env_kwargs"] == {"max_base_deviation_deg": 0.02}
    assert "stable-baselines3" in record["versions"]
    assert (dagger_run / "command.txt").read_text().startswith("rn-gym train --algo dagger")
    points = [json.loads(line) for line in (dagger_run / "curve.jsonl").read_text().splitlines()]
    assert [p["round"] for p in points] == [0, 1]
    assert 0 < points[0]["env_steps"] < points[1]["env_steps"]
    assert all(p["expert_queries"] == p["env_steps"] > 0 for p in points)
    with np.load(dagger_run / DATASET) as data:
        assert len(data["observations"]) == len(data["actions"]) == points[-1]["env_steps"]
        assert data["episode_starts"].sum() == 2 and list(np.unique(data["rounds"])) == [0, 1]
        assert np.all(np.abs(data["actions"]) <= 1.0)


def test_the_run_s_episodes_are_kept_as_a_minari_dataset(dagger_run: Path) -> None:
    minari = pytest.importorskip("minari")
    dataset_id = (dagger_run / "minari_dataset.txt").read_text().strip()
    assert dataset_id == f"rn_gym/deploy/{dagger_run.name}-v0"
    dataset = minari.load_dataset(dataset_id)
    episodes = list(dataset.iterate_episodes())
    assert len(episodes) == 2  # the demonstration and the round's rollout
    with np.load(dagger_run / DATASET) as data:
        np.testing.assert_array_equal(np.concatenate([e.observations[:-1] for e in episodes]), data["observations"])
        np.testing.assert_array_equal(
            np.concatenate([e.infos["expert_action"][:-1] for e in episodes]), data["actions"]
        )
    assert dataset.spec.env_spec.kwargs == {"max_base_deviation_deg": 0.02}


def test_the_final_model_is_a_stock_ppo_zip_scored_by_evaluate(
    dagger_run: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    for name in ("final_model.zip", "best_model.zip"):
        model = PPO.load(dagger_run / name, device="cpu")
        assert torch.allclose(model.policy.log_std, torch.full_like(model.policy.log_std, -3.0))
    assert model.num_timesteps > 0  # the env steps it was trained on
    out = tmp_path / "score"
    argv = ["evaluate", "--model", str(dagger_run), "--episodes", "1", "--out", str(out)]  # its best_model.zip
    assert main(argv) == 0
    assert f"{dagger_run / 'best_model.zip'}, trained on {DEPLOY}" in capsys.readouterr().out
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics[str(dagger_run)]["episode_length"]["mean"] >= 1


def test_the_bc_loss_decreases_on_a_fixed_batch() -> None:
    with gym.make(DEPLOY) as env:
        model = PPO("MlpPolicy", env, policy_kwargs={"net_arch": [32]}, seed=0, device="cpu")
        rng = np.random.default_rng(0)
        observations = rng.uniform(-1, 1, (64, *env.observation_space.shape)).astype(np.float32)
        actions = rng.uniform(-1, 1, (64, *env.action_space.shape)).astype(np.float32)
    before = bc_loss(model.policy, torch.as_tensor(observations), torch.as_tensor(actions)).item()
    optimizer = torch.optim.Adam(model.policy.parameters(), lr=1e-2)
    losses = fit_actor(model.policy, optimizer, observations, actions, 50, 64, 50, rng)
    after = bc_loss(model.policy, torch.as_tensor(observations), torch.as_tensor(actions)).item()
    assert len(losses) == 50 and after < 0.5 * before


def test_the_expert_is_asked_at_every_step_of_a_learner_rollout() -> None:
    with gym.make(DEPLOY, max_base_deviation_deg=0.02) as env:
        expert = ControllerPolicy.for_env("rns_deploy", env)

        class Still:
            def predict(self, obs: np.ndarray, state: object = None, episode_start: object = None, deterministic=True):
                return np.zeros(env.action_space.shape, np.float32), state

        rng = np.random.default_rng(0)
        record = collect_episode(env, ExpertMixture(expert, Still(), 0.0, rng=rng), seed=5)
        observations, labels = record.labelled()
        replay = [expert.predict(obs)[0] for obs in observations]  # a fresh episode: the same labels
    assert len(record.observations) == len(record.expert_actions) == len(record.actions) + 1
    assert not np.any(record.actions)  # the learner acted throughout
    assert len(observations) == len(labels) >= 1
    assert np.allclose(labels, replay) and np.any(labels != 0)


def test_a_dataset_round_trips_and_starts_a_bc_run(dagger_run: Path, tmp_path: Path) -> None:
    with gym.make(DEPLOY) as env:
        data = Dataset.load(dagger_run / DATASET, env)
    data.save(tmp_path / DATASET)
    with np.load(dagger_run / DATASET) as saved, np.load(tmp_path / DATASET) as again:
        assert all(np.array_equal(saved[key], again[key]) for key in saved.files)
    argv = ["train", "--algo", "bc", "--env", DEPLOY, "--runs", str(tmp_path / "runs"), "--dataset", str(dagger_run)]
    assert main([*argv, "-params", "n_demos:0", "epochs:1", "policy_kwargs:{net_arch: [16]}", SHORT]) == 0
    (run,) = (tmp_path / "runs").iterdir()
    (point,) = [json.loads(line) for line in (run / "curve.jsonl").read_text().splitlines()]
    assert point["env_steps"] == point["samples"] == len(data)


@pytest.mark.parametrize(
    ("argv", "word"),
    [
        (["--algo", "dagger", "--env", "rn_gym/Inspect-v1", "--expert", "rns_deploy"], "serves the deploy task"),
        (["--algo", "bc", "-params", "n_rounds:3"], "unknown hyperparameter 'n_rounds' for bc"),
        (["--algo", "dagger", "-params", "n_demo:3"], "did you mean n_demos"),
        (["--algo", "dagger", "-params", "beta0:2"], "beta0"),
        (["--algo", "dagger", "--timesteps", "100"], "--timesteps"),
        (["--algo", "ppo", "--expert", "rns_deploy"], "--expert"),
        (["--algo", "bc", "-params", "n_demos:0"], "nothing to imitate"),
        (["--algo", "bc", "-params", "env_kwargs:{action_mode: residual}"], "residual"),
        (["--algo", "bc", "--dataset", "{tmp}/nowhere.npz"], "nowhere.npz"),
        (
            ["--algo", "dagger", "--env", "rn_gym/PTP-v1", "-params", "expert_options:{speed: 2}"],
            "refused expert_options",
        ),
    ],
)
def test_a_mistake_is_one_line_and_leaves_no_folder(
    argv: list[str], word: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    runs = tmp_path / "runs"
    argv = ["train", "--runs", str(runs), *(a.replace("{tmp}", str(tmp_path)) for a in argv)]
    code, err = run_cli(argv, capsys)
    assert code == 2
    (line,) = err.strip().splitlines()
    assert line.startswith("rn-gym train: error: ") and word in line
    assert not runs.exists()


def test_an_imitation_run_is_not_resumed(dagger_run: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code, err = run_cli(["train", "--resume", str(dagger_run)], capsys)
    assert code == 2 and "cannot be resumed" in err


def test_the_default_expert_is_the_tasks() -> None:
    assert load_imitation_config("dagger", "rn_gym/PTP-v1").expert == "three_phase"
    assert load_imitation_config("bc", "rn_gym/Inspect-v1").env_kwargs == {"action_mode": "null_space"}


def test_the_old_log_std_key_reads_as_sb3_s_log_std_init_with_a_warning() -> None:
    with pytest.warns(DeprecationWarning, match="log_std is now log_std_init"):
        old = load_imitation_config("bc", DEPLOY, {"log_std": -2.0})
    assert old == load_imitation_config("bc", DEPLOY, {"log_std_init": -2.0})
    assert old.as_dict()["log_std_init"] == -2.0 and "log_std" not in old.as_dict()
    with pytest.raises(ValueError, match="give log_std_init alone"):
        load_imitation_config("bc", DEPLOY, {"log_std": -2.0, "log_std_init": -2.0})


def test_a_benchmark_run_id_hashes_log_std_init_in_its_old_spelling() -> None:
    """The ids of runs made before the rename stay theirs (the committed benchmark's hash)."""
    identity = run_identity(load_imitation_config("bc", DEPLOY).as_dict())
    assert identity["log_std"] == -3.0 and "log_std_init" not in identity


@pytest.mark.parametrize(
    ("algo", "overrides"),
    [
        ("bc", {"log_std_init": 3.0}),
        ("ppo", {"policy_kwargs": {"log_std_init": -30.0}}),
        ("ppo", {"init_log_std": 5.0}),
    ],
)
def test_every_log_std_is_held_to_the_one_bound(algo: str, overrides: dict) -> None:
    load = load_imitation_config if algo in IMITATION else load_config
    with pytest.raises(ValueError, match=r"log_std_init|init_log_std.* must be a number in \[-20, 2\]"):
        load(algo, DEPLOY, overrides)


def test_the_normalization_folds_into_a_stock_policy_that_reads_raw_observations() -> None:
    with gym.make("rn_gym/PTP-v1") as env:
        model = PPO("MlpPolicy", env, policy_kwargs={"net_arch": [16]}, seed=0, device="cpu")
    trainee = copy.deepcopy(model.policy)
    observations = (np.random.default_rng(1).normal(size=(32, 35)) * 50.0).astype(np.float32)
    normalization = Normalization.of(observations, normalize=True)
    fold_normalization(trainee, model.policy, normalization)
    with torch.no_grad():
        fitted = actor_mean(trainee, torch.as_tensor(normalization(observations)))
        folded = actor_mean(model.policy, torch.as_tensor(observations))
    assert torch.allclose(fitted, folded, atol=1e-5)


def test_a_decayed_fit_ends_at_the_final_rate_and_the_next_starts_from_the_first() -> None:
    from rn_gym.agents.imitation.regression import _cosine

    with gym.make(DEPLOY) as env:
        model = PPO("MlpPolicy", env, policy_kwargs={"net_arch": [8]}, seed=0, device="cpu")
        obs = np.zeros((64, *env.observation_space.shape), np.float32)
        actions = np.zeros((64, *env.action_space.shape), np.float32)
    optimizer = torch.optim.Adam(model.policy.parameters(), lr=1e-2)
    schedule = _cosine(optimizer, 1e-4, 10)
    rates = []
    for _ in range(10):
        optimizer.step()
        schedule.step()
        rates.append(optimizer.param_groups[0]["lr"])
    assert rates[-1] == pytest.approx(1e-4) and all(a > b for a, b in itertools.pairwise(rates))
    fit_actor(model.policy, optimizer, obs, actions, 2, 16, 8, np.random.default_rng(0), final_learning_rate=1e-4)
    assert optimizer.param_groups[0]["lr"] == pytest.approx(1e-2)


def test_an_episode_pool_cycles_through_fixed_seeds_and_is_recorded_only_when_set(tmp_path: Path) -> None:
    pooled = load_imitation_config("dagger", DEPLOY, {"episode_pool": 3})
    assert [pooled.episode_seed(i) for i in range(5)] == [TRAINING_POOL_SEED + i for i in (0, 1, 2, 0, 1)]
    assert pooled.as_dict()["episode_pool"] == 3
    plain = load_imitation_config("dagger", DEPLOY)
    assert plain.episode_seed(4) is None and "episode_pool" not in plain.as_dict()
    runs = tmp_path / "runs"
    argv = ["train", "--algo", "dagger", "--env", DEPLOY, "--runs", str(runs), *TINY, "episode_pool:1"]
    assert main(argv) == 0
    (run,) = runs.iterdir()
    with np.load(run / DATASET) as data:  # both episodes are the pool's one: the same start
        starts = data["observations"][data["episode_starts"].astype(bool)]
    assert len(starts) == 2
    np.testing.assert_array_equal(starts[0], starts[1])
