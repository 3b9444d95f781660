"""Demonstration datasets in Minari's format (rn_gym.agents.datasets.minari_demos, ``rn-gym demos``): the round
trip, the metadata, and imitation from a dataset id."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from rn_gym.agents.datasets.minari_demos import EXPERT_ACTION, default_dataset_id, record_demos
from rn_gym.cli import main
from tests.cli.test_cli import assert_refused, folder_state, run_cli

minari = pytest.importorskip("minari")

DEPLOY = "rn_gym/Deploy-v1"
CLEAN = "rn_gym/deploy/rns_deploy-v0"
NOISY = "rn_gym/deploy/rns_deploy-noise0p2-v0"
SHORT = {"max_base_deviation_deg": 0.5}  # the noisy episodes end early: a small dataset


@pytest.fixture(scope="module")
def datasets(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A clean and a noisy dataset of ``rns_deploy``, 2 episodes each, in a fresh Minari root."""
    root = tmp_path_factory.mktemp("minari")
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv("MINARI_DATASETS_PATH", str(root))
        record_demos(DEPLOY, None, 2, CLEAN, seed=7, env_kwargs=SHORT)
        record_demos(DEPLOY, "rns_deploy", 2, NOISY, seed=7, env_kwargs=SHORT, noise=0.2)
    return root


@pytest.fixture
def minari_root(datasets: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    monkeypatch.setenv("MINARI_DATASETS_PATH", str(datasets))
    return datasets


@pytest.mark.parametrize("dataset_id", [CLEAN, NOISY])
def test_recorded_seeds_and_actions_reproduce_the_recorded_observations(minari_root: Path, dataset_id: str) -> None:
    dataset = minari.load_dataset(dataset_id)
    assert dataset.total_episodes == 2
    env = dataset.recover_environment()
    assert env.spec.id == DEPLOY and env.spec.kwargs == SHORT
    episodes = list(dataset.iterate_episodes())
    seeds = [meta["seed"] for meta in dataset.storage.get_episode_metadata([e.id for e in episodes])]
    assert seeds == [7, 8]
    for episode, seed in zip(episodes, seeds, strict=True):
        obs, _ = env.reset(seed=seed)
        replayed = [obs]
        for action in episode.actions:
            obs, *_ = env.step(action)
            replayed.append(obs)
        np.testing.assert_allclose(np.array(replayed), episode.observations, atol=1e-6)
        assert len(episode.infos[EXPERT_ACTION]) == len(episode.observations) == len(episode.actions) + 1
        assert episode.terminations[-1] or episode.truncations[-1]


def test_actions_are_the_executed_ones_and_infos_keep_the_experts(minari_root: Path) -> None:
    clean = next(minari.load_dataset(CLEAN).iterate_episodes())
    np.testing.assert_array_equal(clean.actions, clean.infos[EXPERT_ACTION][:-1])
    noisy = next(minari.load_dataset(NOISY).iterate_episodes())
    difference = noisy.actions - noisy.infos[EXPERT_ACTION][:-1]
    assert 0.1 < float(np.std(difference)) < 0.25  # noise 0.2, clipped to [-1, 1] at times
    assert {"is_success", "peak_base_deviation_deg", "reward_task"} <= set(noisy.infos)


def test_the_metadata_names_the_controller_version_and_reference_scores(minari_root: Path) -> None:
    metadata = minari.load_dataset(NOISY).storage.metadata
    assert "rns_deploy" in metadata["algorithm_name"] and "0.2" in metadata["algorithm_name"]
    assert metadata["requirements"][0].startswith("rn-gym==")
    assert metadata["ref_min_score"] < metadata["ref_max_score"]
    clean_returns = [float(np.sum(e.rewards)) for e in minari.load_dataset(CLEAN).iterate_episodes()]
    assert minari.load_dataset(CLEAN).storage.metadata["ref_max_score"] == pytest.approx(np.mean(clean_returns))


def test_default_ids_name_task_controller_and_noise() -> None:
    assert default_dataset_id(DEPLOY, "rns_deploy", 0.0) == CLEAN
    assert default_dataset_id(DEPLOY, "rns_deploy", 0.2) == NOISY


def test_bc_from_a_dataset_id_trains_a_run(minari_root: Path, tmp_path: Path) -> None:
    argv = ["train", "--algo", "bc", "--env", DEPLOY, "--dataset", NOISY, "--runs", str(tmp_path)]
    params = [
        "-params",
        "n_demos:0",
        "epochs:1",
        "policy_kwargs:{net_arch: [16]}",
        "env_kwargs:{max_base_deviation_deg: 0.5}",
    ]
    assert main([*argv, *params]) == 0
    (run,) = tmp_path.iterdir()
    assert (run / "final_model.zip").is_file()
    assert f"dataset: {NOISY}" in (run / "config.yaml").read_text()


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["demos", "--env", DEPLOY, "--dataset-id", CLEAN], f"dataset {CLEAN} exists already"),
        (["demos", "--env", DEPLOY, "--dataset-id", "rn_gym/ptp/x-v0"], "names task 'ptp'"),
        (["demos", "--env", DEPLOY, "--dataset-id", "deploy-v0"], "must read rn_gym/deploy/<name>-v<version>"),
        (["demos", "--env", DEPLOY, "--controller", "three_phase"], "three_phase"),
        (["demos", "--env", DEPLOY, "--episodes", "0"], "argument --episodes: must be an integer from 1"),
        (["demos", "--env", DEPLOY, "--noise", "-1"], "argument --noise: must be a number from 0"),
        (
            ["train", "--algo", "bc", "--env", DEPLOY, "--dataset", "rn_gym/deploy/none-v0"],
            "no dataset rn_gym/deploy/none-v0",
        ),
        (
            ["train", "--algo", "bc", "--env", DEPLOY, "--dataset", CLEAN],
            "holds episodes of rn_gym/Deploy-v1 with kwargs",
        ),
        (["train", "--algo", "bc", "--env", "rn_gym/PTP-v1", "--dataset", CLEAN], "holds episodes of rn_gym/Deploy-v1"),
    ],
)
def test_bad_datasets_are_refused_in_one_line_and_nothing_is_written(
    minari_root: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str], argv: list[str], message: str
) -> None:
    before = folder_state(minari_root)
    code, err = run_cli([*argv, "--runs", str(tmp_path)] if argv[0] == "train" else argv, capsys)
    assert_refused(code, err, message)
    assert folder_state(minari_root) == before and not any(tmp_path.iterdir())


def test_the_random_reference_is_seeded_and_batched() -> None:
    import gymnasium as gym

    from rn_gym.policies import RandomPolicy

    with gym.make(DEPLOY) as env:
        obs = np.zeros(env.observation_space.shape, np.float32)
        first = [RandomPolicy(env.action_space, 3).predict(obs)[0] for _ in range(2)]
        batch, _ = RandomPolicy(env.action_space, 3).predict(np.stack([obs, obs]))
    np.testing.assert_array_equal(first[0], first[1])
    assert batch.shape == (2, *env.action_space.shape) and not np.array_equal(batch[0], batch[1])
    assert np.all(np.abs(batch) <= 1.0)
