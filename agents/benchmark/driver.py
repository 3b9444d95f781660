"""``rn-gym benchmark CONFIG.yaml``: every run of a grid (:mod:`rn_gym.agents.benchmark.grid`) on
Ray, each trained and evaluated by :func:`~rn_gym.agents.benchmark.run.execute_run` with one CPU,
then the aggregates (:mod:`rn_gym.agents.benchmark.results`).

Ray is a local one by default (started and stopped by the command, nothing to set up);
``address`` ``auto`` or ``ray://host:10001`` runs the same grid on a cluster. A run's summary
``<out>/<run id>.json`` is written by the driver when the run returns, so summaries and results
are on the driver's disk wherever the runs executed; run folders (``<runs>/<run id>/``) and the
datasets imitation runs write are on the workers' disk, which must be storage they all share
when runs start from others.

What is finished is kept: a run with a summary is skipped (run again when its summary does not
parse, or when a run still to do starts from it and its run folder is gone), an interrupted one goes on (see
:mod:`~rn_gym.agents.benchmark.run`). Runs start after the runs they start from; a run that
fails is reported with its error (its traceback in ``<runs>/<run id>.error.txt``), those that
start from it are not run, and the others go on.
"""

from __future__ import annotations

import os
import shlex
import signal
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from rn_gym.agents.benchmark import ray_cluster
from rn_gym.agents.benchmark.grid import Grid, RunSpec
from rn_gym.agents.benchmark.run import execute_run, finished_training
from rn_gym.agents.benchmark.store import damaged_summaries, read_summaries, write_invocation, write_summary
from rn_gym.agents.signals import handled, stopped
from rn_gym.util.progress import progress_bar
from rn_gym.validation import check_integer, refusing

CANCEL_WAIT_S = 30.0
"""How long a Ctrl-C waits for the runs in flight to save their models."""


@dataclass
class Outcome:
    """What an invocation did: the runs it finished, those that failed (with their error) and
    those not run because a run they start from failed; ``skipped`` had summaries already."""

    skipped: int = 0
    finished: list[str] = field(default_factory=list)
    failed: dict[str, str] = field(default_factory=dict)
    blocked: dict[str, str] = field(default_factory=dict)


def runs_to_do(grid: Grid, out: Path, runs: Path) -> list[RunSpec]:
    """The grid's runs without a summary that parses, and the finished ones that a run to do
    starts from but whose run folder is gone; seed by seed (every method's first seed first), in
    grid order."""
    done = set(read_summaries(grid, out))
    todo = {run.run_id for run in grid.runs if run.run_id not in done}
    while True:
        again = {
            need
            for run_id in todo
            for need in grid.run(run_id).needs
            if need in done and not finished_training(runs / need)
        }
        if again <= todo:
            break
        todo |= again
    order = {run.run_id: index for index, run in enumerate(grid.runs)}
    return sorted((grid.run(run_id) for run_id in todo), key=lambda run: (run.seed, order[run.run_id]))


def _error(exc: BaseException) -> str:
    """The one-line error of a failed run (the cause of Ray's wrapper)."""
    cause = getattr(exc, "cause", None) or exc
    lines = str(cause).strip().splitlines() or [""]
    return f"{type(cause).__name__}: {lines[-1] if len(lines) > 3 else ' '.join(lines)}"


