"""The files of a run folder, named in one place: ``rn-gym train`` writes them, ``rn-gym train
--resume`` and ``rn-gym evaluate --model`` read them back.

A run folder ``runs/<env>_<algo>_seed<seed>_<time>/`` holds:

- ``config.yaml``: the resolved configuration, seed and package versions, and once trained the
  steps the final model took (``trained_timesteps``, beside the ``n_timesteps`` asked for);
- ``command.txt``: the command line of each invocation (the first, then each resume), one a line;
- ``monitor/``: SB3 Monitor CSVs of the first invocation, ``monitor/resume<k>/`` those of the
  k-th resume (Monitor overwrites its file, so each invocation writes its own);
- ``tb/``: TensorBoard logs (a resume continues the same curve);
- ``evaluations.npz`` and ``best_model.zip``: the evaluations of every invocation, in order, and
  the best evaluated model;
- ``dataset.npz`` (imitation runs): the aggregated observations and expert actions;
- ``curve.jsonl``: the learning curve, one line per point: the run's env steps and its scores on
  the same fixed validation episodes (appended, a resume goes on with it);
- ``checkpoints/``: ``<algo>_<steps>_steps.zip``, with ``<algo>_replay_buffer_<steps>_steps.pkl``
  for off-policy algorithms (SAC, TD3), every ``checkpoint_freq`` steps or ``checkpoint_s``
  seconds, whichever comes first;
- ``final_model.zip`` at the end, ``interrupted_model.zip`` when training stopped early (a Ctrl-C
  or an error), each with ``<name>_replay_buffer.pkl`` for off-policy algorithms.

Models, replay buffers, checkpoints and ``config.yaml`` are written whole or not at all
(:func:`write_whole`): a crash while saving leaves no half file for a resume to trip on, and a
Ctrl-C while saving waits for it.
"""

from __future__ import annotations

import contextlib
import io
import itertools
import json
import shlex
import shutil
import signal
import sys
import time
import zipfile
import zlib
from collections.abc import Callable, Iterator, Mapping
from importlib import metadata
from pathlib import Path
from typing import TYPE_CHECKING, Any, Protocol

import yaml

from rn_gym.agents.signals import handled, stopped
from rn_gym.util.files import whole_file, write_text_whole
from rn_gym.util.yaml_text import load_yaml

if TYPE_CHECKING:
    from stable_baselines3.common.base_class import BaseAlgorithm


CONFIG = "config.yaml"
COMMAND = "command.txt"
MONITOR = "monitor"
CHECKPOINTS = "checkpoints"
BEST_MODEL = "best_model.zip"
CURVE = "curve.jsonl"
INIT_ENV_STEPS = "init_env_steps"  # config.yaml: env steps the --init source had spent
TRAINED_TIMESTEPS = "trained_timesteps"  # config.yaml: the timesteps the final model had learned
NPZ_ERRORS = (OSError, KeyError, ValueError, EOFError, zipfile.BadZipFile, zlib.error)
"""What reading a damaged ``.npz`` (evaluations, an imitation run's dataset) raises, from NumPy's
loader, ``zipfile`` or ``zlib``."""


def model_file(run_dir: Path, name: str) -> Path:
    """``<name>_model.zip`` of ``run_dir`` (``final``, ``interrupted``)."""
    return run_dir / f"{name}_model.zip"


@contextlib.contextmanager
def _interrupts_deferred() -> Iterator[None]:
    """A Ctrl-C (SIGINT, as Ray's cancellation raises it too) received meanwhile is raised at the
    end, as ``KeyboardInterrupt``, rather than where it arrives; only the main thread handles
    signals (:func:`rn_gym.agents.signals.handled`)."""
    received: list[int] = []
    with handled(signal.SIGINT, lambda signum, frame: received.append(signum)):
        yield
    if received:
        raise KeyboardInterrupt("interrupted while saving; the file was written first")


def write_whole(path: Path, write: Callable[[io.BytesIO], object]) -> None:
    """Write to ``path`` what ``write`` puts in a buffer, whole or not at all: the file appears by
    a rename once written (a crash leaves the old one or none, never part of one), and a Ctrl-C
    meanwhile waits until it is written."""
    buffer = io.BytesIO()
    with _interrupts_deferred(), whole_file(path) as partial:
        write(buffer)
        partial.write_bytes(buffer.getvalue())


