"""YAML as rn-gym reads it (configs, grids, ``--params``, run folders): PyYAML's safe loader with
YAML 1.2's floats, so that ``learning_rate: 3e-4`` is the number 0.0003. PyYAML follows YAML 1.1,
whose floats need a dot (``3.0e-4``), and reads ``3e-4`` as the string ``'3e-4'``, which SB3
refuses only once the model is built, after a run has started."""

from __future__ import annotations

import re
from typing import Any

import yaml

from rn_gym.validation import UsageError


class _Loader(yaml.SafeLoader):
    """The safe loader, plus YAML 1.2's floats with an exponent and no dot."""


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float", re.compile(r"^[-+]?[0-9][0-9_]*(?:\.[0-9_]*)?[eE][-+]?[0-9]+$"), list("-+0123456789")
)


def load_yaml(text: str) -> Any:
    """``text`` parsed as YAML by the safe loader, ``3e-4`` read as a float; ``yaml.YAMLError``
    on a syntax error."""
    return yaml.load(text, Loader=_Loader)  # a SafeLoader: no arbitrary objects


def parse_yaml(text: str, what: str) -> Any:
    """:func:`load_yaml` of ``text``, a syntax error as a one-line ``UsageError`` naming ``what``
    and, where PyYAML found it, the line and column."""
    try:
        return load_yaml(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        raise UsageError(f"{what} is not valid YAML{where}: {getattr(exc, 'problem', None) or exc}") from exc
