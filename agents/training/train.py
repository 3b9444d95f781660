"""Train a Stable-Baselines3 agent on an rn-gym env into a run folder (`rn-gym train`), and go on
with a run that stopped or needs more steps (`rn-gym train --resume`).

The files of a run folder are listed in :mod:`rn_gym.agents.training.run_folder`. Nothing is lost: a run
that fails or is interrupted saves the model it had (and its replay buffer), evaluations and
monitor logs of a resumed run are added to those before, and a resume continues the timestep
counter of the latest model to the run's ``n_timesteps``. A crash that saves nothing (SIGKILL)
loses what was trained since the last checkpoint, at most ``checkpoint_freq`` steps or
``checkpoint_s`` seconds; a run that crashed before its first checkpoint starts again on resume.
"""

from __future__ import annotations

import contextlib
import dataclasses
import inspect
import sys
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import TYPE_CHECKING, Any

import gymnasium as gym
import numpy as np
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.callbacks import BaseCallback, EvalCallback
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm
from stable_baselines3.common.vec_env import VecEnv
from tqdm import tqdm

from rn_gym.agents.training.config import TrainConfig, algo_class, config_from_record
from rn_gym.agents.training.expert_start import CriticWarmup, preload_demos, start_from
from rn_gym.agents.training.learning_curve import CurveCallback
from rn_gym.agents.training.run_folder import (
    BEST_MODEL,
    CHECKPOINTS,
    CONFIG,
    CURVE,
    INIT_ENV_STEPS,
    NPZ_ERRORS,
    TRAINED_TIMESTEPS,
    append_command,
    checkpoint_file,
    clear_run,
    latest_model,
    learn_and_save,
    load_model,
    monitor_dir,
    next_segment,
    open_run,
    read_record,
    replay_buffer_file,
    save_model,
    saved_models,
    saved_timesteps,
    write_record,
)
from rn_gym.util.progress import progress_bar
from rn_gym.validation import UsageError, refusing

if TYPE_CHECKING:
    from rn_gym.agents.imitation.config import ImitationConfig

EVAL_SEED_OFFSET = 10_000  # the evaluation env's seeds stay clear of the training envs'
"""config.yaml: the steps the final model trained, beside the ``n_timesteps`` asked for (PPO
ends on whole rollouts: ``n_steps * n_envs`` may carry it past)."""


class ProgressBar(BaseCallback):
    """A bar over the run's timesteps, from where a resumed run starts (silent off a terminal)."""

    def __init__(self, total: int) -> None:
        super().__init__()
        self.total = total
        self.bar: tqdm | None = None

    def _on_training_start(self) -> None:
        self.bar = progress_bar(
            total=self.total, initial=self.model.num_timesteps, desc="train", unit="step", smoothing=0.05
        )

    def _on_step(self) -> bool:
        assert self.bar is not None
        self.bar.update(min(self.num_timesteps, self.total) - self.bar.n)  # SB3 ends on a full rollout
        return True

    def _on_training_end(self) -> None:
        assert self.bar is not None
        self.bar.close()


class Checkpoints(BaseCallback):
    """A checkpoint of the model (with its replay buffer) once ``steps`` timesteps or ``seconds``
    of wall time have passed since the last one or since training started, whichever comes
    first: a crash (a SIGKILL, a lost node) costs at most that much. Each is written whole
    (:func:`~rn_gym.agents.training.run_folder.save_model`), so the newest is always one to go on from."""

    def __init__(self, run_dir: Path, algo: str, steps: int, seconds: float) -> None:
        super().__init__()
        self.run_dir, self.algo, self.steps, self.seconds = run_dir, algo, steps, seconds
        self._last = (0, 0.0)

    def _on_training_start(self) -> None:
        (self.run_dir / CHECKPOINTS).mkdir(exist_ok=True)
        self._last = (self.num_timesteps, time.monotonic())

    def _on_step(self) -> bool:
        steps, started = self._last
        if self.num_timesteps - steps >= self.steps or time.monotonic() - started >= self.seconds:
            save_model(self.model, checkpoint_file(self.run_dir, self.algo, self.num_timesteps))
            self._last = (self.num_timesteps, time.monotonic())
        return True


