"""A run of behaviour cloning or DAgger: its rounds of episodes, fits, curve points and saved models."""

from __future__ import annotations

import contextlib
import copy
import sys
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import gymnasium as gym
import numpy as np
import torch
from stable_baselines3 import PPO

from rn_gym import __version__
from rn_gym.agents.datasets.aggregate import DATASET, Dataset, EpisodeRecord, collect_episode
from rn_gym.agents.datasets.minari_demos import EXPERT_ACTION, load_dataset, write_records
from rn_gym.agents.imitation.config import ImitationConfig
from rn_gym.agents.imitation.regression import Normalization, fit_actor, fold_normalization, input_layers
from rn_gym.agents.training.learning_curve import append_point, curve_point
from rn_gym.agents.training.run_folder import BEST_MODEL, CURVE, learn_and_save, save_model
from rn_gym.envs import make_env, task_of
from rn_gym.evaluation.episodes import Predictor
from rn_gym.evaluation.rollout import ExpertMixture
from rn_gym.policies import ControllerPolicy
from rn_gym.util.progress import progress_bar
from rn_gym.validation import refusing

if TYPE_CHECKING:
    from rn_gym.agents.training.train import Prepared

MINARI_ID = "minari_dataset.txt"
"""The run folder's note of the Minari dataset id of its episodes."""


@dataclass
class Counts:
    """What a run has spent: simulated env steps and expert queries (demonstrations and rollouts)."""

    env_steps: int = 0
    expert_queries: int = 0


# ---------------------------------------------------------------------- the run


def _new_model(config: ImitationConfig, env: gym.Env, seed: int) -> PPO:
    """The learner, built before the run folder exists so that a refused ``policy_kwargs``
    leaves no folder behind."""
    try:
        return PPO(
            "MlpPolicy",
            env,
            policy_kwargs={**config.policy_kwargs, "log_std_init": config.log_std_init},
            seed=seed,
            device="cpu",
        )
    except (AssertionError, TypeError, ValueError) as exc:
        raise ValueError(f"PPO refused policy_kwargs {config.policy_kwargs}: {exc}") from exc


def _score(point: Mapping[str, Any]) -> tuple[float, float]:
    """A curve point's rank: success rate, then the lower peak base deviation."""
    return point["success_rate"], -point["mean_peak_base_deviation_deg"]


class _Imitation:
    """The state of one run: envs, expert, learner, optimizer, data and counts."""

    def __init__(self, config: ImitationConfig, seed: int, env: gym.Env, model: PPO, run_dir: Path) -> None:
        self.config, self.env, self.model, self.run_dir = config, env, model, run_dir
        self.expert = ControllerPolicy.for_env(config.expert, env, **config.expert_options)
        input_layers(model.policy)  # a policy the normalization folds into
        self.trainee = copy.deepcopy(model.policy)  # the actor fitted in normalized coordinates
        self.optimizer = torch.optim.Adam(self.trainee.parameters(), lr=config.learning_rate)
        self.normalization: Normalization | None = None
        self.rng = np.random.default_rng(seed)
        self.next_seed: int | None = seed  # the first reset seeds the env, as SB3 seeds its envs
        self.data = Dataset() if config.dataset is None else load_dataset(config.dataset, env)
        self.counts = Counts(len(self.data), len(self.data))  # a given dataset's steps count as spent
        self.best: tuple[float, float] | None = None
        self.records: list[EpisodeRecord] = []  # the run's own episodes, for its Minari dataset

    def collect(self, episodes: int, round_index: int, learner: Predictor | None, beta: float, noise: float) -> None:
        for _ in range(episodes):
            pooled = self.config.episode_seed(len(self.records))
            seed = self.next_seed if pooled is None else pooled
            record = collect_episode(self.env, ExpertMixture(self.expert, learner, beta, noise, self.rng), seed)
            self.next_seed = None
            self.records.append(record)
            obs, labels = record.labelled()
            self.data.add(obs, labels, round_index)
            self.counts.env_steps += len(obs)
            self.counts.expert_queries += len(obs)

    def round(self, round_index: int, curve_env: gym.Env) -> dict[str, Any]:
        """Collect (round 0: the demonstrations; DAgger round ``i`` >= 1: mixture rollouts with
        ``beta_{i-1}``), fit the actor on the aggregate, score it and save; the curve point."""
        config = self.config
        if round_index == 0:
            self.collect(config.n_demos, 0, None, 1.0, config.demo_noise)
            beta = 1.0
        else:
            beta = config.beta(round_index - 1)
            self.collect(config.episodes_per_round, round_index, self.model, beta, 0.0)
        observations, actions = self.data.arrays()
        if self.normalization is None:  # fixed from the first data: the trainee's coordinates stay
            self.normalization = Normalization.of(observations, config.normalize)
        losses = fit_actor(
            self.trainee,
            self.optimizer,
            self.normalization(observations),
            actions,
            config.epochs,
            config.batch_size,
            config.max_grad_steps,
            self.rng,
            config.final_learning_rate,
        )
        fold_normalization(self.trainee, self.model.policy, self.normalization)
        self.model.num_timesteps = self.counts.env_steps
        point = curve_point(self.model, curve_env, self.counts.env_steps, self.counts.expert_queries)
        point = {**point, "round": round_index, "beta": beta, "samples": len(observations), "loss": losses[-1]}
        append_point(self.run_dir / CURVE, point)
        self.data.save(self.run_dir / DATASET)
        if self.best is None or _score(point) >= self.best:
            self.best = _score(point)
            save_model(self.model, self.run_dir / BEST_MODEL)
        return point


