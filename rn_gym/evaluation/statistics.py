"""Bootstrap confidence intervals over episodes: of a mean, and of a paired difference of means
(two policies on the same episodes)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

BOOTSTRAP_RESAMPLES = 10_000
"""Resamples of every bootstrap interval."""

BOOTSTRAP_SEED = 0
"""Seed of the resampling: an interval is the same at every rerun."""


def bootstrap_ci(
    values: Sequence[float] | np.ndarray,
    level: float = 0.95,
    resamples: int = BOOTSTRAP_RESAMPLES,
    seed: int = BOOTSTRAP_SEED,
) -> tuple[float, float]:
    """The percentile bootstrap interval of the mean of ``values`` at ``level``."""
    data = np.asarray(values, dtype=float)
    if data.ndim != 1 or len(data) == 0 or not np.all(np.isfinite(data)):
        raise ValueError(f"values must be a non-empty 1-D sequence of finite numbers, got shape {data.shape}")
    if not 0.0 < level < 1.0:
        raise ValueError(f"level must be in (0, 1), got {level}")
    rng = np.random.default_rng(seed)
    means = data[rng.integers(0, len(data), (resamples, len(data)))].mean(axis=1)
    tail = 100.0 * (1.0 - level) / 2.0
    low, high = np.percentile(means, [tail, 100.0 - tail])
    return float(low), float(high)


def paired_difference(
    values_a: Sequence[float] | np.ndarray, values_b: Sequence[float] | np.ndarray
) -> dict[str, float | list[float]]:
    """Mean of ``a - b`` episode by episode, with its 95% bootstrap interval (episodes resampled
    as pairs, so what the episodes share cancels)."""
    a, b = np.asarray(values_a, dtype=float), np.asarray(values_b, dtype=float)
    if a.shape != b.shape:
        raise ValueError(f"paired values need the same episodes, got {a.shape} and {b.shape}")
    difference = a - b
    return {"mean": float(difference.mean()), "ci95": list(bootstrap_ci(difference))}
