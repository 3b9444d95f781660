"""The Gymnasium environments of rn-gym: one small file per task on the shared env.

``layout.py`` (the observation vector), ``choices.py`` (cameras and scenarios),
``action_modes.py`` (how an action becomes joint rates), ``space_robot_env.py`` (simulator,
reward, info), ``model_error.py`` (the perturbed simulated robot), and the paper's tasks in
``paper_tasks/``: ``task.py`` (what a task is), then one file per task, ``inspect.py``,
``deploy.py``, ``ptp.py`` (their old paths, ``rn_gym.envs.ptp`` and the like, still import, with
a ``DeprecationWarning``, for one version). Here: an env by id (:func:`env_class`,
:func:`task_of`) and made from a user's arguments (:func:`make_env`, :func:`parse_env_kwargs`,
:func:`action_mode_of`), for the runs, the evaluators and the command line alike.
"""

from collections.abc import Mapping
from inspect import signature
from typing import Any

import gymnasium as gym
from gymnasium.envs.registration import load_env_creator

from rn_gym import ENV_IDS
from rn_gym.envs.paper_tasks.deploy import DeployEnv
from rn_gym.envs.paper_tasks.inspect import InspectEnv
from rn_gym.envs.paper_tasks.ptp import PTPEnv
from rn_gym.envs.space_robot_env import DEFAULT_ACTION_MODE, SpaceRobotEnv
from rn_gym.util.deprecated import moved_modules
from rn_gym.util.yaml_text import parse_yaml
from rn_gym.validation import UsageError, check_keys

moved_modules(__name__, {name: f"rn_gym.envs.paper_tasks.{name}" for name in ("task", "inspect", "deploy", "ptp")})


def env_class(env_id: str) -> type[SpaceRobotEnv]:
    """The env class registered as ``env_id`` (``ValueError`` unless it is an rn-gym env)."""
    try:
        entry_point = gym.spec(env_id).entry_point
    except gym.error.Error as exc:
        raise ValueError(f"unknown env {env_id!r}: {exc}") from None
    creator = load_env_creator(entry_point) if isinstance(entry_point, str) else entry_point
    if not (isinstance(creator, type) and issubclass(creator, SpaceRobotEnv)):
        raise ValueError(f"{env_id!r} is not an rn-gym env; rn-gym's are {list(ENV_IDS)}")
    return creator


def task_of(env_id: str) -> str:
    """The task (``Task.name``) of the rn-gym env ``env_id``."""
    return env_class(env_id).task_class.name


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
    check_keys(env_kwargs, list(signature(env_class(env_id).__init__).parameters)[1:], "env argument", env_id)


__all__ = [
    "DeployEnv",
    "InspectEnv",
    "PTPEnv",
    "SpaceRobotEnv",
    "action_mode_of",
    "check_env_kwargs",
    "env_class",
    "make_env",
    "parse_env_kwargs",
    "task_of",
]
