"""Imitation of the analytic experts into Stable-Baselines3 policies (``rn-gym train --algo bc|dagger``).

The learner is the actor of a stock ``PPO("MlpPolicy", ...)``: its deterministic action, the mean
of its Gaussian, is regressed (mean square error, Adam) on the expert's actions in [-1, 1]. The
expert is an analytic controller acting on the same env's observations
(:class:`rn_gym.policies.ControllerPolicy`, by default the env task's expert). It is asked on
*every* observation of every episode, whoever acts: the path trackers plan at the episode's start
and keep their state along it.

- ``bc``: behaviour cloning on ``n_demos`` expert episodes collected on the fly, optionally with
  Gaussian action noise ``demo_noise`` executed (the expert's clean action is recorded).
- ``dagger``: the same demonstrations (round 0), then ``n_rounds`` rounds: the mixture policy runs
  ``episodes_per_round`` episodes (at each step the expert's action with probability
  ``beta_i = beta0 * decay**i`` in round ``i = 0, 1, ...``, else the learner's), every visited
  state is labelled with the expert's action, the data are aggregated and the actor is fitted
  again on the aggregate (``epochs`` passes, at most ``max_grad_steps`` gradient steps a round).

With ``normalize`` the actor is fitted on standardized observations (:class:`Normalization`,
fixed from the run's first data) and the standardization is folded into the saved policy's first
layers (:func:`fold_normalization`), so the saved policy still reads raw observations. With
``final_learning_rate`` each fit's rate falls on a cosine from ``learning_rate`` to it.
``expert_options`` go to the expert's constructor (PTP's expert plans to arrive early and holds
the goal harder: ``{duration: 25.0, settle_gain: 8.0}``). ``dataset`` starts the aggregate from
expert-labelled data: a Minari dataset id of ``rn-gym demos``, a ``dataset.npz`` or a run folder.

A run folder as ``rn-gym train`` writes it (:mod:`rn_gym.agents.run_folder`): ``config.yaml`` (the
method, env, expert, hyperparameters, seed and versions), ``command.txt``, ``curve.jsonl`` (one
point per round on the fixed validation episodes: ``env_steps`` = every simulated step so far,
demonstrations and rollouts, and ``expert_queries``), ``best_model.zip`` (the round with the best
validation score: success rate, then the lower peak base deviation), ``final_model.zip``
(``interrupted_model.zip`` after a Ctrl-C) and ``dataset.npz``, the aggregate (compressed:
``observations``, the expert's ``actions``, ``episode_starts``, the ``rounds`` that collected
them), rewritten after every round; at the end, with Minari installed, the run's own episodes
(executed actions, the expert's labels in ``infos``) also become the Minari dataset
``rn_gym/<task>/<run folder>-v0``, its id in ``minari_dataset.txt``. The models are stock SB3
zips (``PPO.load(path)``) with the policy's ``log_std`` at ``log_std``, low, so that a PPO
fine-tune starts with little exploration noise; ``rn-gym evaluate --model RUN`` scores them like
any run.

Hyperparameters come from ``configs/<method>.yaml`` keyed by env id over a ``default``, with
``-params key:value`` overrides on top (the conventions of :mod:`rn_gym.agents.config`); every key
is checked before anything is written, an unknown one refused with the closest names.
"""

from __future__ import annotations

import copy
import dataclasses
import math
import sys
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, cast

import gymnasium as gym
import numpy as np
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.policies import ActorCriticPolicy
from stable_baselines3.common.torch_layers import FlattenExtractor

from rn_gym import __version__
from rn_gym.agents.algos import IMITATION
from rn_gym.agents.config import check_env_kwargs, config_values, make_env
from rn_gym.agents.curve import append_point, curve_point
from rn_gym.agents.dataset import DATASET, Dataset, EpisodeRecord, collect_episode
from rn_gym.agents.demos import EXPERT_ACTION, check_dataset_source, load_dataset, write_records
from rn_gym.agents.run_folder import (
    BEST_MODEL,
    CURVE,
    append_command,
    model_file,
    new_run_dir,
    save_model,
    write_record,
    write_whole,
)
from rn_gym.agents.signals import stopped
from rn_gym.agents.train import _versions
from rn_gym.baselines import check_controller_task, expert_for
from rn_gym.envs import task_of
from rn_gym.evaluation.episodes import TRAINING_POOL_SEED, Predictor
from rn_gym.policies import ControllerPolicy
from rn_gym.progress import progress_bar
from rn_gym.validation import unknown_name

