"""``rn-gym benchmark``: a grid of envs x methods x seeds on Ray, trained, evaluated and aggregated."""

from __future__ import annotations

import argparse

from rn_gym.cli.options import Subparsers, add_out, command
from rn_gym.util import flags
from rn_gym.validation import refusing


def _benchmark(args: argparse.Namespace) -> int:
    """Run a grid (unless ``--aggregate-only``), then write its aggregates; exit 1 when a run failed."""
    with refusing():
        if args.address is not None and not (args.list or args.aggregate_only):
            from rn_gym.agents.benchmark.ray_cluster import check_address, connect

            check_address(args.address)  # in seconds, before the grid's imports (torch) take theirs
            connect(args.address, 1)
        from rn_gym.agents.benchmark.driver import benchmark, list_runs

        if args.list:
            print(list_runs(args.config, args.out, args.runs))
            return 0
    outcome, paths = benchmark(args.config, args.out, args.runs, args.address, args.max_concurrent, args.aggregate_only)
    print(
        f"{len(outcome.finished)} runs finished, {outcome.skipped} already done, {len(outcome.failed)} failed, "
        f"{len(outcome.blocked)} not run"
    )
    for run_id, error in {**outcome.failed, **outcome.blocked}.items():
        print(f"  {run_id}: {error}")
    print(f"wrote {', '.join(str(path) for path in paths)}")
    return 1 if outcome.failed or outcome.blocked else 0


_OPTIONAL = (
    ("--runs", flags.FOLDER, "run folders; None: <out>/runs"),
    ("--address", flags.NAME, "a Ray cluster (auto, host:6379 or ray://host:10001); None: a local Ray"),
    ("--max-concurrent", flags.PROCESSES, "runs at a time, one CPU each; None: this machine's CPUs"),
)
"""The flags of a grid's places and resources whose default is None, each with its kind and help."""


def add_benchmark(sub: Subparsers) -> None:
    benchmark = command(
        sub, "benchmark", "a grid of envs x methods x seeds on Ray, trained, evaluated and aggregated", _benchmark
    )
    benchmark.add_argument(
        "config", type=flags.NAME, help="the grid: a YAML file, or benchmark / benchmark-quick of configs/"
    )
    add_out(benchmark, None, "summaries and results; None: runs/benchmark/<grid name>")
    for flag, kind, help in _OPTIONAL:
        benchmark.add_argument(flag, type=kind, default=None, help=help)
    benchmark.add_argument(
        "--aggregate-only", action="store_true", help="run nothing: aggregate the summaries already in --out"
    )
    benchmark.add_argument("--list", action="store_true", help="run nothing: list each run of the grid, done or to do")
