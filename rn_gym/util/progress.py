"""Progress bars for long work: redrawn in place on a terminal; elsewhere (a log file, a job of a
scheduler, a pipe) a plain line every 30 s once the work has run that long."""

from __future__ import annotations

import sys
from collections.abc import Iterable
from typing import Any, TextIO, TypeVar

from tqdm import tqdm

_T = TypeVar("_T")
LOG_INTERVAL_S = 30.0
"""Off a terminal: the seconds before the first line and between lines."""


class _Lines:
    """A stream that receives tqdm's redraws and writes each as a line of its own: tqdm redraws
    in place with carriage returns, which a log keeps as one line growing until the work ends."""

    def __init__(self, stream: TextIO) -> None:
        self.stream = stream

    def write(self, text: str) -> None:
        line = text.replace("\r", "").strip()
        if line:
            self.stream.write(line + "\n")

    def flush(self) -> None:
        self.stream.flush()


def progress_bar(iterable: Iterable[_T] | None = None, **kwargs: Any) -> tqdm:
    """A tqdm bar on stderr: on a terminal, redrawn in place; off one, a line every
    :data:`LOG_INTERVAL_S` after the first :data:`LOG_INTERVAL_S` (short work prints nothing).
    ``disable=True`` switches it off always."""
    if sys.stderr.isatty():
        return tqdm(iterable, **{"dynamic_ncols": True, **kwargs})
    lines = {"file": _Lines(sys.stderr), "ncols": 100, "delay": LOG_INTERVAL_S, "mininterval": LOG_INTERVAL_S}
    return tqdm(iterable, **{**lines, **kwargs})
