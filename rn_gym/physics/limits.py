"""Limits enforced by scaling a whole vector, so its direction (and reactionlessness) is kept."""

from __future__ import annotations

from operator import truediv

import numpy as np


def scale_to_limit(x: np.ndarray, limit: np.ndarray) -> tuple[np.ndarray, float]:
    """``x`` scaled as a whole so that |x_i| <= limit_i; returns (scaled x, scale <= 1). Within
    the limit ``x`` itself is returned, not a copy (at every physics substep of the held mode)."""
    ratio = max(map(abs, map(truediv, x.tolist(), limit.tolist())))  # Python floats: a third of NumPy's cost at 7
    if ratio <= 1.0:
        return x, 1.0
    scale = 1.0 / ratio
    return x * scale, scale
