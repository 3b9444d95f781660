"""Limits enforced by scaling a whole vector, so its direction (and reactionlessness) is kept."""

from __future__ import annotations

import numpy as np


def scale_to_limit(x: np.ndarray, limit: np.ndarray) -> tuple[np.ndarray, float]:
    """``x`` scaled as a whole so that |x_i| <= limit_i; returns (scaled x, scale <= 1)."""
    ratio = float(np.max(np.abs(x) / limit))
    scale = 1.0 if ratio <= 1.0 else 1.0 / ratio
    return x * scale, scale