def _report(config: ImitationConfig, point: Mapping[str, Any]) -> None:
    print(
        f"{config.algo} round {point['round']}: {point['samples']} samples, loss {point['loss']:.3g}, "
        f"validation success {point['success_rate']:.0%}, peak base deviation "
        f"{point['mean_peak_base_deviation_deg']:.3g} deg, {point['env_steps']} env steps",
        file=sys.stderr,
    )


def _imitate(run: _Imitation, curve_env: gym.Env, verbose: int) -> None:
    """Every round of the run and its Minari dataset, then the final model; the interrupted model
    first on any exception (:func:`~rn_gym.agents.training.run_folder.learn_and_save`)."""
    config = run.config

    def rounds() -> None:
        bar = progress_bar(range(config.n_rounds + 1), desc=config.algo, unit="round")
        try:
            for round_index in bar:
                point = run.round(round_index, curve_env)
                if verbose:
                    _report(config, point)
        finally:
            bar.close()
        _write_minari(run)  # before the final model: a run folder with it is whole

    learn_and_save(
        run.model,
        run.run_dir,
        rounds,
        lambda path: (
            f"{config.algo} stopped at {run.counts.env_steps} env steps: the model so far is in {path}, the "
            f"data in {run.run_dir / DATASET} (start a new run from them with --dataset {run.run_dir})"
        ),
    )


def run_dataset_id(env_id: str, run_name: str) -> str:
    """The Minari id of the dataset an imitation run named ``run_name`` writes of its episodes."""
    return f"rn_gym/{task_of(env_id)}/{run_name}-v0"


def _write_minari(run: _Imitation) -> None:
    """The run's own episodes (what each executed, the expert's labels in ``infos``) as the
    Minari dataset ``rn_gym/<task>/<run folder>-v0``, its id in ``MINARI_ID``; skipped, with a
    note, without Minari, and for a run that collected nothing itself."""
    if not run.records:
        return
    try:
        import minari  # noqa: F401
    except ImportError:
        print(
            f'{run.config.algo}: the aggregate stays in {DATASET} (pip install "rn-gym[demos]" for Minari)',
            file=sys.stderr,
        )
        return
    dataset_id = run_dataset_id(run.config.env_id, run.run_dir.name)
    write_records(
        dataset_id,
        run.records,
        run.env,
        algorithm_name=f"{run.config.algo} of {run.config.expert} (rn-gym {__version__})",
        description=(
            f"The episodes of the {run.config.algo} run {run.run_dir.name}: demonstrations, then the mixture "
            f"policy's rollouts; actions as executed, infos['{EXPERT_ACTION}'] the expert's label at each "
            f"observation. Written by rn-gym {__version__}."
        ),
    )
    (run.run_dir / MINARI_ID).write_text(dataset_id + "\n")


@contextlib.contextmanager
def imitation_learner(config: ImitationConfig, seed: int, verbose: int) -> Iterator[Prepared]:
    """The learner of an imitation run (:func:`rn_gym.agents.training.train.train`): its envs
    and its model, built before the run folder exists; ``verbose`` >= 1 reports each round on
    stderr."""
    torch.set_num_threads(config.torch_threads)
    env = make_env(config.env_id, config.env_kwargs)
    curve_env = make_env(config.env_id, config.env_kwargs)
    try:
        with refusing():
            model = _new_model(config, env, seed)
        yield (lambda run_dir: _imitate(_Imitation(config, seed, env, model, run_dir), curve_env, verbose)), {}
    finally:
        env.close()
        curve_env.close()


def train_imitation(*args: Any, **kwargs: Any) -> Path:
    """Kept one version, with a warning: :func:`rn_gym.agents.training.train.train` trains an
    imitation configuration too, with the same arguments."""
    from rn_gym.agents.training.train import train
    from rn_gym.util.deprecated import warn_moved

    warn_moved(f"{__name__}.train_imitation", "rn_gym.agents.training.train.train")
    return train(*args, **kwargs)
