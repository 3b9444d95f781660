"""The command line's first moments: a Ctrl-C while ``rn-gym`` still imports its packages (the
physics, gymnasium, torch: a second or more) ends it in one line with exit status 130, as a
Ctrl-C later on does (:func:`rn_gym.cli.main`). Only the ``rn-gym`` command is guarded: a program
that imports rn_gym keeps its own SIGINT handling. Standard library only, imported first."""

from __future__ import annotations

import signal
import sys
from pathlib import Path
from types import FrameType
from typing import NoReturn

COMMAND = "rn-gym"


def _interrupted(signum: int, frame: FrameType | None) -> NoReturn:
    words = sys.argv[1:2] if len(sys.argv) > 1 and not sys.argv[1].startswith("-") else []
    print(f"{' '.join([COMMAND, *words])}: interrupted", file=sys.stderr)
    raise SystemExit(130)


def guard() -> None:
    """In the ``rn-gym`` command, turn a Ctrl-C into one line and exit status 130 until
    :func:`release`."""
    if Path(sys.argv[0]).name == COMMAND and signal.getsignal(signal.SIGINT) is signal.default_int_handler:
        signal.signal(signal.SIGINT, _interrupted)


def release() -> None:
    """Python's own Ctrl-C again (a ``KeyboardInterrupt``), which the command handles from here on."""
    if signal.getsignal(signal.SIGINT) is _interrupted:
        signal.signal(signal.SIGINT, signal.default_int_handler)
