"""Input checks shared by the model, the simulator, the controllers and the envs: each returns the
checked value or raises ``ValueError`` saying what was wrong."""

from __future__ import annotations

import contextlib
import difflib
from collections.abc import Iterable, Iterator, Sequence

import numpy as np


class UsageError(ValueError):
    """A user's mistake (a bad value, a misspelt name), refused before any work: the command line
    reports it in one line, where a ``ValueError`` of a bug keeps its traceback."""


@contextlib.contextmanager
def refusing() -> Iterator[None]:
    """Around the checks of what a user gave, and only them: their ``ValueError`` is the user's
    mistake, a :class:`UsageError` (one line, exit status 2); the work after them stays outside,
    so that a ``ValueError`` of a bug there keeps its traceback."""
    try:
        yield
    except UsageError:
        raise
    except ValueError as exc:
        raise UsageError(str(exc)) from exc


def unknown_name(what: str, name: str, known: Sequence[str], owner: str) -> UsageError:
    """The refusal of ``name``, not one of ``known``: the closest names suggested, else the list."""
    close = difflib.get_close_matches(name, known, n=3)
    hint = f"did you mean {' or '.join(close)}?" if close else f"{owner} takes {list(known)}"
    return UsageError(f"unknown {what} {name!r} for {owner}; {hint}")


def check_keys(keys: Iterable[str], known: Sequence[str], what: str, owner: str, hints: Sequence[str] = ()) -> None:
    """Every one of ``keys`` one of ``known``; the first other refused by :func:`unknown_name`,
    which suggests among ``known`` and ``hints`` (names that belong elsewhere, as a misspelt
    trainer key among an algorithm's arguments)."""
    for key in keys:
        if key not in known:
            raise unknown_name(what, key, [*known, *hints], owner)


def check_vector(x: object, n: int, name: str) -> np.ndarray:
    """``x`` as a float array of shape (n,); ``ValueError`` naming what was wrong otherwise."""
    try:
        arr = np.asarray(x, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be {n} numbers, got {type(x).__name__}: {exc}") from None
    if arr.shape != (n,):
        raise ValueError(f"{name} must have shape ({n},), got {arr.shape}")
    if not np.isfinite(arr).all():  # the method: np.all's dispatch costs more than the test at this size
        raise ValueError(f"{name} must be finite, got {arr}")
    return arr


def _finite_number(value: object, name: str) -> float:
    if (
        isinstance(value, bool)
        or not isinstance(value, int | float | np.integer | np.floating)
        or not np.isfinite(value)
    ):
        raise ValueError(f"{name} must be a finite number, got {value!r}")
    return float(value)


def check_positive(value: object, name: str) -> float:
    """``value`` as a float when it is a finite number > 0 (a rate, a duration, a speed)."""
    number = _finite_number(value, name)
    if number <= 0.0:
        raise ValueError(f"{name} must be a finite number > 0, got {value!r}")
    return number


def check_integer(value: object, name: str, low: int = 1) -> int:
    """``value`` when it is an integer >= ``low`` (a count, a seed; ``True`` is not one)."""
    if isinstance(value, bool) or not isinstance(value, int) or value < low:
        bound = "a positive integer" if low == 1 else f"an integer >= {low}"
        raise ValueError(f"{name} must be {bound}, got {value!r}")
    return value


def check_nonnegative(value: object, name: str) -> float:
    """``value`` as a float when it is a finite number >= 0 (a weight, a relative error)."""
    number = _finite_number(value, name)
    if number < 0.0:
        raise ValueError(f"{name} must be a finite number >= 0, got {value!r}")
    return number


def check_rotation(rotation: object, name: str = "base_rotation") -> np.ndarray:
    """``rotation`` as a 3x3 rotation matrix; ``ValueError`` unless orthonormal with det +1."""
    try:
        matrix = np.asarray(rotation, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a 3x3 rotation matrix, got {type(rotation).__name__}") from None
    if matrix.shape != (3, 3) or not np.all(np.isfinite(matrix)):
        raise ValueError(f"{name} must be a finite 3x3 matrix, got shape {matrix.shape}")
    if not np.allclose(matrix @ matrix.T, np.eye(3), atol=1e-9) or np.linalg.det(matrix) < 0:
        raise ValueError(f"{name} must be a rotation matrix (orthonormal, det +1), got {matrix.tolist()}")
    return matrix
