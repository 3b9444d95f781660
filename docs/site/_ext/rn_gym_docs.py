"""rn-gym's own Sphinx extension: page content read from the code at build time, so it cannot
drift from it. A page asks for it with a fenced block naming the generator, e.g.
``{env-docstring} rn_gym/Inspect-v1`` (an unfilled one fails the build as an unknown directive):

- ``env-docstring``: an env's docstring (Markdown in the MuJoCo v5 layout: Description, Action
  Space, Observation Space, Rewards, Starting State, Episode End, Arguments, Version History),
  found by its id through ``rn_gym.ENV_ENTRY_POINTS``.
- ``cli-reference``: every command of ``rn-gym`` from its parser (``rn_gym.cli.build_parser``):
  its summary, its usage and a table of its arguments with their defaults, the help text
  expanded by argparse as ``--help`` shows it.
- ``mutation-breaks``: the breaks of the mutation run (``tests/mutations.py``), one line each.
"""

from __future__ import annotations

import argparse
import importlib
import inspect
import re
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

from sphinx.application import Sphinx

ROOT = Path(__file__).resolve().parents[3]


def env_class(env_id: str) -> type:
    """The class registered under ``env_id``."""
    from rn_gym import ENV_ENTRY_POINTS

    module, name = ENV_ENTRY_POINTS[env_id].split(":")
    return getattr(importlib.import_module(module), name)


def env_docstring(env_id: str) -> str:
    """The docstring of the env registered as ``env_id``."""
    return inspect.cleandoc(env_class(env_id).__doc__ or "")


USAGE_WIDTH = 80  # columns of the usage blocks, whatever the terminal that builds the docs


def _text(text: str) -> str:
    """Plain text as Markdown: its punctuation escaped, its whitespace one space."""
    return re.sub(r"([\\`*_\[\]<>|])", r"\\\1", " ".join(text.split()))


def _subcommands(parser: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    actions = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    return dict(actions[0].choices) if actions else {}


def _usage(parser: argparse.ArgumentParser) -> str:
    formatter = argparse.HelpFormatter(parser.prog, width=USAGE_WIDTH)
    formatter.add_usage(parser.usage, parser._actions, parser._mutually_exclusive_groups)
    return formatter.format_help().strip()


def _argument_row(parser: argparse.ArgumentParser, action: argparse.Action) -> str:
    formatter = argparse.HelpFormatter(parser.prog)
    names = ", ".join(action.option_strings) or formatter._get_default_metavar_for_positional(action)
    if action.option_strings and action.nargs != 0:
        names += " " + formatter._format_args(action, formatter._get_default_metavar_for_optional(action))
    default = "" if action.default in (None, argparse.SUPPRESS) or action.nargs == 0 else f"`{action.default}`"
    if not action.option_strings or action.required:
        default = "(required)"
    return f"| `{names}` | {default} | {_text(formatter._expand_help(action)) if action.help else ''} |"


def command_markdown(name: str, parser: argparse.ArgumentParser) -> str:
    """One command's section: summary, usage, arguments."""
    rows = [_argument_row(parser, a) for a in parser._actions if not isinstance(a, argparse._HelpAction)]
    return "\n".join(
        [
            f"## `{name}`",
            "",
            _text(parser.description or ""),
            "",
            "```text",
            _usage(parser),
            "```",
            "",
            "| argument | default | what it is |",
            "|---|---|---|",
            *rows,
        ]
    )


def cli_reference() -> str:
    """A section per command of ``rn-gym``, after the command's own description and usage."""
    from rn_gym import cli

    parser = cli.build_parser()
    head = f"{inspect.cleandoc(parser.description or '')}\n\n```text\n{_usage(parser)}\n```"
    commands = [
        command_markdown(f"{parser.prog} {name}", sub)
        for name, sub in _subcommands(parser).items()
        if name not in cli.DEPRECATED_COMMANDS
    ]
    return "\n\n".join([head, *commands])


def mutation_breaks() -> str:
    """Each break of the mutation run with what a user would get, one item each."""
    if str(ROOT) not in sys.path:
        sys.path.insert(0, str(ROOT))
    from tests.mutations import MUTATIONS

    return "\n".join(f"- `{name}`: {' '.join((fn.__doc__ or '').split())}" for name, fn in MUTATIONS.items())


GENERATORS: dict[str, Callable[..., str]] = {
    "env-docstring": env_docstring,
    "cli-reference": cli_reference,
    "mutation-breaks": mutation_breaks,
}
"""What each generated block of a page is made by, called with the block's arguments."""

_BLOCK = re.compile(r"^```\{(" + "|".join(GENERATORS) + r")\}([^\n]*)\n```$", re.M)


def fill_generated_blocks(app: Sphinx, docname: str, source: list[str]) -> None:
    """``source-read``: each generated block of the page replaced by its Markdown, before the
    page is parsed (its headings then nest under the page's like any other)."""
    source[0] = _BLOCK.sub(lambda m: GENERATORS[m.group(1)](*m.group(2).split()), source[0])


def setup(app: Sphinx) -> dict[str, Any]:
    app.connect("source-read", fill_generated_blocks)
    return {"parallel_read_safe": True, "parallel_write_safe": True, "env_version": 1}
