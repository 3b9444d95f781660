"""Signal handlers set for a span of code and restored after it, and the word a stopped command
leaves.

Only the main thread may set a handler: elsewhere the span runs with the handlers as they are.
"""

from __future__ import annotations

import contextlib
import signal
import sys
import threading
from collections.abc import Callable, Iterator
from typing import Any, NoReturn

Handler = Callable[[int, Any], Any] | int | signal.Handlers


@contextlib.contextmanager
def handled(signum: int, handler: Handler) -> Iterator[None]:
    """``handler`` for ``signum`` while the span runs, the previous one restored after it."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signum, handler)
    try:
        yield
    finally:
        signal.signal(signum, previous)


def stopped(exc: BaseException, message: str) -> NoReturn:
    """Raise ``exc`` again, with ``message`` (what was kept, how to go on): a Ctrl-C as a
    ``KeyboardInterrupt`` of ``message``, which the command prints as its one line; anything else,
    a bug keeping its traceback, after ``message`` on stderr."""
    if isinstance(exc, KeyboardInterrupt):
        raise KeyboardInterrupt(message) from exc
    print(message, file=sys.stderr)
    raise exc
