"""The Ray cluster a benchmark runs on: its address checked, and connected to, within
:data:`CONNECT_TIMEOUT_S`, with Ray's own log of its tries kept off the terminal. Light to import
(Ray itself is imported only to connect), so that the command can try an address first."""

from __future__ import annotations

import contextlib
import os
import signal
import socket
import threading
from collections.abc import Iterator
from typing import Any
from urllib.parse import urlsplit

from rn_gym.agents.signals import handled
from rn_gym.validation import UsageError

CONNECT_TIMEOUT_S = 4.0
"""How long a cluster's address may take to answer, and then Ray to connect to it, before the
command gives up on it (Ray itself retries for 20 s, logging each try)."""


def check_address(address: str | None) -> None:
    """``ValueError`` within :data:`CONNECT_TIMEOUT_S` when ``address`` (``host:port`` or
    ``ray://host:port``) does not answer; ``None`` (a local Ray) and ``auto`` are Ray's to find."""
    if address in (None, "auto"):
        return
    assert address is not None
    parts = urlsplit(address if "://" in address else f"//{address}")
    default_port = 10001 if parts.scheme == "ray" else 6379
    try:
        port = parts.port or default_port
    except ValueError as exc:
        raise ValueError(f"--address {address} is not host:port or ray://host:port") from exc
    if not parts.hostname:
        raise ValueError(f"--address {address} is not host:port or ray://host:port")
    try:
        socket.create_connection((parts.hostname, port), timeout=CONNECT_TIMEOUT_S).close()
    except OSError as exc:
        raise ValueError(f"cannot reach a Ray cluster at {address}: {exc}") from exc


class _ConnectTimeout(BaseException):
    """The end of the time to connect: not an ``Exception``, which Ray's connect loop retries on."""


@contextlib.contextmanager
def _quiet_with_deadline(seconds: float) -> Iterator[None]:
    """The span with this process's stderr (file descriptor 2, where Ray's core logs its tries)
    sent to nowhere, and cut short by :class:`_ConnectTimeout` after ``seconds`` (in the main
    thread; elsewhere no signal can cut it)."""

    def alarm(signum: int, frame: Any) -> None:
        raise _ConnectTimeout

    saved = os.dup(2)
    with open(os.devnull, "w") as null:
        os.dup2(null.fileno(), 2)
    try:
        if threading.current_thread() is not threading.main_thread():
            yield
            return
        with handled(signal.SIGALRM, alarm):
            signal.setitimer(signal.ITIMER_REAL, seconds)
            try:
                yield
            finally:
                signal.setitimer(signal.ITIMER_REAL, 0)
    finally:
        os.dup2(saved, 2)
        os.close(saved)


def connect(address: str | None, max_concurrent: int) -> bool:
    """Connect to Ray (a new local one when ``address`` is None); whether this call started it."""
    import ray

    if ray.is_initialized():
        return False
    options: dict[str, Any] = {"include_dashboard": False, "log_to_driver": False, "logging_level": "error"}
    try:
        if address is None:
            ray.init(num_cpus=max_concurrent, **options)
        else:
            with _quiet_with_deadline(CONNECT_TIMEOUT_S):
                ray.init(address=address, **options)
    except _ConnectTimeout:
        ray.shutdown()
        raise UsageError(
            f"cannot connect to Ray at {address} within {CONNECT_TIMEOUT_S:g} s: no Ray cluster answers there"
        ) from None
    except (ConnectionError, RuntimeError, ValueError) as exc:
        raise ValueError(f"cannot connect to Ray at {address}: {str(exc).splitlines()[0]}") from exc
    return True


def cluster_cpus() -> int:
    """The CPUs of the Ray cluster connected to (this machine's for a local one)."""
    import ray

    return max(int(ray.cluster_resources().get("CPU", 1)), 1)