class _Scheduler:
    """Submits each run once the runs it starts from are done, at most ``limit`` at a time."""

    def __init__(self, grid: Grid, todo: Sequence[RunSpec], out: Path, runs: Path, limit: int) -> None:
        import ray

        self.grid, self.out, self.runs, self.limit = grid, out, runs, limit
        self.waiting = list(todo)
        pending = {run.run_id for run in todo}
        self.done = {run.run_id for run in grid.runs if run.run_id not in pending}
        self.remote = ray.remote(num_cpus=1, max_retries=0)(execute_run)
        self.in_flight: dict[Any, RunSpec] = {}
        self.outcome = Outcome(skipped=len(grid.runs) - len(pending))

    def block(self) -> None:
        """Runs that start from a failed or blocked run are not run (through chains of any length)."""
        blocked = True
        while blocked:
            blocked = False
            for run in list(self.waiting):
                bad = [need for need in run.needs if need in self.outcome.failed or need in self.outcome.blocked]
                if bad:
                    self.outcome.blocked[run.run_id] = f"not run: it starts from {bad[0]}, which did not finish"
                    self.waiting.remove(run)
                    blocked = True

    def submit(self) -> None:
        self.block()
        for run in list(self.waiting):
            if len(self.in_flight) >= self.limit:
                return
            if all(need in self.done for need in run.needs):
                self.waiting.remove(run)
                ref = self.remote.remote(run, self.grid.evaluation, self.grid.env_kwargs, str(self.runs))
                self.in_flight[ref] = run

    def cancel(self) -> None:
        """Stop the runs in flight as a Ctrl-C would (their training saves its model), waiting a
        little for them to do so."""
        import ray

        for ref in self.in_flight:
            ray.cancel(ref)
        ray.wait(list(self.in_flight), num_returns=len(self.in_flight), timeout=CANCEL_WAIT_S)

    def collect(self) -> RunSpec:
        """Wait for a run to return; write its summary or record its failure."""
        import ray

        (ref,), _ = ray.wait(list(self.in_flight), num_returns=1)
        run = self.in_flight.pop(ref)
        try:
            summary = ray.get(ref)
        except Exception as exc:  # the run's own error, wrapped by Ray: reported, the grid goes on
            self.outcome.failed[run.run_id] = _error(exc)
            (self.runs / f"{run.run_id}.error.txt").write_text(str(exc))
            return run
        write_summary(self.out, run.run_id, summary)
        (self.runs / f"{run.run_id}.error.txt").unlink(missing_ok=True)  # a failure before, since fixed
        self.done.add(run.run_id)
        self.outcome.finished.append(run.run_id)
        return run


def _log_invocation(out: Path, start: float, outcome: Outcome, address: str | None, limit: int) -> None:
    started = time.strftime("%Y%m%dT%H%M%S", time.gmtime(start))
    record = {
        "started": started,
        "wall_s": time.time() - start,
        "finished": len(outcome.finished),
        "failed": len(outcome.failed),
        "address": address or "local",
        "max_concurrent": limit,
    }
    write_invocation(out, started, record)


def _interrupt(signum: int, frame: object) -> None:
    """A SIGTERM (a job scheduler's stop, ``kill``) stops the grid as a Ctrl-C does: the runs in
    flight are cancelled and save their models first."""
    raise KeyboardInterrupt(f"signal {signum}")


def _drive(scheduler: _Scheduler, log: Callable[[], None]) -> None:
    """Run the scheduler's runs to the end (``log`` after each returns, and a line on stderr, kept
    in a log where the bar is off); on a Ctrl-C, stop those in flight so that they save their
    models, and say how to go on."""
    total, outcome = len(scheduler.waiting), scheduler.outcome
    bar = progress_bar(total=total, desc="benchmark", unit="run")
    bar.write(
        f"{total} runs to run, {outcome.skipped} done already, at most {scheduler.limit} at a time", file=sys.stderr
    )
    try:
        scheduler.submit()
        while scheduler.in_flight:
            run = scheduler.collect()
            log()
            returned = len(outcome.finished) + len(outcome.failed)
            status = f"failed: {outcome.failed[run.run_id]}" if run.run_id in outcome.failed else "finished"
            bar.write(f"{time.strftime('%H:%M:%S')} {returned}/{total} {run.run_id} {status}", file=sys.stderr)
            bar.set_postfix_str(run.run_id)
            bar.update()
            scheduler.submit()
        scheduler.block()
    except KeyboardInterrupt as exc:
        scheduler.cancel()
        stopped(
            exc,
            f"{len(scheduler.outcome.finished)} runs finished this time, their summaries in {scheduler.out}; "
            f"run the same command to go on",
        )
    finally:
        bar.close()


