"""The kinds of value a flag of `rn-gym` takes, each checked where argparse reads it, before any
work: every flag of the command line declares one of these as its ``type``, and
``tests/cli/test_flags.py`` derives the bad values of each flag from its kind.

A refusal is an ``argparse.ArgumentTypeError`` saying what the value must be; argparse names the
flag, and the command prints it as one line. Output paths are checked, not created: a missing
folder is made only when the command writes.
"""

from __future__ import annotations

import argparse
import math
import tempfile
from dataclasses import dataclass
from pathlib import Path

SEED_HIGH = 2**32 - 1
"""The largest seed: NumPy's legacy seeding (SB3's ``set_random_seed``) takes 32 bits."""


def _refuse(message: str) -> argparse.ArgumentTypeError:
    return argparse.ArgumentTypeError(message)


@dataclass(frozen=True)
class Integer:
    """An integer from ``low`` to ``high`` (a seed, a count, a size in pixels)."""

    low: int
    high: int

    def __call__(self, text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise _refuse(f"must be an integer, got {text!r}") from None
        if not self.low <= value <= self.high:
            raise _refuse(f"must be an integer from {self.low} to {self.high:,}, got {text}")
        return value


@dataclass(frozen=True)
class Number:
    """A finite number from ``low`` to ``high``; above ``low`` only when ``open_low``."""

    low: float
    high: float
    open_low: bool = False

    def __call__(self, text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise _refuse(f"must be a number, got {text!r}") from None
        above = value > self.low if self.open_low else value >= self.low
        if not (math.isfinite(value) and above and value <= self.high):
            bound = "above" if self.open_low else "from"
            raise _refuse(f"must be a number {bound} {self.low:g} up to {self.high:g}, got {text}")
        return value


@dataclass(frozen=True)
class Name:
    """A name or a YAML text, checked by its owner before any work: here only that it is given."""

    def __call__(self, text: str) -> str:
        if not text.strip():
            raise _refuse("must not be empty")
        return text


@dataclass(frozen=True)
class InputFolder:
    """An existing folder to read (a run folder)."""

    def __call__(self, text: str) -> Path:
        path = Path(text)
        if not text.strip() or not path.is_dir():
            raise _refuse(f"{text!r} is not a folder" if path.exists() else f"no folder {text!r}")
        return path


@dataclass(frozen=True)
class OutputPath:
    """A folder to write in, or with ``suffixes`` a file of one of these types (and, with
    ``or_folder``, a folder when it has none of them). The nearest existing folder of the path
    must take a new file; a file where a folder goes, or a folder where a file goes, is refused."""

    suffixes: tuple[str, ...] = ()
    or_folder: bool = False

    def __call__(self, text: str) -> Path:
        if not text.strip():
            raise _refuse("must not be empty")
        path = Path(text)
        is_file = path.suffix.lower() in self.suffixes
        if self.suffixes and not is_file and not self.or_folder:
            raise _refuse(f"{text} must end in one of {', '.join(self.suffixes)}")
        if is_file and path.is_dir():
            raise _refuse(f"{text} is a folder, not a {path.suffix} file")
        if not is_file and path.exists() and not path.is_dir():
            raise _refuse(f"{text} is a file, not a folder")
        _check_writable(path if path.is_dir() else path.parent)
        return path

    def is_file(self, path: Path) -> bool:
        """Whether ``path`` (a value of this flag) names a file rather than a folder."""
        return path.suffix.lower() in self.suffixes


def _check_writable(folder: Path) -> None:
    """A file can be made in ``folder`` or, if it is missing, in its nearest existing parent:
    tried with a nameless temporary file (root passes every permission check, /proc refuses)."""
    existing = folder.absolute()
    while not existing.exists():
        existing = existing.parent
    if not existing.is_dir():
        raise _refuse(f"{existing} is a file: no folder can be made below it")
    try:
        with tempfile.TemporaryFile(dir=existing):
            pass
    except OSError as exc:
        raise _refuse(f"no file can be made in {existing} ({exc.strerror or exc})") from None


SEED = Integer(0, SEED_HIGH)
EPISODES = Integer(1, 100_000)
TIMESTEPS = Integer(1, 10**10)
PIXELS = Integer(1, 4096)
"""A picture's width or height: pybullet's renderer allocates it whole."""
PROCESSES = Integer(1, 1024)
FRAME_SKIP = Integer(1, 10_000)
VERBOSITY = Integer(0, 2)
SECONDS = Number(0.0, 3600.0, open_low=True)
DEGREES = Number(-360.0, 360.0)
FRACTION = Number(0.0, 10.0)
"""A relative size (a model error, a noise level): 0 and up, 10 at most."""
NAME = Name()
RUN_FOLDER = InputFolder()
FOLDER = OutputPath()
JSON_FILE = OutputPath((".json",))
IMAGE_FILE = OutputPath((".png", ".jpg", ".jpeg", ".pdf", ".svg"))
VIDEO_FILE = OutputPath((".gif", ".mp4"))

KINDS = (Integer, Number, Name, InputFolder, OutputPath)
"""Every kind of flag value; a flag of another type is declared nowhere."""
