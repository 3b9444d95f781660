"""Hyperparameters of the learned agents: one YAML per algorithm in ``configs/``, keyed by env id.

``default`` applies to every env, the env's own entry overrides it, and ``key:value`` overrides
(the ``-params`` of ``rn-gym train``) override both. Values are parsed as YAML, never evaluated
as Python.

A configuration is checked whole before a run folder or a training env exists (a run that
fails at its first step leaves a folder to clean up and hides the mistake among its logs):
counts are positive integers, every hyperparameter is an argument of the algorithm's
constructor (close names suggested), an off-policy run is longer than its ``learning_starts``,
and the env accepts ``env_kwargs`` (it is made once and closed). Every refusal is a
``ValueError`` naming the problem.
"""

from __future__ import annotations

import inspect
import warnings
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from importlib import resources
from typing import TYPE_CHECKING, Any

from rn_gym.envs import check_env_kwargs, make_env
from rn_gym.util.deprecated import moved_names
from rn_gym.util.yaml_text import load_yaml, parse_yaml
from rn_gym.validation import check_integer, check_keys, check_nonnegative, check_positive

if TYPE_CHECKING:
    from stable_baselines3.common.base_class import BaseAlgorithm

LOG_STD_BOUNDS = (-20.0, 2.0)
"""The range of a policy's log standard deviation that a run may set (SB3 clips SAC's to it)."""

#: Keys of an expert-started run (:mod:`rn_gym.agents.training.expert_start`), optional.
START_KEYS = ("init", "init_log_std", "init_episodes", "critic_warmup_steps", "demos")

#: Keys the trainer reads itself; every other key goes to the SB3 algorithm's constructor.
RUN_KEYS = (
    "n_timesteps",
    "n_envs",
    "eval_freq",
    "n_eval_episodes",
    "checkpoint_freq",
    "checkpoint_s",
    "env_kwargs",
    "torch_threads",
    "curve_freq",
    *START_KEYS,
)
#: Keys that decide how a run is kept, not what it learns: left out of a benchmark run's id.
KEEPING_KEYS = ("checkpoint_s",)
_REQUIRED = ("n_timesteps", "n_envs", "eval_freq", "n_eval_episodes", "checkpoint_freq", "torch_threads")

RENAMED = {"log_std": "log_std_init"}
"""Keys by their old spelling: read as the new one for one version, with a
``DeprecationWarning``; a benchmark run's id hashes the old spelling (:func:`run_identity`),
so that the runs made before the rename keep their ids."""

#: Constructor arguments the trainer sets (the run's env, --seed, --verbose, the run's tb/ folder).
TRAINER_ARGUMENTS = ("self", "env", "seed", "verbose", "tensorboard_log", "_init_setup_model")

Check = Callable[[object, str], object]
"""A rule of one key: the checked value, or ``ValueError`` naming the key."""


def check_log_std(value: object, name: str) -> float:
    """A policy's log standard deviation (``log_std_init``, ``init_log_std``) in :data:`LOG_STD_BOUNDS`."""
    low, high = LOG_STD_BOUNDS
    if isinstance(value, bool) or not isinstance(value, int | float) or not low <= value <= high:
        raise ValueError(f"{name} must be a number in [{low:g}, {high:g}], got {value!r}")
    return float(value)


def _count(low: int) -> Check:
    return lambda value, name: check_integer(value, name, low)


def _fraction(value: object, name: str) -> float:
    number = check_nonnegative(value, name)
    if number > 1.0:
        raise ValueError(f"{name} must be a number in [0, 1], got {value!r}")
    return number


def _optional(check: Check) -> Check:
    return lambda value, name: None if value is None else check(value, name)


def _flag(value: object, name: str) -> bool:
    if not isinstance(value, bool):
        raise ValueError(f"{name} must be true or false, got {value!r}")
    return value


