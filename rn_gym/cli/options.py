"""What the commands of `rn-gym` share: the parser that refuses in one line, a subcommand with its
defaults in ``--help``, the options several commands take (``--env``, ``--env-kwargs``,
``--episodes``, ``--seed``, ``--policy``, ``--out``), each declared here once. A library's checks
of what the user gave refuse with a :class:`~rn_gym.validation.UsageError` (inside
:func:`~rn_gym.validation.refusing`), never the work after them.

Seeds have two meanings, each with its default: the first of the episodes a policy is scored
or filmed on (:data:`TEST_SEED`, the test episodes of the evaluation protocol), and the seed of
what is made for training, a run or the demonstrations it may learn from (:data:`TRAINING_SEED`).
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
from typing import Any, NoReturn

from rn_gym import ENV_IDS
from rn_gym.agents.scoring.spellings import POLICY_SPECS
from rn_gym.evaluation.episodes import EVALUATION_SEED
from rn_gym.util import flags
from rn_gym.validation import refusing

TEST_SEED = EVALUATION_SEED
"""``--seed`` of the episodes a policy is scored or filmed on: the first test episode."""
TRAINING_SEED = 0
"""``--seed`` of a training run, and the first of the demonstration episodes: apart from the test
episodes (from :data:`TEST_SEED`)."""


Handler = Callable[[argparse.Namespace], int | None]
Subparsers = Any  # argparse's _SubParsersAction, private in the standard library
Target = argparse.ArgumentParser | argparse._MutuallyExclusiveGroup


class Parser(argparse.ArgumentParser):
    """argparse's parser with its refusals in one line, ``rn-gym <command>: error: ...`` (its own
    print the usage first); every subcommand's parser is one too."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {' '.join(message.split())} (see {self.prog} --help)\n")


def command(sub: Subparsers, name: str, summary: str, func: Handler) -> argparse.ArgumentParser:
    """A subcommand whose ``--help`` shows every flag's default."""
    parser: argparse.ArgumentParser = sub.add_parser(
        name, help=summary, description=summary, formatter_class=argparse.ArgumentDefaultsHelpFormatter
    )
    parser.set_defaults(func=func)
    return parser


def add_env(parser: argparse.ArgumentParser, help: str = "the env", **how: Any) -> None:
    """``--env``, one of the registered env ids; ``how`` says whether it is required or set."""
    options: dict[str, Any] = {"default": None, **how}
    parser.add_argument("--env", choices=ENV_IDS, help=help, **options)


def add_episodes(parser: argparse.ArgumentParser, episodes: int, seed: int = TEST_SEED, note: str = "") -> None:
    """The flags of a command that runs episodes: how many, the seed of the first (the next ones
    +1 each), the env's arguments; ``note`` says where they apply."""
    add_count_and_seed(
        parser, episodes, seed, f"number of episodes {note}", f"seed of the first episode, then +1 each {note}"
    )
    add_yaml(parser, "--env-kwargs", f"env arguments as a YAML mapping ('{{model_error: 0.1}}') {note}")


def add_yaml(parser: argparse.ArgumentParser, flag: str, help: str) -> None:
    """A flag whose value is a YAML mapping, read by the command's handler (None: empty)."""
    parser.add_argument(flag, type=flags.NAME, default=None, metavar="YAML", help=help)


def add_count_and_seed(
    parser: argparse.ArgumentParser, episodes: int | None, seed: int | None, episodes_help: str, seed_help: str
) -> None:
    """``--episodes`` and ``--seed`` with their help; a ``None`` default leaves the count or the seed
    to the library function the command calls (model-error's study and comparison have their own)."""
    parser.add_argument("--episodes", type=flags.EPISODES, default=episodes, help=episodes_help)
    parser.add_argument("--seed", type=flags.SEED, default=seed, help=seed_help)


def add_policy(target: Target, help: str = POLICY_SPECS, **how: Any) -> None:
    """``--policy``, a policy by name (:data:`POLICY_SPECS`)."""
    target.add_argument("--policy", type=flags.NAME, help=help, **how)


def add_out(
    parser: argparse.ArgumentParser, default: str | None, help: str = "output folder", kind: Any = flags.FOLDER
) -> None:
    """``--out``, where the command writes: a folder unless ``kind`` says another path."""
    parser.add_argument("--out", type=kind, default=default, help=help)


def parse_env_kwargs(text: str | None) -> dict[str, Any]:
    """``--env-kwargs`` as a mapping (none given: empty), refused as a usage error."""
    from rn_gym.envs import parse_env_kwargs

    with refusing():
        return parse_env_kwargs(text)
