"""The old flat paths of ``rn_gym.agents``, kept for one version: each warns where it is used."""

from __future__ import annotations

import importlib
import warnings
from collections.abc import Callable, Mapping


def warn_moved(old: str, new: str) -> None:
    """Warn that ``old`` is now ``new`` (a ``DeprecationWarning`` pointing at the importer)."""
    warnings.warn(f"{old} moved to {new}; the old path goes in the next version", DeprecationWarning, stacklevel=3)


def moved_names(package: str, routes: Mapping[str, str]) -> Callable[[str], object]:
    """A module ``__getattr__`` for ``package`` that serves the names its old flat module had from
    the modules they moved to (``routes``: name -> module), with a warning."""

    def __getattr__(name: str) -> object:
        if name not in routes:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        warn_moved(f"{package}.{name}", f"{routes[name]}.{name}")
        return getattr(importlib.import_module(routes[name]), name)

    return __getattr__
