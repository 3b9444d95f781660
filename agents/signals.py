"""Signal handlers set for a span of code and restored after it.

Only the main thread may set a handler: elsewhere the span runs with the handlers as they are.
"""

from __future__ import annotations

import contextlib
import signal
import threading
from collections.abc import Callable, Iterator
from typing import Any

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
