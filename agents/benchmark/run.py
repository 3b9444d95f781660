"""One run of a benchmark grid, start to summary: train (or go on with an interrupted run), then
evaluate with the side-by-side protocol (:mod:`rn_gym.agents.scoring.side_by_side`) on the grid's test
episodes. :func:`execute_run` is what a Ray worker executes; it needs only the run's spec and the
folder of the grid's run folders.

A run folder ``<runs>/<run id>/`` is an ordinary ``rn-gym train`` folder. An RL run found there
without its summary goes on from its latest model (``rn-gym train --resume``), or is only
evaluated when it had finished training; an imitation run that had not finished starts again
(imitation runs cannot resume). A run that starts from another (``init``, ``demos``) reads that
run's folder: on a cluster, the run folders must be on storage every worker reads.
"""

from __future__ import annotations

import contextlib
import dataclasses
import os
import platform
import shutil
import signal
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np

from rn_gym.agents.benchmark.grid import Evaluation, RunSpec
from rn_gym.agents.signals import handled
from rn_gym.agents.training.learning_curve import read_curve
from rn_gym.agents.training.run_folder import (
    CURVE,
    INIT_ENV_STEPS,
    latest_model,
    model_file,
    read_record,
    saved_models,
    saved_timesteps,
)

CPU_SPENT = "benchmark_cpu_s.txt"
"""In a trained run's folder: the CPU seconds of each invocation that worked on it, one a line, so
that a run gone on with after an interruption counts the CPU of its earlier part too."""
DATASETS = "minari"
"""The folder of the run folders' root that holds the Minari datasets the imitation runs write."""
LOG = "run.log"


def finished_training(run_dir: Path) -> bool:
    """Whether ``run_dir`` holds a model trained to the end (its ``final_model.zip``; an
    imitation run writes its dataset before it)."""
    return model_file(run_dir, "final").is_file()


def _sources(spec: RunSpec, runs: Path) -> Any:
    """The run's configuration with its ``init`` the run folder it starts from and its ``demos``
    the Minari dataset that run wrote."""
    from rn_gym.agents.imitation.rounds import MINARI_ID

    for run_id in spec.needs:
        if not finished_training(runs / run_id):
            raise RuntimeError(f"{spec.run_id} starts from {run_id}, whose run folder holds no final model")
    changes: dict[str, str] = {}
    if spec.init is not None:
        changes["init"] = str(runs / spec.init)
    if spec.demos is not None:
        record = runs / spec.demos / MINARI_ID
        if not record.is_file():
            raise RuntimeError(f"{spec.run_id} preloads the dataset of {spec.demos}, which wrote none (no {MINARI_ID})")
        changes["demos"] = record.read_text().strip()
    return dataclasses.replace(spec.config, **changes)


def _trained_steps(run_dir: Path) -> int | None:
    """The timesteps of the run's latest model; ``None`` when it holds none, ``ValueError`` when
    a model file there cannot be read (the folder is then left as it is, for its owner to see)."""
    return saved_timesteps(latest_model(run_dir)) if saved_models(run_dir) else None


def _start_clean(spec: RunSpec, run_dir: Path) -> None:
    """Remove what a run that must start again left: its folder and, for an imitation run, the
    dataset it may have written (Minari refuses to write an id that exists)."""
    shutil.rmtree(run_dir)
    if spec.kind == "imitation":
        from rn_gym.agents.imitation.rounds import run_dataset_id

        with contextlib.suppress(ImportError, FileNotFoundError, ValueError):
            import minari

            minari.delete_dataset(run_dataset_id(spec.env_id, spec.run_id))


def _train(spec: RunSpec, runs: Path) -> Path:
    """The run's folder with its final model: trained, gone on with, or found finished."""
    from rn_gym.agents.training.train import resume, train

    run_dir = runs / spec.run_id
    command = f"rn-gym benchmark (run {spec.run_id})"
    if run_dir.exists() and finished_training(run_dir):
        return run_dir
    if run_dir.exists():
        steps = _trained_steps(run_dir) if spec.kind == "rl" else None
        if steps is not None and steps >= spec.config.n_timesteps:
            return run_dir  # stopped after its last step (in the final evaluation): nothing to train
        if steps:
            return resume(run_dir, command=command)
        _start_clean(spec, run_dir)  # before its first step, or an imitation run (they cannot resume)
    return train(_sources(spec, runs), spec.seed, runs, command=command, name=spec.run_id)


def _curve(run_dir: Path) -> list[dict[str, Any]]:
    path = run_dir / CURVE
    return read_curve(path) if path.is_file() else []


def _env_steps(run_dir: Path) -> int:
    """The env steps the run spent learning, its ``init`` source's included: its last curve
    point's, else its latest model's timesteps plus the source's."""
    curve = _curve(run_dir)
    if curve:
        return int(curve[-1]["env_steps"])
    return saved_timesteps(latest_model(run_dir)) + int(read_record(run_dir).get(INIT_ENV_STEPS, 0))