if TYPE_CHECKING:
    from rn_gym.agents.config import TrainConfig

MINARI_ID = "minari_dataset.txt"
"""The run folder's note of the Minari dataset id of its episodes."""

DEMO_KEYS = (
    "env_kwargs",
    "expert",
    "expert_options",
    "dataset",
    "policy_kwargs",
    "log_std",
    "learning_rate",
    "final_learning_rate",
    "batch_size",
    "epochs",
    "max_grad_steps",
    "n_demos",
    "demo_noise",
    "normalize",
    "torch_threads",
    "episode_pool",
)
"""The keys of ``bc``; ``dagger`` adds :data:`ROUND_KEYS`."""

ROUND_KEYS = ("n_rounds", "episodes_per_round", "beta0", "decay")

OPTIONAL_KEYS = ("expert", "expert_options", "dataset", "final_learning_rate", "episode_pool")
"""Keys a configuration may leave out (the task's expert with its defaults; no dataset)."""


def _integer(low: int) -> tuple[str, Callable[[Any], bool]]:
    return f"an integer >= {low}", lambda v: not isinstance(v, bool) and isinstance(v, int) and v >= low


def _number(low: float, high: float = math.inf, open_low: bool = False) -> tuple[str, Callable[[Any], bool]]:
    def ok(v: Any) -> bool:
        return (
            not isinstance(v, bool) and isinstance(v, int | float) and low <= v <= high and not (open_low and v == low)
        )

    bound = f"> {low}" if open_low else f"in [{low}, {high}]" if high < math.inf else f">= {low}"
    return f"a number {bound}", ok


_RULES: dict[str, tuple[str, Callable[[Any], bool]]] = {
    "learning_rate": _number(0.0, open_low=True),
    "final_learning_rate": ("null or a number > 0", lambda v: v is None or _number(0.0, open_low=True)[1](v)),
    "batch_size": _integer(1),
    "epochs": _integer(1),
    "max_grad_steps": _integer(1),
    "n_demos": _integer(0),
    "demo_noise": _number(0.0),
    "torch_threads": _integer(1),
    "log_std": _number(-20.0, 2.0),
    "n_rounds": _integer(1),
    "episodes_per_round": _integer(1),
    "beta0": _number(0.0, 1.0),
    "decay": _number(0.0, 1.0),
    "normalize": ("true or false", lambda v: isinstance(v, bool)),
    "episode_pool": _integer(0),
}

STD_FLOOR = 0.05
"""The smallest scale of an observation component under ``normalize`` (observation units): a
component that hardly varies in the first data is not blown up."""


@dataclass(frozen=True)
class ImitationConfig:
    """The resolved configuration of one imitation run (``n_rounds`` is 0 for ``bc``)."""

    algo: str
    env_id: str
    expert: str
    learning_rate: float
    batch_size: int
    epochs: int
    max_grad_steps: int
    n_demos: int
    demo_noise: float
    torch_threads: int
    log_std: float
    normalize: bool = True
    n_rounds: int = 0
    episodes_per_round: int = 0
    beta0: float = 0.0
    decay: float = 0.0
    dataset: str | None = None
    final_learning_rate: float | None = None
    expert_options: dict[str, Any] = field(default_factory=dict)
    env_kwargs: dict[str, Any] = field(default_factory=dict)
    policy_kwargs: dict[str, Any] = field(default_factory=dict)
    episode_pool: int = 0

    def as_dict(self) -> dict[str, Any]:
        """The YAML-ready record of the run's configuration: the method's own keys
        (``episode_pool`` only when set, so that runs made before it keep their ids)."""
        values = dataclasses.asdict(self)
        keys = [key for key in keys_of(self.algo) if key != "episode_pool" or self.episode_pool]
        return {"algo": self.algo, "env_id": self.env_id, **{key: values[key] for key in keys}}

    def episode_seed(self, index: int) -> int | None:
        """The reset seed of the run's episode ``index`` (0, 1, ...) under ``episode_pool``: the
        pool's episodes in turn; ``None`` without a pool (the env's own stream of episodes)."""
        return TRAINING_POOL_SEED + index % self.episode_pool if self.episode_pool else None

    def beta(self, round_index: int) -> float:
        """The probability that the expert acts at a step of DAgger round ``round_index`` (0, 1, ...)."""
        return float(self.beta0 * self.decay**round_index)