class TaskMetrics(BaseCallback):
    """Logs each finished episode's ``info["peak_base_deviation_deg"]`` (mean per log interval) as
    ``rollout/peak_base_deviation_deg``, the benchmark's score next to SB3's own
    ``rollout/success_rate`` (from ``info["is_success"]``)."""

    def _on_step(self) -> bool:
        for info, done in zip(self.locals["infos"], self.locals["dones"], strict=True):
            if done:
                self.logger.record_mean("rollout/peak_base_deviation_deg", info["peak_base_deviation_deg"])
        return True


class ResumableEval(EvalCallback):
    """SB3's EvalCallback, made to keep what a run folder already holds and to end on an evaluation.

    SB3 starts ``evaluations.npz`` afresh and its best reward at minus infinity: a resumed run
    would overwrite the evaluations before it, and its first evaluation would replace
    ``best_model.zip`` whatever its score. This one starts from the saved arrays and their best
    mean reward. It also evaluates at the end of training when the last evaluation is older, so
    every finished run, however short, has evaluations of its final model. Its best model is
    written whole (:func:`~rn_gym.agents.training.run_folder.save_model`), unlike SB3's."""

    def __init__(self, eval_env: VecEnv, run_dir: Path, **kwargs: Any) -> None:
        super().__init__(eval_env, log_path=str(run_dir), best_model_save_path=None, **kwargs)
        self.run_dir = run_dir
        path = Path(f"{self.log_path}.npz")
        if not path.exists():
            return
        try:
            with np.load(path) as saved:
                self.evaluations_timesteps = saved["timesteps"].tolist()
                self.evaluations_results = saved["results"].tolist()
                self.evaluations_length = saved["ep_lengths"].tolist()
                if "successes" in saved:
                    self.evaluations_successes = saved["successes"].tolist()
                self.best_mean_reward = float(np.max(np.mean(saved["results"], axis=1)))
        except NPZ_ERRORS as exc:
            raise UsageError(f"{path} is not the evaluations of a run: {exc}") from exc  # a check, in the work

    def _on_step(self) -> bool:
        best = self.best_mean_reward
        go_on = super()._on_step()
        if self.best_mean_reward > best:
            save_model(self.model, self.run_dir / BEST_MODEL, replay_buffer=False)
        return go_on

    def _on_training_end(self) -> None:
        if self.evaluations_timesteps[-1:] != [self.num_timesteps]:
            self.eval_freq, period = 1, self.eval_freq  # every call is an evaluation call
            self._on_step()
            self.eval_freq = period


def _new_model(config: TrainConfig, seed: int, verbose: int) -> BaseAlgorithm:
    """``config.algo`` built on envs that write nothing, before the run folder exists, so that
    hyperparameter values SB3 refuses leave no folder behind (:func:`_learn` gives it the run's
    envs)."""
    cls = algo_class(config.algo)
    env = make_vec_env(config.env_id, config.n_envs, env_kwargs=config.env_kwargs)
    try:
        return cls(env=env, seed=seed, verbose=verbose, **_sized_to_run(cls, config))
    except (AssertionError, TypeError, ValueError) as exc:
        env.close()
        raise ValueError(f"{cls.__name__} refused the configuration: {exc}") from exc


def _sized_to_run(cls: type[BaseAlgorithm], config: TrainConfig) -> dict[str, Any]:
    """``config.algo_kwargs`` with an off-policy replay buffer no larger than the run's steps,
    ``min(buffer_size, n_timesteps)``: a buffer never holds more transitions than the run makes,
    and SB3 allocates the whole buffer up front (SAC's default 1e6, or a 3e5 of a config, for a
    2e4-step run). Left as configured when demonstrations are preloaded into it (``--demos``)."""
    if not issubclass(cls, OffPolicyAlgorithm) or config.demos is not None:
        return config.algo_kwargs
    default = inspect.signature(cls.__init__).parameters["buffer_size"].default
    configured = config.algo_kwargs.get("buffer_size", default)
    return {**config.algo_kwargs, "buffer_size": min(configured, config.n_timesteps)}