def save_model(model: BaseAlgorithm, path: Path, replay_buffer: bool = True) -> None:
    """Save ``model`` to ``path`` with, for an off-policy algorithm, its replay buffer beside it
    (:func:`replay_buffer_file`; not with ``replay_buffer`` false, for a best model no run goes
    on from); each file whole or not at all (:func:`write_whole`)."""
    from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm

    write_whole(path, model.save)
    if replay_buffer and isinstance(model, OffPolicyAlgorithm):
        write_whole(replay_buffer_file(path), model.save_replay_buffer)


def learn_and_save(
    model: BaseAlgorithm, run_dir: Path, learn: Callable[[], object], note: Callable[[Path], str]
) -> None:
    """The end of every run: ``learn()``, then ``model`` saved as the final model; on any
    exception (a Ctrl-C included) saved first as the interrupted model, and the exception
    raised again with ``note(path)`` (:func:`rn_gym.agents.signals.stopped`)."""
    try:
        learn()
    except BaseException as exc:
        path = model_file(run_dir, "interrupted")
        save_model(model, path)
        stopped(exc, note(path))
    save_model(model, model_file(run_dir, "final"))


def load_model(cls: type[BaseAlgorithm], path: Path, **kwargs: Any) -> BaseAlgorithm:
    """``cls.load(path, **kwargs)``; ``ValueError`` naming ``path`` when it cannot be read as
    such a model (a damaged zip fails in zipfile, torch or pickle, each its own way)."""
    try:
        return cls.load(path, **kwargs)
    except Exception as exc:
        raise ValueError(f"{path} cannot be loaded as a {cls.__name__} model: {exc}") from exc


def new_run_dir(root: Path, env_id: str, algo: str, seed: int, name: str | None = None) -> Path:
    """A fresh run folder under ``root``: ``name`` when given (``FileExistsError`` if it exists),
    else named by env, algorithm, seed and start time (with ``-2``, ``-3``, ... when a run of the
    same name started in the same second)."""
    root.mkdir(parents=True, exist_ok=True)
    if name is not None:
        (root / name).mkdir()
        return root / name
    env_name = env_id.split("/")[-1]
    base = root / f"{env_name}_{algo}_seed{seed}_{time.strftime('%Y%m%d-%H%M%S')}"
    for suffix in itertools.count(1):
        run_dir = base if suffix == 1 else base.with_name(f"{base.name}-{suffix}")
        try:
            run_dir.mkdir()
        except FileExistsError:
            continue
        return run_dir
    raise AssertionError("unreachable")


class RunConfig(Protocol):
    """What a run folder takes of a run's configuration (an RL ``TrainConfig``, an ``ImitationConfig``)."""

    @property
    def algo(self) -> str: ...

    @property
    def env_id(self) -> str: ...

    def as_dict(self) -> dict[str, Any]: ...


def open_run(
    config: RunConfig,
    seed: int,
    root: Path,
    name: str | None = None,
    command: str | None = None,
    spent: Mapping[str, int] | None = None,
) -> Path:
    """The folder of a new run, of every kind, under ``root`` (:func:`new_run_dir`): its
    ``config.yaml`` (the configuration, what was ``spent`` before it, the seed, the versions) and
    its first ``command.txt`` line (:func:`append_command`)."""
    run_dir = new_run_dir(root, config.env_id, config.algo, seed, name)
    write_record(run_dir, {**config.as_dict(), **(spent or {}), "seed": seed, "versions": run_versions()})
    append_command(run_dir, command)
    return run_dir


def run_versions() -> dict[str, str]:
    """The versions that decide what a run computes, recorded with its configuration."""
    return {pkg: metadata.version(pkg) for pkg in ("rn-gym", "stable-baselines3", "torch", "gymnasium", "pybullet")}


