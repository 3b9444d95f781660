"""The benchmark's store: a summary per run (``<out>/<run id>.json``, written whole) and a record
per invocation (``<out>/invocations/``), written by the driver and read by the aggregates."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from rn_gym.agents.benchmark.grid import Grid
from rn_gym.agents.training.run_folder import write_whole

INVOCATIONS = "invocations"
"""``<out>/invocations/<start>.json``: per invocation that ran something, its start, wall and runs,
rewritten as each run returns (an invocation cut short keeps what it did)."""


def summary_path(out: Path, run_id: str) -> Path:
    """Where the summary of run ``run_id`` is kept."""
    return out / f"{run_id}.json"


def _summary(path: Path) -> dict[str, Any] | None:
    """The summary at ``path``; ``None`` when there is none or it does not parse as one (a file
    damaged after it was written whole: its run is run again)."""
    try:
        summary = json.loads(path.read_bytes())
    except (OSError, ValueError):
        return None
    return summary if isinstance(summary, dict) else None


def read_summaries(grid: Grid, out: Path) -> dict[str, dict[str, Any]]:
    """The summaries in ``out`` of the grid's runs that parse (summaries of other grids or of
    edited methods are left out)."""
    summaries = {run.run_id: _summary(summary_path(out, run.run_id)) for run in grid.runs}
    return {run_id: summary for run_id, summary in summaries.items() if summary is not None}


def damaged_summaries(grid: Grid, out: Path) -> list[Path]:
    """The summaries in ``out`` of the grid's runs that exist but do not parse."""
    paths = [summary_path(out, run.run_id) for run in grid.runs]
    return [path for path in paths if path.is_file() and _summary(path) is None]


def write_summary(out: Path, run_id: str, summary: dict[str, Any]) -> None:
    """Keep the summary of run ``run_id``, written whole."""
    write_whole(summary_path(out, run_id), lambda buffer: buffer.write(json.dumps(summary, indent=1).encode()))


def write_invocation(out: Path, started: str, record: dict[str, Any]) -> None:
    """Keep the record of the invocation that started at ``started``."""
    (out / INVOCATIONS).mkdir(exist_ok=True)
    (out / INVOCATIONS / f"{started}.json").write_text(json.dumps(record) + "\n")


def wall_s(out: Path) -> float:
    """The wall time of every invocation recorded in ``out``, summed."""
    return float(sum(json.loads(path.read_text())["wall_s"] for path in (out / INVOCATIONS).glob("*.json")))
