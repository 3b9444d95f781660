"""Demonstration datasets of the analytic controllers in Minari's format (``rn-gym demos``), and
their loading for imitation (``rn-gym train --algo bc --dataset rn_gym/<task>/<name>-v0``).

A dataset holds ``episodes`` episodes of a controller on an rn-gym env, episode ``i`` reset with
``seed + i``. Its ``actions`` are the executed ones: the controller's, plus Gaussian noise of
standard deviation ``noise`` when asked (clipped to [-1, 1]: it drives the episodes away from the
expert's own states, against covariate shift); ``infos["expert_action"][t]`` is the controller's
own action at ``observations[t]``, the final observation included, and the other infos are the
env's. The env's spec with its kwargs is stored, so ``recover_environment()`` rebuilds the same
env; ``ref_max_score`` is the controller's mean return on the first :data:`REF_EPISODES` of the
dataset's seeds (without noise), ``ref_min_score`` that of seeded uniform random actions on the
same seeds. Minari keeps the datasets under ``MINARI_DATASETS_PATH`` (default
``~/.minari/datasets``).

Minari is an extra (``pip install "rn-gym[demos]"``): its ``hdf5`` backend only, since the
episode buffers are built here and not by its ``DataCollector`` (which would pull jax).
"""

from __future__ import annotations

import re
import warnings
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

import gymnasium as gym
import numpy as np

from rn_gym import __version__
from rn_gym.agents.datasets.aggregate import Dataset, EpisodeRecord, collect_episode, dataset_file
from rn_gym.baselines import check_controller_task, expert_for
from rn_gym.envs import check_env_kwargs, make_env, task_of
from rn_gym.evaluation.rollout import ExpertMixture
from rn_gym.policies import ControllerPolicy, RandomPolicy
from rn_gym.util.progress import progress_bar
from rn_gym.validation import check_integer

if TYPE_CHECKING:
    from minari import MinariDataset

DATASET_ID = re.compile(r"rn_gym/(?P<task>[a-z]+)/(?P<name>[-\w]+?)-v(?P<version>\d+)")
"""Our dataset ids: ``rn_gym/<task>/<name>-v<version>``."""

REF_EPISODES = 10
"""Episodes behind ``ref_min_score`` and ``ref_max_score`` (at most the dataset's)."""

EXPERT_ACTION = "expert_action"
"""The info key of the controller's own action."""


def _minari() -> Any:
    try:
        import minari
    except ImportError as exc:
        raise ValueError('datasets need Minari: pip install "rn-gym[demos]"') from exc
    return minari


def check_dataset_id(dataset_id: str, env_id: str) -> None:
    """``ValueError`` unless ``dataset_id`` reads ``rn_gym/<task>/<name>-v<N>`` with the task of ``env_id``."""
    match = DATASET_ID.fullmatch(dataset_id)
    task = task_of(env_id)
    if match is None:
        raise ValueError(
            f"dataset id {dataset_id!r} must read rn_gym/{task}/<name>-v<version>, e.g. rn_gym/{task}/demo-v0"
        )
    if match["task"] != task:
        raise ValueError(f"dataset id {dataset_id!r} names task {match['task']!r}, but {env_id} is task {task!r}")


def default_dataset_id(env_id: str, controller: str, noise: float) -> str:
    """``rn_gym/<task>/<controller>[-noise<sigma>]-v0`` (a point in sigma written ``p``: 0p1)."""
    suffix = f"-noise{noise:g}".replace(".", "p") if noise else ""
    return f"rn_gym/{task_of(env_id)}/{controller}{suffix}-v0"


def _infos(record: EpisodeRecord) -> dict[str, np.ndarray]:
    """The episode's infos as Minari stores them: one array per key over the ``len + 1`` entries."""
    keys = record.infos[0].keys()
    infos = {key: np.array([info[key] for info in record.infos]) for key in keys}
    return {**infos, EXPERT_ACTION: np.array(record.expert_actions, np.float32)}


def _buffer(record: EpisodeRecord, index: int) -> Any:
    from minari.data_collector import EpisodeBuffer

    return EpisodeBuffer(
        id=index,
        seed=record.seed,
        observations=np.array(record.observations, np.float32),
        actions=np.array(record.actions, np.float32),
        rewards=list(record.rewards),
        terminations=list(record.terminations),
        truncations=list(record.truncations),
        infos=_infos(record),
    )


def _mean_return(records: Iterable[EpisodeRecord]) -> float:
    return float(np.mean([record.episode_return for record in records]))


def check_new_dataset(dataset_id: str, env_id: str) -> None:
    """``ValueError`` unless ``dataset_id`` is ours, of ``env_id``'s task and not yet written."""
    check_dataset_id(dataset_id, env_id)
    if dataset_id in _minari().list_local_datasets():
        raise ValueError(f"dataset {dataset_id} exists already: give another --dataset-id (or delete it with minari)")


def record_demos(
    env_id: str,
    controller: str | None,
    episodes: int,
    dataset_id: str | None = None,
    seed: int = 0,
    env_kwargs: Mapping[str, Any] | None = None,
    noise: float = 0.0,
    progress: bool = False,
) -> MinariDataset:
    """Write the Minari dataset of ``controller`` (default: the task's expert) on ``env_id``."""
    check_integer(episodes, "episodes")
    check_integer(seed, "seed", low=0)
    if not np.isfinite(noise) or noise < 0:
        raise ValueError(f"noise must be a standard deviation >= 0, got {noise!r}")
    controller = controller or expert_for(task_of(env_id))
    check_controller_task(controller, task_of(env_id))
    dataset_id = dataset_id or default_dataset_id(env_id, controller, noise)
    check_new_dataset(dataset_id, env_id)
    kwargs = check_env_kwargs(dict(env_kwargs or {}), "env kwargs")
    env = make_env(env_id, kwargs)
    try:
        return _record(env, controller, episodes, dataset_id, seed, noise, progress)
    finally:
        env.close()


