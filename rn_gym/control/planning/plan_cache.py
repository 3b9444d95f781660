"""Plans kept on disk, so that scoring the same episodes again plans nothing.

A plan is stored under a key made of everything it depends on: the start and goal (exactly: the
optimiser's path is sensitive to its inputs' last bits, so two starts a rounding apart get plans
of their own, and a result never depends on which of them was planned first), the duration, the
robot's parameters, the planner's version and its options. The cache is a plain folder of ``.npz``
files, ``$RN_GYM_PLAN_CACHE`` or else ``~/.cache/rn-gym/plans``: deleting it loses nothing but
planning time. Each file is written whole or not at all.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import os
import tempfile
import zipfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from rn_gym.control.planning.ptp_planner import PLANNER_VERSION, PlannedPath

CACHE_ENV = "RN_GYM_PLAN_CACHE"
"""The environment variable naming the plan cache's folder."""


def cache_folder() -> Path:
    """The plan cache's folder: ``$RN_GYM_PLAN_CACHE``, else ``~/.cache/rn-gym/plans``."""
    named = os.environ.get(CACHE_ENV)
    return Path(named) if named else Path.home() / ".cache" / "rn-gym" / "plans"


def plan_key(
    q_start: np.ndarray, q_goal: np.ndarray, duration: float, robot: dict[str, Any], options: dict[str, Any]
) -> str:
    """The cache key of one plan: a digest of everything the plan depends on."""
    content = {
        "version": PLANNER_VERSION,
        "q_start": np.asarray(q_start, dtype=float).tolist(),
        "q_goal": np.asarray(q_goal, dtype=float).tolist(),
        "duration": round(float(duration), 9),
        "robot": robot,
        "options": options,
    }
    return hashlib.sha256(json.dumps(content, sort_keys=True).encode()).hexdigest()[:24]


def cached_plan(key: str, make: Callable[[], PlannedPath], folder: Path | None = None) -> tuple[PlannedPath, bool]:
    """The plan stored under ``key``, or ``make()``'s, stored; and whether it came from the cache.
    A file that does not read as a plan (cut short, or not one) is planned again and replaced."""
    path = (folder or cache_folder()) / f"{key}.npz"
    if path.exists():
        try:
            with np.load(path) as stored:
                scalars = {name: float(stored[name]) for name in ("peak_deg", "clearance_m", "cpu_s")}
                return PlannedPath(stored["times"], stored["knots"], **scalars), True
        except (OSError, ValueError, KeyError, zipfile.BadZipFile, EOFError):
            pass
    plan = make()
    path.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.NamedTemporaryFile(dir=path.parent, prefix=f".{key}.", suffix=".npz", delete=False) as tmp:
        np.savez(tmp, **dataclasses.asdict(plan))
    Path(tmp.name).replace(path)
    return plan, False