def keys_of(algo: str) -> tuple[str, ...]:
    """The configuration keys of the imitation method ``algo``."""
    return DEMO_KEYS + (ROUND_KEYS if algo == "dagger" else ())


def _check_keys(algo: str, values: Mapping[str, Any]) -> None:
    keys = keys_of(algo)
    for key in values:
        if key not in keys:
            raise unknown_name("hyperparameter", key, keys, algo)
    missing = [key for key in keys if key not in values and key not in OPTIONAL_KEYS]
    if missing:
        raise ValueError(f"configs/{algo}.yaml gives no {', '.join(missing)}")
    for key in keys:
        if key in _RULES and key in values and not _RULES[key][1](values[key]):
            raise ValueError(f"{key} must be {_RULES[key][0]}, got {values[key]!r}")


def _check_policy_kwargs(value: object) -> dict[str, Any]:
    if value is None:
        return {}
    if not isinstance(value, Mapping) or not all(isinstance(key, str) for key in value):
        raise ValueError(f"policy_kwargs must be a mapping such as {{net_arch: [256, 256]}}, got {value!r}")
    if "log_std_init" in value:
        raise ValueError("set the policy's log_std with the log_std key, not policy_kwargs' log_std_init")
    return dict(value)


def _check_expert(expert: object, env_id: str) -> str:
    """The expert's name (default: the task's expert); ``ValueError`` unless it serves the env's task."""
    task = task_of(env_id)
    if expert is None:
        return expert_for(task)
    if not isinstance(expert, str):
        raise ValueError(f"expert must be the name of an analytic controller, got {expert!r}")
    check_controller_task(expert, task)
    return expert


def _check_expert_options(value: object) -> dict[str, Any]:
    """The expert's constructor options as a dict (e.g. ``{duration: 27.0}`` for a path tracker
    that plans to arrive early); whether the expert accepts them is checked on the run's env."""
    if value is None:
        return {}
    if not isinstance(value, Mapping) or not all(isinstance(key, str) for key in value):
        raise ValueError(f"expert_options must be a mapping such as {{duration: 27.0}}, got {value!r}")
    return dict(value)


def _check_env(
    env_id: str, env_kwargs: dict[str, Any], dataset: str | None, expert: str, expert_options: dict[str, Any]
) -> None:
    """The env accepts ``env_kwargs``, its actions are joint rates the expert can give, the
    expert accepts ``expert_options``, and a dataset to start from fits the env's spaces (one
    env made for all of it)."""
    if env_kwargs.get("action_mode") == "residual":
        raise ValueError(
            "imitation needs the expert's actions to be the env's: use action_mode joint_velocity or "
            "null_space, not residual (whose actions are added to the expert's)"
        )
    env = make_env(env_id, env_kwargs)
    try:
        try:
            ControllerPolicy.for_env(expert, env, **expert_options).make_controller()
        except (TypeError, ValueError) as exc:
            raise ValueError(f"expert {expert} refused expert_options {expert_options}: {exc}") from exc
        if dataset is not None:
            load_dataset(dataset, env)
    finally:
        env.close()


def build_imitation_config(algo: str, env_id: str, values: Mapping[str, Any]) -> ImitationConfig:
    """The checked configuration of the imitation method ``algo`` on ``env_id`` from flat ``values``."""
    if algo not in IMITATION:
        raise ValueError(f"unknown imitation method {algo!r}; choose one of {list(IMITATION)}")
    values = dict(values)
    _check_keys(algo, values)
    env_kwargs = check_env_kwargs(values.pop("env_kwargs", None), "env_kwargs")
    policy_kwargs = _check_policy_kwargs(values.pop("policy_kwargs", None))
    expert = _check_expert(values.pop("expert", None), env_id)
    expert_options = _check_expert_options(values.pop("expert_options", None))
    dataset = values.pop("dataset", None)
    if dataset is not None:
        dataset = check_dataset_source(str(dataset))
    if values["n_demos"] == 0 and dataset is None:
        raise ValueError("n_demos is 0 and no --dataset is given: there is nothing to imitate")
    _check_env(env_id, env_kwargs, dataset, expert, expert_options)
    return ImitationConfig(
        algo=algo,
        env_id=env_id,
        expert=expert,
        expert_options=expert_options,
        dataset=dataset,
        env_kwargs=env_kwargs,
        policy_kwargs=policy_kwargs,
        **values,
    )