def _load_model(config: TrainConfig, model_path: Path, verbose: int) -> BaseAlgorithm:
    """The saved model at ``model_path`` with, for an off-policy algorithm, the replay buffer
    saved with it: without it the run would go on from an empty buffer, a different run."""
    cls = algo_class(config.algo)
    buffer = replay_buffer_file(model_path)
    if issubclass(cls, OffPolicyAlgorithm) and not buffer.is_file():
        raise ValueError(
            f"{buffer} is missing: {cls.__name__} cannot go on from {model_path} without its replay buffer"
        )
    model = load_model(cls, model_path, verbose=verbose)
    if isinstance(model, OffPolicyAlgorithm):
        try:
            model.load_replay_buffer(buffer)
        except Exception as exc:
            raise ValueError(f"{buffer} cannot be loaded as a replay buffer: {exc}") from exc
    return model


def _callbacks(
    run_dir: Path, config: TrainConfig, eval_env: VecEnv, curve_env: gym.Env, verbose: int
) -> list[BaseCallback]:
    """Evaluation, learning curve (its env steps counting an ``--init`` source's), checkpoints
    (with the replay buffer, on a step or time budget), progress bar, task metrics and the
    critic's warm-up; SB3 counts the evaluation's period in calls, each of which is ``n_envs``
    steps."""
    steps_before = int(read_record(run_dir).get(INIT_ENV_STEPS, 0))

    def calls(steps: int) -> int:
        return max(steps // config.n_envs, 1)

    return [
        ResumableEval(
            eval_env,
            run_dir,
            n_eval_episodes=config.n_eval_episodes,
            eval_freq=calls(config.eval_freq),
            verbose=verbose,
        ),
        Checkpoints(run_dir, config.algo, config.checkpoint_freq, config.checkpoint_s),
        ProgressBar(config.n_timesteps),
        TaskMetrics(),
        *([CriticWarmup(config.critic_warmup_steps)] if config.critic_warmup_steps else []),
        *([CurveCallback(run_dir / CURVE, curve_env, config.curve_freq, steps_before)] if config.curve_freq else []),
    ]


def _learn(model: BaseAlgorithm, run_dir: Path, config: TrainConfig, seed: int) -> None:
    """Train ``model`` in ``run_dir`` up to ``config.n_timesteps`` steps in all, then save it as
    the final model; on any exception (a Ctrl-C included) save it as the interrupted model first.

    Each invocation's training envs write their own Monitor files and start from their own seeds
    (a resume does not replay the first episodes); the evaluation env's seeds stay the same, so
    evaluations before and after a resume compare."""
    import torch

    torch.set_num_threads(config.torch_threads)
    build_env = model.get_env()  # the envs _new_model built it on: closed before the run's are made
    if build_env is not None:
        build_env.close()
    segment = next_segment(run_dir)
    env = make_vec_env(
        config.env_id,
        config.n_envs,
        seed=seed + segment * config.n_envs,
        monitor_dir=str(monitor_dir(run_dir, segment)),
        env_kwargs=config.env_kwargs,
    )
    eval_env = make_vec_env(config.env_id, 1, seed=seed + EVAL_SEED_OFFSET, env_kwargs=config.env_kwargs)
    curve_env = gym.make(config.env_id, **config.env_kwargs)
    try:
        model.set_env(env)
        model.tensorboard_log = str(run_dir / "tb")
        callbacks = _callbacks(run_dir, config, eval_env, curve_env, model.verbose)  # they read the folder first
        learn_and_save(
            model,
            run_dir,
            lambda: model.learn(
                config.n_timesteps - model.num_timesteps, reset_num_timesteps=segment == 0, callback=callbacks
            ),
            lambda path: (
                f"training stopped at {model.num_timesteps} steps: the model so far is in {path}; "
                f"go on with rn-gym train --resume {run_dir}"
            ),
        )
        write_record(run_dir, {**read_record(run_dir), TRAINED_TIMESTEPS: model.num_timesteps})
    finally:
        env.close()
        eval_env.close()
        curve_env.close()


def _start(model: BaseAlgorithm, config: TrainConfig, seed: int) -> dict[str, int]:
    """An expert start (:mod:`rn_gym.agents.training.expert_start`): the ``init`` policy, the ``demos``
    in the replay buffer; before the run folder exists, so a refused source leaves none. Returns
    what the run records of it: the env steps spent before it (the source's, ``init_env_steps``),
    which its learning curve counts."""
    spent = {}
    if config.init is not None:
        spent[INIT_ENV_STEPS] = start_from(model, config, seed)
    if config.demos is not None:
        env = gym.make(config.env_id, **config.env_kwargs)
        try:
            preload_demos(model, config.demos, env)
        finally:
            env.close()
    return spent


Prepared = tuple[Callable[[Path], None], dict[str, int]]
"""What a method's learner gives, its model built and checked before the run folder exists: how
to train in a run folder, and what the run spent before it (recorded in ``config.yaml``)."""


def train(
    config: TrainConfig | ImitationConfig,
    seed: int,
    root: Path = Path("runs"),
    verbose: int = 0,
    command: str | None = None,
    name: str | None = None,
) -> Path:
    """Train ``config.algo`` on ``config.env_id`` with ``seed`` in a new run folder under
    ``root`` (named ``name`` when given); returns the folder. An RL configuration trains by
    SB3's ``learn``, an imitation one by its rounds (:mod:`rn_gym.agents.imitation.rounds`);
    either way the model is built first, so that a refusal leaves no folder. ``command``
    (default: this process's ``sys.argv``) goes to its ``command.txt``, as each resume's does."""
    with _learner(config, seed, verbose) as (learn, spent):
        run_dir = open_run(config, seed, root, name, command, spent)
        learn(run_dir)
    return run_dir


def _learner(
    config: TrainConfig | ImitationConfig, seed: int, verbose: int
) -> contextlib.AbstractContextManager[Prepared]:
    """The learner of ``config``'s kind of method."""
    if isinstance(config, TrainConfig):
        return _rl_learner(config, seed, verbose)
    from rn_gym.agents.imitation.rounds import imitation_learner

    return imitation_learner(config, seed, verbose)


@contextlib.contextmanager
def _rl_learner(config: TrainConfig, seed: int, verbose: int) -> Iterator[Prepared]:
    """The RL learner: the model built, and started from its expert (``init``, ``demos``)."""
    with refusing():
        model = _new_model(config, seed, verbose)
        spent = _start(model, config, seed)
    yield (lambda run_dir: _learn(model, run_dir, config, seed)), spent


def _resumed_total(run_dir: Path, recorded: int, requested: int | None, done: int) -> int:
    """The run's total steps after a resume: its own, or ``requested`` when that raises it;
    ``ValueError`` when it would lower it or leave nothing to train."""
    if requested is not None and requested < recorded:
        raise ValueError(f"--timesteps with --resume can only raise the run's total ({recorded}), got {requested}")
    total = recorded if requested is None else requested
    if done >= total:
        raise ValueError(
            f"{run_dir} has trained {done} of its {total} steps: give --timesteps above {done} to train on"
        )
    return total


def _start_again(run_dir: Path, config: TrainConfig, seed: int, verbose: int) -> BaseAlgorithm:
    """A new model for a run that stopped before it saved one (a crash before its first
    checkpoint), built like the run's first: what the run had written is removed, its
    ``config.yaml`` and ``command.txt`` kept, and it trains from its first step."""
    model = _new_model(config, seed, verbose)
    _start(model, config, seed)
    clear_run(run_dir)
    print(f"{run_dir} holds no model: training it again from its first step", file=sys.stderr)
    return model


def resume(run_dir: Path, n_timesteps: int | None = None, verbose: int = 0, command: str | None = None) -> Path:
    """Go on with the run in ``run_dir`` from its latest model (:func:`~rn_gym.agents.training.run_folder.latest_model`)
    with the configuration of its ``config.yaml``, up to its ``n_timesteps``, or up to
    ``n_timesteps`` when that raises it (the new total is recorded); a run that holds no model
    starts again from its first step. Everything is checked before anything is written."""
    with refusing():
        record = read_record(run_dir)
        recorded = config_from_record(record)
        seed = record.get("seed")
        if isinstance(seed, bool) or not isinstance(seed, int):
            raise ValueError(f"{run_dir / CONFIG} records no integer seed")
        model_path = latest_model(run_dir) if saved_models(run_dir) else None
        done = 0 if model_path is None else saved_timesteps(model_path)
        total = _resumed_total(run_dir, recorded.n_timesteps, n_timesteps, done)
        config = dataclasses.replace(recorded, n_timesteps=total)  # a raise keeps every check of the record
        if model_path is None:
            model = _start_again(run_dir, config, seed, verbose)
        else:
            model = _load_model(config, model_path, verbose)
    if total != recorded.n_timesteps:
        write_record(run_dir, {**record, "n_timesteps": total})
    append_command(run_dir, command)
    _learn(model, run_dir, config, seed)
    return run_dir
