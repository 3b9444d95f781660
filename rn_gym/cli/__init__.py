"""The `rn-gym` command: analyze, reproduce, model-error, ptp-study, train, evaluate, demos, enjoy, render,
curves, benchmark, speed; a module per group of commands, each command's parser beside its handler.
No command's name is the start of another's (``bench``, ``speed``'s old name, is kept one version
as :data:`DEPRECATED_COMMANDS`).

A user's mistake ends the command with one line ``rn-gym <command>: error: <message>`` on stderr
and exit status 2, before anything is written: a bad flag value where argparse reads it (each
flag's kind is in :mod:`rn_gym.util.flags`), a misspelt name, a missing run folder, a model or a
controller of another env where the library refuses it, as a
:class:`~rn_gym.validation.UsageError` naming the problem. Any other exception is a bug and
keeps its traceback. A Ctrl-C, at any moment, exits with 130 and one line.
"""

from __future__ import annotations

import argparse
import shlex
import sys
from typing import Any

from rn_gym import __version__
from rn_gym.cli import benchmark, episodes, studies, tools, training
from rn_gym.cli.options import Parser, Subparsers
from rn_gym.util import startup
from rn_gym.validation import UsageError

DESCRIPTION = """\
Free-floating space robots: the paper's analyses, Gymnasium envs, analytic controllers and
Stable-Baselines3 agents. A mistyped flag or name is refused in one line (exit status 2) before
anything is written; a Ctrl-C exits with status 130."""

COMMANDS = (
    studies.add_analyze,
    studies.add_reproduce,
    studies.add_model_error,
    studies.add_ptp_study,
    training.add_train,
    episodes.add_evaluate,
    episodes.add_demos,
    episodes.add_enjoy,
    tools.add_render,
    training.add_curves,
    benchmark.add_benchmark,
    tools.add_speed,
)
"""Each command's parser, in the order ``--help`` lists them."""

DEPRECATED_COMMANDS = {"bench": "speed"}
"""Old names of commands, kept one version: each runs its command, listed nowhere, with a one-line
notice on stderr."""


def build_parser() -> argparse.ArgumentParser:
    """The parser of every subcommand."""
    parser = Parser(prog="rn-gym", description=DESCRIPTION, formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    parser.add_argument("--version", action="version", version=f"rn-gym {__version__}")
    sub: Subparsers = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for add in COMMANDS:
        add(sub)
    for old, new in DEPRECATED_COMMANDS.items():
        sub.choices[old] = sub.choices[new]
    return parser


def _parse(argv: list[str] | None) -> argparse.Namespace | int:
    """The parsed ``argv``, or the exit status where argparse ends the command (a refusal, 2;
    ``--help`` and ``--version``, 0)."""
    try:
        return build_parser().parse_args(argv)
    except SystemExit as exc:
        return exc.code if isinstance(exc.code, int) else 0 if exc.code is None else 2


def _ignore(unraisable: Any) -> None:
    """An error Python cannot raise (a finalizer's), left unsaid."""


def main(argv: list[str] | None = None) -> int:
    """Run the command of ``argv`` (default: ``sys.argv[1:]``); returns the exit status."""
    prog = "rn-gym"
    startup.release()
    try:
        args = _parse(argv)
        if isinstance(args, int):
            return args
        prog = f"rn-gym {args.command}"
        if args.command in DEPRECATED_COMMANDS:
            new = DEPRECATED_COMMANDS[args.command]
            print(f"{prog}: deprecated, now rn-gym {new}; the old name goes in the next version", file=sys.stderr)
        args.command_line = shlex.join(sys.argv if argv is None else ["rn-gym", *argv])
        return args.func(args) or 0
    except KeyboardInterrupt as exc:
        sys.unraisablehook = _ignore  # the finalizers of objects the Ctrl-C cut short in their making
        print(f"{prog}: interrupted{f': {exc}' if str(exc) else ''}", file=sys.stderr)
        return 130
    except UsageError as exc:
        print(f"{prog}: error: {' '.join(str(exc).split())}", file=sys.stderr)
        return 2


__all__ = ["DEPRECATED_COMMANDS", "build_parser", "main"]