def load_imitation_config(algo: str, env_id: str, overrides: Mapping[str, Any] | None = None) -> ImitationConfig:
    """The configuration of ``algo`` on ``env_id``: ``configs/<algo>.yaml``'s default, then the
    env's entry, then ``overrides`` (``expert`` and ``dataset`` among them, from ``--expert`` and
    ``--dataset``)."""
    if algo not in IMITATION:
        raise ValueError(f"unknown imitation method {algo!r}; choose one of {list(IMITATION)}")
    return build_imitation_config(algo, env_id, config_values(algo, env_id, overrides))


# ---------------------------------------------------------------------- the regression


def actor_mean(policy: ActorCriticPolicy, observations: torch.Tensor) -> torch.Tensor:
    """The policy's deterministic action before clipping: the mode (mean) of its Gaussian, what
    ``predict(obs, deterministic=True)`` returns."""
    return policy.get_distribution(observations).mode()


def bc_loss(policy: ActorCriticPolicy, observations: torch.Tensor, actions: torch.Tensor) -> torch.Tensor:
    """Mean square error between the policy's deterministic actions and the expert's."""
    return torch.nn.functional.mse_loss(actor_mean(policy, observations), actions)


def fit_actor(
    policy: ActorCriticPolicy,
    optimizer: torch.optim.Optimizer,
    observations: np.ndarray,
    actions: np.ndarray,
    epochs: int,
    batch_size: int,
    max_grad_steps: int,
    rng: np.random.Generator,
    final_learning_rate: float | None = None,
) -> list[float]:
    """``epochs`` passes over the data in shuffled minibatches, at most ``max_grad_steps``
    gradient steps in all; the mean loss of each pass. Only the actor's parameters receive
    gradients (the value net and ``log_std`` are left as they are). With ``final_learning_rate``
    the optimizer's rate falls on a cosine from its own to that one over the fit's steps."""
    obs = torch.as_tensor(observations, device=policy.device)
    target = torch.as_tensor(actions, device=policy.device)
    losses: list[float] = []
    steps = 0
    total = min(max_grad_steps, epochs * math.ceil(len(obs) / batch_size))
    schedule = None if final_learning_rate is None else _cosine(optimizer, final_learning_rate, total)
    policy.set_training_mode(True)
    for _ in range(epochs):
        order = torch.as_tensor(rng.permutation(len(obs)), device=policy.device)
        batch_losses = []
        for begin in range(0, len(obs), batch_size):
            if steps == max_grad_steps:
                break
            index = order[begin : begin + batch_size]
            loss = bc_loss(policy, obs[index], target[index])
            optimizer.zero_grad()
            loss.backward()
            optimizer.step()
            if schedule is not None:
                schedule.step()
            steps += 1
            batch_losses.append(loss.item())
        if batch_losses:
            losses.append(float(np.mean(batch_losses)))
    policy.set_training_mode(False)
    if schedule is not None:
        for group in optimizer.param_groups:  # the next fit starts from the optimizer's own rate again
            group["lr"] = group["initial_lr"]
    return losses


def _cosine(optimizer: torch.optim.Optimizer, final: float, steps: int) -> torch.optim.lr_scheduler.LRScheduler:
    for group in optimizer.param_groups:
        group.setdefault("initial_lr", group["lr"])
        group["lr"] = group["initial_lr"]
    return torch.optim.lr_scheduler.CosineAnnealingLR(optimizer, T_max=max(steps, 1), eta_min=final)


@dataclass(frozen=True)
class Normalization:
    """``(obs - mean) / scale``, the coordinates the actor is fitted in: fixed for a run from its
    first data, each component's standard deviation floored at :data:`STD_FLOOR`, or the identity.

    The rn-gym observations mix scales (the base deviation of a PTP episode reaches a few hundred
    units of the 0.05 deg tolerance, joint terms stay within 1): fitted on raw observations, the
    first layer is dominated by the large components."""

    mean: np.ndarray
    scale: np.ndarray

    @classmethod
    def of(cls, observations: np.ndarray, normalize: bool) -> Normalization:
        if not normalize:
            return cls(np.zeros(observations.shape[1], np.float32), np.ones(observations.shape[1], np.float32))
        return cls(observations.mean(axis=0), np.maximum(observations.std(axis=0), STD_FLOOR))

    def __call__(self, observations: np.ndarray) -> np.ndarray:
        return ((observations - self.mean) / self.scale).astype(np.float32)


