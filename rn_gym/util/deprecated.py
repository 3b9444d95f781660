"""Old import paths kept for one version, each warning where it is used: names a module had
(:func:`moved_names`) and whole modules that moved (:func:`moved_modules`), served from where
they are now without a file left at the old path."""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.machinery
import sys
import warnings
from collections.abc import Callable, Mapping, Sequence
from types import ModuleType

MOVED_MODULES: dict[str, str] = {}
"""Every old module path still served (old dotted name -> new), filled by :func:`moved_modules`."""


def warn_moved(old: str, new: str) -> None:
    """Warn that ``old`` is now ``new`` (a ``DeprecationWarning`` pointing at the user's code
    when called from the code that serves the old path)."""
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


class _MovedModule(importlib.abc.Loader):
    """Loads an old module path as a module warning on import and serving the new module's names."""

    def __init__(self, new: str) -> None:
        self.new = new

    def create_module(self, spec: importlib.machinery.ModuleSpec) -> None:
        return None  # the default module

    def exec_module(self, module: ModuleType) -> None:
        warn_moved(module.__name__, self.new)
        new = importlib.import_module(self.new)
        module.__doc__ = f"Moved to :mod:`{self.new}`: this path is kept, with a warning, for one version."
        public: Sequence[str] = getattr(new, "__all__", [name for name in vars(new) if not name.startswith("_")])
        vars(module).update({name: getattr(new, name) for name in public})
        vars(module)["__getattr__"] = lambda name: getattr(new, name)  # the private names too


class _MovedModuleFinder(importlib.abc.MetaPathFinder):
    """Finds the old paths of :data:`MOVED_MODULES`, and only them."""

    def find_spec(
        self, fullname: str, path: Sequence[str] | None, target: ModuleType | None = None
    ) -> importlib.machinery.ModuleSpec | None:
        if fullname not in MOVED_MODULES:
            return None
        return importlib.machinery.ModuleSpec(fullname, _MovedModule(MOVED_MODULES[fullname]))


_FINDER = _MovedModuleFinder()


def moved_modules(package: str, routes: Mapping[str, str]) -> None:
    """Serve ``package.<old>`` for each ``old -> new`` of ``routes`` (``new`` a dotted module
    name): an import of the old path warns and gives a module with the new one's names. Called
    by ``package``'s ``__init__``, so that the old paths exist once the package is imported."""
    MOVED_MODULES.update({f"{package}.{old}": new for old, new in routes.items()})
    if _FINDER not in sys.meta_path:
        sys.meta_path.insert(0, _FINDER)
