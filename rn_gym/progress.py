"""Progress bars for long work: shown on a terminal, silent in logs and pipes."""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any, TypeVar

from tqdm import tqdm

_T = TypeVar("_T")


def progress_bar(iterable: Iterable[_T] | None = None, **kwargs: Any) -> tqdm:
    """A tqdm bar on stderr, switched off when stderr is not a terminal (``disable=None``, the
    default; ``disable=True`` switches it off always), so redirected output is not flooded with
    carriage-return updates."""
    return tqdm(iterable, **{"disable": None, "dynamic_ncols": True, **kwargs})