def input_layers(policy: ActorCriticPolicy) -> list[str]:
    """The names of the linear layers that read the observation: the first of the actor's and of
    the critic's branch (their output heads when a branch has no hidden layer)."""
    if not isinstance(policy.features_extractor, FlattenExtractor) or not policy.share_features_extractor:
        raise ValueError("imitation needs the MlpPolicy's own FlattenExtractor, shared by actor and critic")
    extractor = policy.mlp_extractor
    return [
        f"mlp_extractor.{branch}.0" if len(getattr(extractor, branch)) else head
        for branch, head in (("policy_net", "action_net"), ("value_net", "value_net"))
    ]


def fold_normalization(trained: ActorCriticPolicy, target: ActorCriticPolicy, normalization: Normalization) -> None:
    """Load ``trained`` (which reads normalized observations) into ``target``, a policy of the same
    architecture that reads raw observations: each input layer's weights ``W`` become ``W / scale``
    and its bias ``b`` becomes ``b - (W / scale) mean``, so that ``target(obs) = trained(norm(obs))``."""
    state = {name: value.detach().clone() for name, value in trained.state_dict().items()}
    mean = torch.as_tensor(normalization.mean, dtype=torch.float32, device=trained.device)
    scale = torch.as_tensor(normalization.scale, dtype=torch.float32, device=trained.device)
    for layer in input_layers(trained):
        weight = state[f"{layer}.weight"] / scale
        state[f"{layer}.bias"] = state[f"{layer}.bias"] - weight @ mean
        state[f"{layer}.weight"] = weight
    target.load_state_dict(state)


# ---------------------------------------------------------------------- the episodes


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
            policy_kwargs={**config.policy_kwargs, "log_std_init": config.log_std},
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
            record = collect_episode(self.env, self.expert, learner, beta, noise, self.rng, seed)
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
            write_whole(self.run_dir / BEST_MODEL, self.model.save)
        return point


def _report(config: ImitationConfig, point: Mapping[str, Any]) -> None:
    print(
        f"{config.algo} round {point['round']}: {point['samples']} samples, loss {point['loss']:.3g}, "
        f"validation success {point['success_rate']:.0%}, peak base deviation "
        f"{point['mean_peak_base_deviation_deg']:.3g} deg, {point['env_steps']} env steps",
        file=sys.stderr,
    )


def _imitate(run: _Imitation, curve_env: gym.Env, verbose: int) -> None:
    """Every round of the run, then the final model; the interrupted model first on any exception."""
    config = run.config
    bar = progress_bar(range(config.n_rounds + 1), desc=config.algo, unit="round")
    try:
        for round_index in bar:
            point = run.round(round_index, curve_env)
            if verbose:
                _report(config, point)
    except BaseException as exc:
        path = model_file(run.run_dir, "interrupted")
        save_model(run.model, path)
        stopped(
            exc,
            f"{config.algo} stopped at {run.counts.env_steps} env steps: the model so far is in {path}, the "
            f"data in {run.run_dir / DATASET} (start a new run from them with --dataset {run.run_dir})",
        )
    finally:
        bar.close()
    _write_minari(run)  # before the final model: a run folder with it is whole
    save_model(run.model, model_file(run.run_dir, "final"))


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


def train_imitation(
    config: ImitationConfig,
    seed: int,
    root: Path = Path("runs"),
    verbose: int = 0,
    command: str | None = None,
    name: str | None = None,
) -> Path:
    """Run ``config.algo`` on ``config.env_id`` with ``seed`` in a new run folder under ``root``
    (named ``name`` when given); returns the folder. ``command`` (default: this process's
    ``sys.argv``) goes to its ``command.txt``. ``verbose`` >= 1 reports each round on stderr."""
    torch.set_num_threads(config.torch_threads)
    env = make_env(config.env_id, config.env_kwargs)
    curve_env = make_env(config.env_id, config.env_kwargs)
    try:
        model = _new_model(config, env, seed)
        run_dir = new_run_dir(root, cast("TrainConfig", config), seed, name)  # it reads env_id and algo
        write_record(run_dir, {**config.as_dict(), "seed": seed, "versions": _versions()})
        append_command(run_dir, command)
        _imitate(_Imitation(config, seed, env, model, run_dir), curve_env, verbose)
    finally:
        env.close()
        curve_env.close()
    return run_dir
