"""The held (``null_space``) mode's arithmetic at one physics substep, compiled (numba).

:func:`~rn_gym.control.reaction_null_space.null_space_joint_rates` evaluates eq. (4) with the
measured momentum handed to the arm at every physics substep of every held step, twelve times a
control step: ``qdot_A = rates + M~wmA^T (M~wmA M~wmA^T + d^2 E)^-1 (h - M~wmA rates)``, a 3x10
product, a 3x3 Gram matrix and its guarded solve. Written with NumPy, each of those small
operations costs more in its call than in its arithmetic (about 10 us a substep, most of the
mode's cost over the plain one); compiled, the whole of it is one call of about 2 us. numba
compiles it at the first held step of a process (about 0.5 s) and keeps the machine code in
``__pycache__`` beside this file (or numba's cache folder where that is read-only), so later
processes load it.
"""

from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True)
def held_joint_rates(
    angular: np.ndarray,
    measured: tuple[float, ...],
    laid: np.ndarray,
    columns: np.ndarray,
    rates: np.ndarray,
    guard_squared: float,
    out: np.ndarray,
) -> None:
    """Write the held command's joint rates into ``out`` (all joints; the entries of joints not
    actuated are left as they are, zero).

    ``angular`` is ``[M~w M~wm]`` (3 x (3 + dof), base frame) at the measured ``q``; ``measured``
    is ``[w_base; qdot]`` (zeros: no momentum handed over); ``laid`` is ``rates`` laid over
    ``[w_base; qdot]`` at the actuated ``columns`` of ``angular`` (``3 + joint``), so that
    ``h - M~wmA rates = angular (measured - laid)``. The 3x3 solve is eq. (4)'s guarded
    pseudo-inverse: ``d = 0`` when ``M~wmA M~wmA^T - guard_squared E`` is positive definite (its
    leading minors, Sylvester), else ``d^2 = guard_squared``, the square of the threshold of
    :data:`~rn_gym.control.reaction_null_space.INERTIA_GUARD`; by the cofactors."""
    left0 = left1 = left2 = 0.0
    for k in range(angular.shape[1]):
        offset = measured[k] - laid[k]
        left0 += angular[0, k] * offset
        left1 += angular[1, k] * offset
        left2 += angular[2, k] * offset
    a = b = c = d = e = f = 0.0
    for col in columns:
        m0, m1, m2 = angular[0, col], angular[1, col], angular[2, col]
        a += m0 * m0
        b += m0 * m1
        c += m0 * m2
        d += m1 * m1
        e += m1 * m2
        f += m2 * m2
    a_low, d_low, f_low = a - guard_squared, d - guard_squared, f - guard_squared
    c00, c01, c02 = d_low * f_low - e * e, c * e - b * f_low, b * e - c * d_low
    exact = a_low > 0 and a_low * d_low - b * b > 0 and a_low * c00 + b * c01 + c * c02 > 0
    if not exact:
        a, d, f = a + guard_squared, d + guard_squared, f + guard_squared
    c00, c01, c02 = d * f - e * e, c * e - b * f, b * e - c * d
    c11, c12, c22 = a * f - c * c, b * c - a * e, a * d - b * b
    det = a * c00 + b * c01 + c * c02
    x = (c00 * left0 + c01 * left1 + c02 * left2) / det
    y = (c01 * left0 + c11 * left1 + c12 * left2) / det
    z = (c02 * left0 + c12 * left1 + c22 * left2) / det
    for i in range(columns.size):
        col = columns[i]
        out[col - 3] = rates[i] + (x * angular[0, col] + y * angular[1, col] + z * angular[2, col])