RULES: dict[str, Check] = {
    **dict.fromkeys(_REQUIRED, _count(1)),
    "checkpoint_s": check_positive,
    "curve_freq": _count(0),
    "init_log_std": check_log_std,
    "init_episodes": _count(1),
    "critic_warmup_steps": _count(0),
    "log_std_init": check_log_std,
    "learning_rate": check_positive,
    "final_learning_rate": _optional(check_positive),
    "batch_size": _count(1),
    "epochs": _count(1),
    "max_grad_steps": _count(1),
    "n_demos": _count(0),
    "demo_noise": check_nonnegative,
    "n_rounds": _count(1),
    "episodes_per_round": _count(1),
    "beta0": _fraction,
    "decay": _fraction,
    "normalize": _flag,
    "episode_pool": _count(0),
}
"""The rule of each key the trainers read themselves, RL's and imitation's, each given once."""


def check_values(values: Mapping[str, Any], required: tuple[str, ...], owner: str) -> None:
    """``values`` hold every ``required`` key, and each key with a rule keeps it."""
    missing = [key for key in required if key not in values]
    if missing:
        raise ValueError(f"the configuration of {owner} gives no {', '.join(missing)}")
    for key, value in values.items():
        if key in RULES:
            RULES[key](value, key)


def renamed(values: Mapping[str, Any]) -> dict[str, Any]:
    """``values`` with each old spelling of :data:`RENAMED` read as the new one (a warning each)."""
    values = dict(values)
    for old, new in RENAMED.items():
        if old in values:
            if new in values:
                raise ValueError(f"{old} is the old spelling of {new}: give {new} alone")
            warnings.warn(f"the key {old} is now {new}, SB3's name; give {new}", DeprecationWarning, stacklevel=2)
            values[new] = values.pop(old)
    return values


def run_identity(record: Mapping[str, Any]) -> dict[str, Any]:
    """What of a run's record decides its result, as a benchmark run's id hashes it: all but
    :data:`KEEPING_KEYS`, each renamed key in its old spelling (:data:`RENAMED`)."""
    old_spelling = {new: old for old, new in RENAMED.items()}
    return {old_spelling.get(key, key): value for key, value in record.items() if key not in KEEPING_KEYS}


@dataclass(frozen=True)
class TrainConfig:
    """The resolved hyperparameters of one run."""

    algo: str
    env_id: str
    n_timesteps: int
    n_envs: int
    eval_freq: int
    n_eval_episodes: int
    checkpoint_freq: int
    torch_threads: int
    checkpoint_s: float = 300.0  # wall seconds of training between checkpoints at most: what a crash can cost
    curve_freq: int = 0  # env steps between learning-curve points (agents/curve.py); 0: no curve
    init: str | None = None  # the run whose policy this one starts from (--init)
    init_log_std: float = -3.0  # the started policy's log standard deviation
    init_episodes: int = 20  # episodes of the source that SAC's or TD3's actor is fitted on
    critic_warmup_steps: int = 0  # env steps with the actor held still
    demos: str | None = None  # a Minari dataset preloaded in the replay buffer (--demos)
    env_kwargs: dict[str, Any] = field(default_factory=dict)
    algo_kwargs: dict[str, Any] = field(default_factory=dict)

    def as_dict(self) -> dict[str, Any]:
        """The YAML-ready record of the run's configuration (read back by :func:`config_from_record`)."""
        return {
            "algo": self.algo,
            "env_id": self.env_id,
            "n_timesteps": self.n_timesteps,
            "n_envs": self.n_envs,
            "eval_freq": self.eval_freq,
            "n_eval_episodes": self.n_eval_episodes,
            "checkpoint_freq": self.checkpoint_freq,
            "checkpoint_s": self.checkpoint_s,
            "torch_threads": self.torch_threads,
            "curve_freq": self.curve_freq,
            **{key: getattr(self, key) for key in START_KEYS},
            "env_kwargs": self.env_kwargs,
            "algo_kwargs": self.algo_kwargs,
        }


