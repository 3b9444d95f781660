"""The configuration of an imitation run: its keys, their rules, the whole config checked."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from rn_gym.agents.algos import IMITATION
from rn_gym.agents.datasets.minari_demos import check_dataset_source, load_dataset
from rn_gym.agents.training.config import check_values, config_values, renamed
from rn_gym.baselines import check_controller_task, expert_for
from rn_gym.envs import check_env_kwargs, make_env, task_of
from rn_gym.evaluation.episodes import TRAINING_POOL_SEED
from rn_gym.policies import ControllerPolicy
from rn_gym.validation import check_keys

DEMO_KEYS = (
    "env_kwargs",
    "expert",
    "expert_options",
    "dataset",
    "policy_kwargs",
    "log_std_init",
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
"""The keys of ``bc``; ``dagger`` adds :data:`ROUND_KEYS`. Their rules are
:data:`rn_gym.agents.training.config.RULES`, the RL runs' too."""

ROUND_KEYS = ("n_rounds", "episodes_per_round", "beta0", "decay")

OPTIONAL_KEYS = ("expert", "expert_options", "dataset", "final_learning_rate", "episode_pool")
"""Keys a configuration may leave out (the task's expert with its defaults; no dataset)."""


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
    log_std_init: float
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
    check_keys(values, keys, "hyperparameter", algo)
    check_values(values, tuple(key for key in keys if key not in OPTIONAL_KEYS), algo)


def _check_policy_kwargs(value: object) -> dict[str, Any]:
    if value is None:
        return {}
    if not isinstance(value, Mapping) or not all(isinstance(key, str) for key in value):
        raise ValueError(f"policy_kwargs must be a mapping such as {{net_arch: [256, 256]}}, got {value!r}")
    if "log_std_init" in value:
        raise ValueError("set the policy's log_std_init as a key of its own, not in policy_kwargs")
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
    values = renamed(values)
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
