"""Train a Stable-Baselines3 agent on an rn-gym env into a run folder (`rn-gym train`).

A run folder ``runs/<env>_<algo>_seed<seed>_<time>/`` holds ``config.yaml`` (the resolved
hyperparameters, seed and package versions), ``monitor/`` (one Monitor CSV per training env),
``evaluations.npz`` and ``best_model.zip`` (SB3's EvalCallback on held-out random episodes),
``checkpoints/`` and ``final_model.zip``. A run that fails or is interrupted still saves the
model it had as ``interrupted_model.zip``.
"""

from __future__ import annotations

import time
from importlib import metadata
from pathlib import Path

import yaml
from stable_baselines3 import PPO, SAC, TD3
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.callbacks import BaseCallback, CheckpointCallback, EvalCallback
from stable_baselines3.common.env_util import make_vec_env
from tqdm import tqdm

from rn_gym.agents.config import TrainConfig

ALGORITHM_CLASSES: dict[str, type[BaseAlgorithm]] = {"ppo": PPO, "sac": SAC, "td3": TD3}
EVAL_SEED_OFFSET = 10_000  # the evaluation env's seeds stay clear of the training envs'


class ProgressBar(BaseCallback):
    """A tqdm bar over the run's timesteps."""

    def __init__(self, total: int) -> None:
        super().__init__()
        self.total = total
        self.bar: tqdm | None = None

    def _on_training_start(self) -> None:
        self.bar = tqdm(total=self.total, desc="train", unit="step", smoothing=0.05)

    def _on_step(self) -> bool:
        assert self.bar is not None
        self.bar.update(min(self.training_env.num_envs, self.total - self.bar.n))  # SB3 ends on a full rollout
        return True

    def _on_training_end(self) -> None:
        assert self.bar is not None
        self.bar.close()


def new_run_dir(root: Path, config: TrainConfig, seed: int) -> Path:
    """A fresh run folder under ``root``, named by env, algorithm, seed and start time."""
    name = config.env_id.split("/")[-1]
    run_dir = root / f"{name}_{config.algo}_seed{seed}_{time.strftime('%Y%m%d-%H%M%S')}"
    run_dir.mkdir(parents=True, exist_ok=False)
    return run_dir


def _record(config: TrainConfig, seed: int) -> dict:
    versions = {pkg: metadata.version(pkg) for pkg in ("rn-gym", "stable-baselines3", "torch", "gymnasium",
                                                         "pybullet")}
    return {**config.as_dict(), "seed": seed, "versions": versions}


def train(config: TrainConfig, seed: int, root: Path = Path("runs"), verbose: int = 0) -> Path:
    """Train ``config.algo`` on ``config.env_id`` with ``seed``; returns the run folder."""
    import torch

    run_dir = new_run_dir(root, config, seed)
    (run_dir / "config.yaml").write_text(yaml.safe_dump(_record(config, seed), sort_keys=False))
    torch.set_num_threads(config.torch_threads)
    env = make_vec_env(config.env_id, config.n_envs, seed=seed, monitor_dir=str(run_dir / "monitor"),
                       env_kwargs=config.env_kwargs)
    eval_env = make_vec_env(config.env_id, 1, seed=seed + EVAL_SEED_OFFSET, env_kwargs=config.env_kwargs)
    try:
        model = ALGORITHM_CLASSES[config.algo](env=env, seed=seed, verbose=verbose, **config.algo_kwargs)
        callbacks = [
            EvalCallback(eval_env, n_eval_episodes=config.n_eval_episodes,
                         eval_freq=max(config.eval_freq // config.n_envs, 1), log_path=str(run_dir),
                         best_model_save_path=str(run_dir), verbose=verbose),
            CheckpointCallback(max(config.checkpoint_freq // config.n_envs, 1), str(run_dir / "checkpoints"),
                               name_prefix=config.algo),
            ProgressBar(config.n_timesteps),
        ]
        try:
            model.learn(config.n_timesteps, callback=callbacks)
        except BaseException:
            model.save(run_dir / "interrupted_model")
            print(f"training stopped: the model so far is in {run_dir / 'interrupted_model.zip'}")
            raise
        model.save(run_dir / "final_model")
    finally:
        env.close()
        eval_env.close()
    return run_dir