def read_record(run_dir: Path) -> dict[str, Any]:
    """The ``config.yaml`` of ``run_dir``; ``ValueError`` naming ``run_dir`` unless it is a run folder."""
    if not run_dir.is_dir():
        raise ValueError(f"no run folder {run_dir}: give a folder made by rn-gym train")
    path = run_dir / CONFIG
    if not path.is_file():
        raise ValueError(f"{run_dir} is not a run folder of rn-gym train: it holds no {CONFIG}")
    record = load_yaml(path.read_text())
    if not isinstance(record, dict):
        raise ValueError(f"{path} holds no run configuration")
    return record


def write_record(run_dir: Path, record: dict[str, Any]) -> None:
    """Write ``record`` as the ``config.yaml`` of ``run_dir``."""
    write_text_whole(run_dir / CONFIG, yaml.safe_dump(record, sort_keys=False))


def clear_run(run_dir: Path) -> None:
    """Remove everything training wrote in ``run_dir`` but its ``config.yaml`` and ``command.txt``,
    for a run that starts again from its first step."""
    for path in run_dir.iterdir():
        if path.is_dir():
            shutil.rmtree(path)
        elif path.name not in (CONFIG, COMMAND):
            path.unlink()


def append_command(run_dir: Path, command: str | None = None) -> None:
    """Add the command line of this invocation (default: this process's ``sys.argv``, shell-quoted)
    to ``command.txt``."""
    with (run_dir / COMMAND).open("a") as file:
        file.write((command or shlex.join(sys.argv)) + "\n")


def next_segment(run_dir: Path) -> int:
    """The number of this invocation's training segment: 0 for a new run, k for its k-th resume."""
    monitor = run_dir / MONITOR
    return 1 + sum(1 for _ in monitor.glob("resume*")) if monitor.exists() else 0


def monitor_dir(run_dir: Path, segment: int) -> Path:
    """Where the training envs of ``segment`` write their Monitor CSVs."""
    return run_dir / MONITOR if segment == 0 else run_dir / MONITOR / f"resume{segment}"


def saved_timesteps(model_path: Path) -> int:
    """The ``num_timesteps`` a Stable-Baselines3 model ``.zip`` was saved at, read from its JSON
    ``data`` member without loading the model."""
    try:
        with zipfile.ZipFile(model_path) as archive:
            return int(json.loads(archive.read("data"))["num_timesteps"])
    except (OSError, KeyError, ValueError, zipfile.BadZipFile) as exc:
        raise ValueError(f"{model_path} is not a Stable-Baselines3 model: {exc}") from exc


def checkpoint_file(run_dir: Path, algo: str, timesteps: int) -> Path:
    """The checkpoint ``checkpoints/<algo>_<timesteps>_steps.zip`` of ``run_dir`` (SB3's naming)."""
    return run_dir / CHECKPOINTS / f"{algo}_{timesteps}_steps.zip"


def saved_models(run_dir: Path) -> list[Path]:
    """The models of ``run_dir`` a resume can go on from: ``interrupted_model.zip``,
    ``final_model.zip`` and the checkpoints, those that exist (not ``best_model.zip``)."""
    candidates = [path for path in (model_file(run_dir, "interrupted"), model_file(run_dir, "final")) if path.is_file()]
    return candidates + sorted((run_dir / CHECKPOINTS).glob("*_steps.zip"))


def latest_model(run_dir: Path) -> Path:
    """The model of ``run_dir`` saved at the most timesteps among :func:`saved_models` (the
    first of them on a tie): after an interruption the interrupted model, after a finished run
    its final model, after a crash (no model saved at the end) the newest checkpoint."""
    candidates = saved_models(run_dir)
    if not candidates:
        raise ValueError(
            f"{run_dir} holds no model: no interrupted_model.zip, final_model.zip or {CHECKPOINTS}/*_steps.zip"
        )
    return max(candidates, key=saved_timesteps)


def replay_buffer_file(model_path: Path) -> Path:
    """The replay buffer saved with ``model_path``: ``<name>_replay_buffer.pkl`` next to
    ``<name>_model.zip``, SB3's ``<algo>_replay_buffer_<steps>_steps.pkl`` next to the checkpoint
    ``<algo>_<steps>_steps.zip``."""
    stem = model_path.stem
    if stem.endswith("_model"):
        return model_path.with_name(stem.removesuffix("_model") + "_replay_buffer.pkl")
    return model_path.with_name(stem.replace("_", "_replay_buffer_", 1) + ".pkl")