def algo_class(algo: object) -> type[BaseAlgorithm]:
    """The SB3 class of the models a run of ``algo`` saves: ``algo``'s, a key of
    :data:`rn_gym.agents.algos.ALGOS`, or for an imitation method (a key of
    :data:`~rn_gym.agents.algos.IMITATION`) the class whose actor it trains.

    The maps are imported here, not at module level, so that the env checks of this module serve
    ``rn-gym evaluate --controller`` without importing torch."""
    from rn_gym.agents.algos import ALGOS, IMITATION

    classes = {**ALGOS, **IMITATION}
    if not isinstance(algo, str) or algo not in classes:
        raise ValueError(f"unknown algorithm {algo!r}; choose one of {list(classes)}")
    return classes[algo]


def parse_overrides(items: list[str]) -> dict[str, Any]:
    """``["key:value", ...]`` as a dict, each value parsed as YAML (``n_steps:256``,
    ``policy_kwargs:{net_arch: [64, 64]}``)."""
    overrides = {}
    for item in items:
        key, sep, value = item.partition(":")
        if not sep or not key:
            raise ValueError(f"a hyperparameter override must read key:value, got {item!r}")
        overrides[key.strip()] = parse_yaml(value, f"the value of {item!r}")
    return overrides


def _check_start(cls: type[BaseAlgorithm], run: Mapping[str, Any]) -> None:
    """The expert-start sources given as strings, ``demos`` only for an algorithm with a replay buffer."""
    for key in ("init", "demos"):
        if run.get(key) is not None and not isinstance(run[key], str):
            raise ValueError(f"{key} must name a run, a model or a dataset, got {run[key]!r}")
    if run.get("demos") is not None and "replay_buffer_class" not in inspect.signature(cls.__init__).parameters:
        raise ValueError(f"--demos fills a replay buffer: {cls.__name__} has none (use sac or td3)")


def _check_hyperparameters(cls: type[BaseAlgorithm], algo_kwargs: Mapping[str, Any]) -> None:
    """Every key an argument of ``cls``'s constructor that the trainer does not set: a misspelt
    name would otherwise reach SB3 as a ``TypeError`` after the run folder exists."""
    accepted = [name for name in inspect.signature(cls.__init__).parameters if name not in TRAINER_ARGUMENTS]
    for key in algo_kwargs:
        if key in TRAINER_ARGUMENTS:
            raise ValueError(
                f"{key} is not a hyperparameter: rn-gym train sets it (from --seed, --verbose, the "
                f"run's env and its tb/ folder)"
            )
    check_keys(algo_kwargs, accepted, "hyperparameter", cls.__name__, RUN_KEYS)
    policy_kwargs = algo_kwargs.get("policy_kwargs")
    if isinstance(policy_kwargs, Mapping) and "log_std_init" in policy_kwargs:
        check_log_std(policy_kwargs["log_std_init"], "policy_kwargs' log_std_init")


def _check_learning_starts(cls: type[BaseAlgorithm], algo_kwargs: Mapping[str, Any], n_timesteps: int) -> None:
    """An off-policy algorithm (one with ``learning_starts``) only acts at random until then: a
    run no longer than it would never update its networks."""
    parameter = inspect.signature(cls.__init__).parameters.get("learning_starts")
    if parameter is None:
        return
    starts = algo_kwargs.get("learning_starts", parameter.default)
    if isinstance(starts, bool) or not isinstance(starts, int) or starts < 0:
        raise ValueError(f"learning_starts must be an integer >= 0, got {starts!r}")
    if n_timesteps <= starts:
        raise ValueError(
            f"n_timesteps ({n_timesteps}) must exceed learning_starts ({starts}): {cls.__name__} "
            f"would never update; give more timesteps or a smaller learning_starts"
        )


def _refuse_imitation(algo: object) -> None:
    """``ValueError`` for an imitation method: its runs have their own configuration, and no resume."""
    from rn_gym.agents.algos import IMITATION

    if isinstance(algo, str) and algo in IMITATION:
        raise ValueError(
            f"{algo} imitates an analytic expert (rn_gym.agents.imitation): its runs are configured by "
            f"configs/{algo}.yaml through load_imitation_config and trained whole, so they cannot be resumed"
        )


