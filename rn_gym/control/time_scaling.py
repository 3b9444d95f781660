"""Quintic time scaling: rest-to-rest motion with zero velocity and acceleration at both ends."""

from __future__ import annotations


def quintic(t: float, duration: float) -> tuple[float, float]:
    """Progress ``s`` in [0, 1] and its rate ``ds/dt`` (1/s) at time ``t`` of a quintic
    ``s = 10 u^3 - 15 u^4 + 6 u^5`` with ``u = t / duration``, clamped outside [0, duration]."""
    if duration <= 0:
        raise ValueError(f"duration must be positive, got {duration}")
    u = min(max(t / duration, 0.0), 1.0)
    s = u**3 * (10.0 - 15.0 * u + 6.0 * u**2)
    s_rate = 30.0 * u**2 * (1.0 - u) ** 2 / duration
    return s, s_rate