def _evaluations(run_dir: Path) -> dict[str, list[float]]:
    """SB3's evaluations during training (``evaluations.npz`` of an RL run): per evaluation its
    timesteps, mean return and success rate; empty for an imitation run (its curve has them)."""
    path = run_dir / "evaluations.npz"
    if not path.is_file():
        return {}
    with np.load(path) as saved:
        evaluations = {
            "timesteps": saved["timesteps"].tolist(),
            "mean_return": saved["results"].mean(axis=1).tolist(),
        }
        if "successes" in saved:
            evaluations["success_rate"] = saved["successes"].mean(axis=1).tolist()
    return evaluations


def _evaluate(spec: RunSpec, policy: str, evaluation: Evaluation, env_kwargs: dict[str, Any]) -> dict[str, Any]:
    from rn_gym.agents.scoring.side_by_side import evaluate_side_by_side
    from rn_gym.evaluation.trajectory import episode_metrics, metrics_with_intervals

    results = evaluate_side_by_side(
        spec.env_id,
        [policy],
        evaluation.episodes,
        evaluation.seed,
        evaluation.scenario,
        env_kwargs,
        policy_seed=spec.seed,
    )
    trajectories = next(iter(results.values()))
    per_episode = [episode_metrics(trajectory) for trajectory in trajectories]
    return {
        "metrics": metrics_with_intervals(trajectories),
        "episodes": {
            "seed": [trajectory.seed for trajectory in trajectories],
            **{key: [episode[key] for episode in per_episode] for key in per_episode[0]},
        },
    }


@contextlib.contextmanager
def _datasets_in(folder: Path) -> Iterator[None]:
    """Minari datasets read and written in ``folder`` (beside the run folders), for the block."""
    before = os.environ.get("MINARI_DATASETS_PATH")
    os.environ["MINARI_DATASETS_PATH"] = str(folder)
    try:
        yield
    finally:
        if before is None:
            del os.environ["MINARI_DATASETS_PATH"]
        else:
            os.environ["MINARI_DATASETS_PATH"] = before


def _cpu_spent(spec: RunSpec, runs: Path, seconds: float) -> float:
    """The CPU seconds the run has cost: ``seconds`` (this invocation's), recorded in its folder
    (:data:`CPU_SPENT`), with those of the invocations before it that left the folder to go on
    from (a run that starts again starts a new folder, and a new record)."""
    run_dir = runs / spec.run_id
    if spec.kind == "policy" or not run_dir.is_dir():
        return seconds
    record = run_dir / CPU_SPENT
    with record.open("a") as file:
        file.write(f"{seconds!r}\n")
    return sum(float(line) for line in record.read_text().split())


def execute_run(spec: RunSpec, evaluation: Evaluation, env_kwargs: dict[str, Any], runs: str) -> dict[str, Any]:
    """Train and evaluate the run ``spec`` (its folder under ``runs``); its summary: what it is,
    its metrics over the test episodes (each a mean with its 95% bootstrap interval) and every
    episode's, its learning curve, env steps, wall seconds (this invocation's), CPU seconds (those
    of every invocation that worked on its folder), machine and versions."""
    from rn_gym.agents.algos import use_policy_threads

    root = Path(runs)
    use_policy_threads()
    wall, cpu = time.perf_counter(), time.process_time()
    root.mkdir(parents=True, exist_ok=True)
    # Ray cancels a run by SIGINT, which a driver started in the background ignores, and its
    # workers with it: Python's own handler for the run
    try:
        with (
            handled(signal.SIGINT, signal.default_int_handler),
            _datasets_in(root / DATASETS),
            (root / f"{spec.run_id}.{LOG}").open("a") as log,
            contextlib.redirect_stdout(log),
            contextlib.redirect_stderr(log),
        ):
            if spec.kind == "policy":
                assert spec.policy is not None
                policy, trained = spec.policy, {}
            else:
                run_dir = _train(spec, root)
                policy = str(run_dir)
                trained = {
                    "env_steps": _env_steps(run_dir),
                    "curve": _curve(run_dir),
                    "evaluations": _evaluations(run_dir),
                    "versions": read_record(run_dir).get("versions"),
                }
            scores = _evaluate(spec, policy, evaluation, env_kwargs)
    finally:  # also when interrupted or failed: the invocation that goes on counts it
        cpu_s = _cpu_spent(spec, root, time.process_time() - cpu)
    return {
        "run_id": spec.run_id,
        "env_id": spec.env_id,
        "method": spec.method,
        "seed": spec.seed,
        "kind": spec.kind,
        **spec.describe(),
        "evaluation": dataclasses.asdict(evaluation),
        "env_kwargs": env_kwargs,
        **scores,
        "env_steps": 0,
        **trained,
        "wall_s": time.perf_counter() - wall,
        "cpu_s": cpu_s,  # every invocation's that worked on the run's folder
        "machine": {
            "node": platform.node(),
            "processor": platform.processor() or platform.machine(),
            "cpus": os.cpu_count(),
        },
        "finished_at": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
    }