def build_config(algo: str, env_id: str, values: Mapping[str, Any]) -> TrainConfig:
    """The checked configuration of ``algo`` on ``env_id`` from flat ``values``: the trainer's
    :data:`RUN_KEYS` and the algorithm's hyperparameters (see the module's docstring)."""
    cls = algo_class(algo)
    algo_kwargs = dict(values)
    run = {key: algo_kwargs.pop(key) for key in RUN_KEYS if key in algo_kwargs}
    check_values(run, _REQUIRED, algo)
    _check_start(cls, run)
    env_kwargs = check_env_kwargs(run.pop("env_kwargs", None), "env_kwargs")
    _check_hyperparameters(cls, algo_kwargs)
    _check_learning_starts(cls, algo_kwargs, run["n_timesteps"])
    make_env(env_id, env_kwargs).close()
    return TrainConfig(algo=algo, env_id=env_id, env_kwargs=env_kwargs, algo_kwargs=algo_kwargs, **run)


def config_names() -> list[str]:
    """The hyperparameter files of ``configs/`` (without ``.yaml``)."""
    folder = resources.files("rn_gym.configs")
    return sorted(entry.name.removesuffix(".yaml") for entry in folder.iterdir() if entry.name.endswith(".yaml"))


def config_values(name: str, env_id: str, overrides: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """The flat values of ``configs/<name>.yaml`` for ``env_id``: its ``default``, then the
    env's entry, then ``overrides`` (the layering of every hyperparameter file), each layer's
    old spellings read as the new (:func:`renamed`)."""
    file = resources.files("rn_gym.configs").joinpath(f"{name}.yaml")
    if not file.is_file():
        raise ValueError(f"no configs/{name}.yaml; the configs are {config_names()}")
    table = load_yaml(file.read_text())
    if env_id not in table:
        known = sorted(k for k in table if k != "default")
        raise ValueError(f"configs/{name}.yaml has no entry for {env_id!r}; known: {known}")
    layers = (table["default"], table[env_id] or {}, overrides or {})
    return {key: value for layer in layers for key, value in renamed(layer).items()}


def load_config(
    algo: str, env_id: str, overrides: dict[str, Any] | None = None, config: str | None = None
) -> TrainConfig:
    """The hyperparameters of ``algo`` on ``env_id`` from ``configs/<config>.yaml`` (default:
    ``configs/<algo>.yaml``): default, then the env's entry, then ``overrides``."""
    algo_class(algo)  # before its YAML file is looked for
    _refuse_imitation(algo)
    return build_config(algo, env_id, config_values(config or algo, env_id, overrides))


def config_from_record(record: Mapping[str, Any], n_timesteps: int | None = None) -> TrainConfig:
    """The configuration a run's ``config.yaml`` records (:meth:`TrainConfig.as_dict`), checked
    again, with its ``n_timesteps`` replaced when one is given."""
    _refuse_imitation(record.get("algo"))
    values = {key: record[key] for key in RUN_KEYS if key in record}
    if n_timesteps is not None:
        values["n_timesteps"] = n_timesteps
    algo, env_id, algo_kwargs = record.get("algo"), record.get("env_id"), record.get("algo_kwargs")
    if not isinstance(algo, str) or not isinstance(env_id, str) or not isinstance(algo_kwargs, Mapping):
        raise ValueError(
            "the run's config.yaml lacks its algo, env_id or algo_kwargs: it was not written by rn-gym train"
        )
    return build_config(algo, env_id, {**values, **algo_kwargs})


__getattr__ = moved_names(__name__, {name: "rn_gym.envs" for name in ("action_mode_of", "parse_env_kwargs")})
"""The env helpers this module had, served from :mod:`rn_gym.envs` (where they are now) with a warning."""
