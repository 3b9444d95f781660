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
from collections.abc import Mapping
from dataclasses import dataclass, field
from importlib import resources
from typing import TYPE_CHECKING, Any

import gymnasium as gym

from rn_gym.validation import UsageError, check_integer, check_positive, unknown_name
from rn_gym.yaml_text import load_yaml, parse_yaml

if TYPE_CHECKING:
    from stable_baselines3.common.base_class import BaseAlgorithm

#: Keys of an expert-started run (:mod:`rn_gym.agents.training.expert_start`), optional.
LOG_STD_BOUNDS = (-20.0, 2.0)
"""The range of a policy's log standard deviation that a run may set (SB3 clips SAC's to it)."""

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
_COUNTS = tuple(key for key in RUN_KEYS if key not in ("env_kwargs", "curve_freq", "checkpoint_s", *START_KEYS))

#: Constructor arguments the trainer sets (the run's env, --seed, --verbose, the run's tb/ folder).
TRAINER_ARGUMENTS = ("self", "env", "seed", "verbose", "tensorboard_log", "_init_setup_model")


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


def check_env_kwargs(value: object, name: str) -> dict[str, Any]:
    """``value`` (``None`` for none) as a dict of env arguments; ``ValueError`` unless a mapping
    with string keys."""
    if value is None:
        return {}
    if not isinstance(value, Mapping) or not all(isinstance(key, str) for key in value):
        raise ValueError(
            f"{name} must be a mapping of env arguments such as {{action_mode: null_space}}, got {value!r}"
        )
    return dict(value)


def parse_env_kwargs(text: str | None) -> dict[str, Any]:
    """The env arguments of a YAML mapping such as ``"{action_mode: null_space}"`` (the
    ``--env-kwargs`` of ``rn-gym evaluate``)."""
    return check_env_kwargs(None if text is None else parse_yaml(text, "--env-kwargs"), "--env-kwargs")


def action_mode_of(env_kwargs: Mapping[str, Any]) -> str:
    """The action mode env arguments ask for (the envs' default when they name none)."""
    from rn_gym.envs.space_robot_env import DEFAULT_ACTION_MODE

    return str(env_kwargs.get("action_mode", DEFAULT_ACTION_MODE))


def make_env(env_id: str, env_kwargs: Mapping[str, Any]) -> gym.Env:
    """``gym.make(env_id, **env_kwargs)``, with a refusal of the id or of an argument as one
    ``ValueError`` naming both (Gymnasium raises its own errors for an unknown id and
    ``TypeError`` for an unknown argument; the envs raise ``ValueError`` for a bad value)."""
    try:
        return gym.make(env_id, **env_kwargs)
    except TypeError as exc:
        _check_env_kwarg_names(env_id, env_kwargs)
        raise UsageError(f"cannot make {env_id} with env_kwargs {dict(env_kwargs)}: {exc}") from exc
    except (gym.error.Error, ValueError) as exc:
        raise UsageError(f"cannot make {env_id} with env_kwargs {dict(env_kwargs)}: {exc}") from exc


def _check_env_kwarg_names(env_id: str, env_kwargs: Mapping[str, Any]) -> None:
    """An argument the env's constructor does not take refused with the closest names suggested."""
    from rn_gym.envs import env_class

    accepted = list(inspect.signature(env_class(env_id).__init__).parameters)[1:]
    for key in env_kwargs:
        if key not in accepted:
            raise unknown_name("env argument", key, accepted, env_id)


def _check_counts(run: Mapping[str, Any]) -> None:
    """Every count of the trainer a positive integer (``True`` is not a count)."""
    for key in _COUNTS:
        check_integer(run.get(key), key)
    if "checkpoint_s" in run:
        check_positive(run["checkpoint_s"], "checkpoint_s")
    curve_freq = run.get("curve_freq", 0)
    if isinstance(curve_freq, bool) or not isinstance(curve_freq, int) or curve_freq < 0:
        raise ValueError(f"curve_freq must be an integer >= 0 (0: no learning curve), got {curve_freq!r}")


def _check_start(cls: type[BaseAlgorithm], run: Mapping[str, Any]) -> None:
    """The expert-start keys: sources given as strings, counts and the noise level in range,
    ``demos`` only for an algorithm with a replay buffer."""
    for key in ("init", "demos"):
        if run.get(key) is not None and not isinstance(run[key], str):
            raise ValueError(f"{key} must name a run, a model or a dataset, got {run[key]!r}")
    log_std = run.get("init_log_std", -3.0)
    low, high = LOG_STD_BOUNDS
    if isinstance(log_std, bool) or not isinstance(log_std, int | float) or not low <= log_std <= high:
        raise ValueError(f"init_log_std must be a number in [{low:g}, {high:g}], got {log_std!r}")
    for key, low in (("init_episodes", 1), ("critic_warmup_steps", 0)):
        check_integer(run.get(key, low), key, low)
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
        if key not in accepted:
            raise unknown_name("hyperparameter", key, [*accepted, *RUN_KEYS], cls.__name__)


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
    _check_counts(run)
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
    env's entry, then ``overrides`` (the layering of every hyperparameter file)."""
    file = resources.files("rn_gym.configs").joinpath(f"{name}.yaml")
    if not file.is_file():
        raise ValueError(f"no configs/{name}.yaml; the configs are {config_names()}")
    table = load_yaml(file.read_text())
    if env_id not in table:
        known = sorted(k for k in table if k != "default")
        raise ValueError(f"configs/{name}.yaml has no entry for {env_id!r}; known: {known}")
    return {**table["default"], **(table[env_id] or {}), **(overrides or {})}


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