def _record(
    env: gym.Env, controller: str, episodes: int, dataset_id: str, seed: int, noise: float, progress: bool
) -> MinariDataset:
    expert = ControllerPolicy.for_env(controller, env)
    rng = np.random.default_rng(seed)
    seeds: Iterable[int] = range(seed, seed + episodes)
    if progress:
        seeds = progress_bar(seeds, desc=f"demos {controller}", unit="episode")
    records = [collect_episode(env, ExpertMixture(expert, noise=noise, rng=rng), s) for s in seeds]
    ref_seeds = range(seed, seed + min(episodes, REF_EPISODES))
    clean = (
        [collect_episode(env, ExpertMixture(expert, rng=rng), s) for s in ref_seeds]
        if noise
        else records[: len(ref_seeds)]
    )
    uniform = RandomPolicy(env.action_space, seed)
    random = [collect_episode(env, ExpertMixture(expert, uniform, 0.0, rng=rng), s) for s in ref_seeds]
    noisy = f" with Gaussian noise of standard deviation {noise:g} on the executed actions" if noise else ""
    return write_records(
        dataset_id,
        records,
        env,
        algorithm_name=f"{controller} (rn-gym {__version__} analytic controller){noisy}",
        description=(
            f"{episodes} episodes of the analytic controller {controller} on "
            f"{env.spec.id if env.spec else env}, reset seeds {seed} to {seed + episodes - 1}{noisy}; "
            f"infos['{EXPERT_ACTION}'] holds the controller's own action at each observation. "
            f"Written by rn-gym {__version__}."
        ),
        ref_scores=(_mean_return(random), _mean_return(clean)),
    )


def write_records(
    dataset_id: str,
    records: list[EpisodeRecord],
    env: gym.Env,
    algorithm_name: str,
    description: str,
    ref_scores: tuple[float, float] | None = None,
) -> MinariDataset:
    """Minari dataset ``dataset_id`` of ``records`` (episodes of ``env``), with ``ref_scores``
    (``ref_min_score``, ``ref_max_score``, each the mean of :data:`REF_EPISODES` returns) when given."""
    scores = (
        {}
        if ref_scores is None
        else {
            "ref_min_score": ref_scores[0],
            "ref_max_score": ref_scores[1],
            "num_episodes_average_score": min(len(records), REF_EPISODES),
        }
    )
    with warnings.catch_warnings():  # Minari's advice to give an author email and a code permalink
        warnings.simplefilter("ignore", UserWarning)
        return _minari().create_dataset_from_buffers(
            dataset_id=dataset_id,
            buffer=[_buffer(record, i) for i, record in enumerate(records)],
            env=env,
            eval_env=env,
            algorithm_name=algorithm_name,
            author="rn-gym",
            requirements=[f"rn-gym=={__version__}"],
            description=description,
            **scores,
        )


def _env_of(spec: gym.envs.registration.EnvSpec | None) -> str:
    return "an unknown env" if spec is None else f"{spec.id} with kwargs {spec.kwargs}"


def open_dataset(dataset_id: str) -> MinariDataset:
    """The Minari dataset ``dataset_id``; ``ValueError`` naming the local ones when there is none."""
    minari = _minari()
    try:
        return minari.load_dataset(dataset_id)
    except (FileNotFoundError, ValueError) as exc:
        local = sorted(minari.list_local_datasets())
        raise ValueError(f"no dataset {dataset_id} (local Minari datasets: {', '.join(local) or 'none'})") from exc


def check_dataset_of(dataset: MinariDataset, dataset_id: str, env: gym.Env) -> None:
    """``ValueError`` unless ``dataset`` was recorded on ``env`` (the same env id and kwargs)."""
    theirs, own = _env_of(dataset.spec.env_spec), _env_of(env.spec)
    if theirs != own:
        raise ValueError(f"dataset {dataset_id} holds episodes of {theirs}, not of {own}")


def load_demos(dataset_id: str, env: gym.Env) -> Dataset:
    """The (observation, expert action) pairs of Minari dataset ``dataset_id``, checked to be of
    ``env`` (the same env id and kwargs)."""
    dataset = open_dataset(dataset_id)
    check_dataset_of(dataset, dataset_id, env)
    data = Dataset()
    for episode in dataset.iterate_episodes():
        data.add(episode.observations[:-1], episode.infos[EXPERT_ACTION][:-1], 0)
    data.check_fits(env, f"dataset {dataset_id}")
    return data


def is_dataset_id(source: str) -> bool:
    """Whether ``source`` names a Minari dataset of ours rather than a file or a run folder."""
    return DATASET_ID.fullmatch(source) is not None and not Path(source).exists()


def check_dataset_source(source: str) -> str:
    """``source`` as a run records it: a Minari dataset id as given, a file or folder resolved;
    ``ValueError`` where neither exists."""
    if is_dataset_id(source):
        return source
    try:
        return str(dataset_file(Path(source)).resolve())
    except ValueError as exc:
        raise ValueError(f"{exc}, or a Minari dataset id rn_gym/<task>/<name>-v<version>") from exc


def load_dataset(source: str, env: gym.Env) -> Dataset:
    """The expert-labelled pairs of ``source`` (a Minari dataset id, a ``dataset.npz`` or an
    imitation run folder), checked against ``env``."""
    if is_dataset_id(source):
        return load_demos(source, env)
    return Dataset.load(dataset_file(Path(source)), env)