def run_grid(
    grid: Grid, out: Path, runs: Path, address: str | None = None, max_concurrent: int | None = None
) -> Outcome:
    """Every run of ``grid`` not finished in ``out`` (summaries) and ``runs`` (run folders)."""
    if max_concurrent is not None:
        check_integer(max_concurrent, "--max-concurrent")
    runs = runs.resolve()
    todo = runs_to_do(grid, out, runs)
    if not todo:
        return Outcome(skipped=len(grid.runs))
    for path in damaged_summaries(grid, out):
        print(f"{path} does not parse as a run summary: its run runs again", file=sys.stderr)
    ray_cluster.check_address(address)  # before any folder is made
    start = time.time()
    started = ray_cluster.connect(address, max_concurrent or os.cpu_count() or 1)
    limit = max_concurrent or ray_cluster.cluster_cpus()
    out.mkdir(parents=True, exist_ok=True)
    runs.mkdir(parents=True, exist_ok=True)
    scheduler = _Scheduler(grid, todo, out, runs, limit)
    try:
        with handled(signal.SIGTERM, _interrupt):  # a job scheduler's stop, `kill`: as a Ctrl-C
            _drive(scheduler, lambda: _log_invocation(out, start, scheduler.outcome, address, limit))
    finally:
        _log_invocation(out, start, scheduler.outcome, address, limit)
        if started:
            import ray

            ray.shutdown()
    return scheduler.outcome


def _require_extra(*modules: str) -> None:
    """``ValueError`` naming the extra to install when one of ``modules`` is missing."""
    import importlib.util

    missing = [module for module in modules if importlib.util.find_spec(module) is None]
    if missing:
        raise ValueError(f"rn-gym benchmark needs {' and '.join(missing)}: pip install 'rn-gym[benchmark]'")


def _folders(grid: Grid, out: Path | None, runs: Path | None) -> tuple[Path, Path]:
    """The summaries' folder (default ``runs/benchmark/<grid name>``) and the run folders' (default ``<out>/runs``)."""
    out = out or Path("runs/benchmark") / Path(grid.source).stem
    return out, runs or out / "runs"


def list_runs(config: str, out: Path | None = None, runs: Path | None = None) -> str:
    """Each run of the grid ``config``, one a line: ``done`` (its summary in ``out``), ``to do``,
    or ``again`` (done, but a run to do starts from it and its folder is gone), with the runs it
    starts from; then the counts."""
    from rn_gym.agents.benchmark.grid import load_grid

    grid = load_grid(config)
    out, runs = _folders(grid, out, runs)
    todo = {run.run_id for run in runs_to_do(grid, out, runs.resolve())}
    done = set(read_summaries(grid, out))

    def status(run_id: str) -> str:
        return ("again" if run_id in done else "to do") if run_id in todo else "done"

    lines = [
        f"{status(run.run_id):5}  {run.run_id}" + (f"  (from {', '.join(run.needs)})" if run.needs else "")
        for run in grid.runs
    ]
    return "\n".join([*lines, f"{len(done)} of {len(grid.runs)} runs done, {len(todo)} to run"])


def benchmark(
    config: str,
    out: Path | None = None,
    runs: Path | None = None,
    address: str | None = None,
    max_concurrent: int | None = None,
    aggregate_only: bool = False,
) -> tuple[Outcome, list[Path]]:
    """``rn-gym benchmark``: the grid ``config`` checked whole, its runs not yet finished run
    (unless ``aggregate_only``), then its results written in ``out``; the outcome and the paths."""
    from rn_gym.agents.benchmark.grid import load_grid
    from rn_gym.agents.benchmark.results import aggregate, write_results

    with refusing():  # the checks; a ValueError of the runs or the aggregates after them is a bug
        _require_extra("rliable", *(() if aggregate_only else ("ray",)))
        grid = load_grid(config)
        out, runs = _folders(grid, out, runs)
        damaged = damaged_summaries(grid, out) if aggregate_only else []
        if damaged:
            raise ValueError(f"{damaged[0]} does not parse as a run summary: run the grid without --aggregate-only")
    if aggregate_only:
        outcome = Outcome(skipped=len(read_summaries(grid, out)))
    else:
        outcome = run_grid(grid, out, runs, address, max_concurrent)
    results = aggregate(grid, read_summaries(grid, out), out, _reproducing_command(config, out, runs))
    return outcome, write_results(results, out)


def _shown(path: Path) -> str:
    """``path`` relative to the working folder when it lies inside it."""
    try:
        return str(path.resolve().relative_to(Path.cwd()))
    except ValueError:
        return str(path)


def _reproducing_command(config: str, out: Path, runs: Path) -> str:
    """The command that runs the grid into ``out`` again (and skips what it holds)."""
    return shlex.join(["rn-gym", "benchmark", config, "--out", _shown(out), "--runs", _shown(runs)])
