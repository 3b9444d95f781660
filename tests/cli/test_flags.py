"""Every flag of every command refuses its bad values in one line, exit status 2, with nothing
written: the cases are generated from the parsers, each flag's from the kind it declares
(:mod:`rn_gym.util.flags`), so a new flag is covered by this file as it is. And a Ctrl-C exits with
130 and one line, as a real SIGINT to a real process."""

from __future__ import annotations

import argparse
import signal
import subprocess
import sys
import time
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest

from rn_gym.cli import DEPRECATED_COMMANDS, build_parser, main
from rn_gym.util import flags

BASES: dict[str, tuple[list[str], dict[str, str]]] = {
    "analyze": ([], {}),
    "reproduce": ([], {}),
    "model-error": ([], {}),
    "ptp-study": (["episodes"], {}),
    "train": ([], {}),
    "evaluate": ([], {"--controller": "rns_deploy", "--env": "rn_gym/Deploy-v1"}),
    "demos": ([], {"--env": "rn_gym/Deploy-v1"}),
    "enjoy": ([], {"--env": "rn_gym/Deploy-v1", "--policy": "zero", "--video": "v.gif"}),
    "render": ([], {}),
    "curves": (["."], {}),
    "benchmark": (["benchmark-quick"], {}),
    "speed": (["model"], {}),
}
"""Per command, a command line it takes (positionals, then flags) for a bad value to spoil."""

FILE = "existing.txt"
"""A file in the test's folder: where a folder goes, below which one would be made, or of a type
no flag writes (so that it would be overwritten)."""

SKIPPED = (argparse._HelpAction, argparse._VersionAction, argparse._StoreTrueAction, argparse._SubParsersAction)


def commands() -> dict[str, argparse.ArgumentParser]:
    """Each command by its name (not the old names kept one version, the same parsers)."""
    (sub,) = [a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction)]
    return {name: parser for name, parser in sub.choices.items() if name not in DEPRECATED_COMMANDS}


def valued_actions(parser: argparse.ArgumentParser) -> Iterator[argparse.Action]:
    return (action for action in parser._actions if not isinstance(action, SKIPPED))


def bad_values(action: argparse.Action) -> list[str]:
    """The values ``action`` must refuse, from its kind: out of its bounds, of the wrong type,
    empty; for paths, the places no file can go."""
    kind = action.type
    if action.choices is not None:
        return ["nope", ""]
    if isinstance(kind, flags.Integer):
        below = {str(kind.low - 1), *(str(v) for v in (-1, 0) if v < kind.low)}
        return sorted({"x", "1.5", "", *below, str(kind.high + 1), "1" + "0" * 30})
    if isinstance(kind, flags.Number):
        low = {str(kind.low)} if kind.open_low else set()
        return sorted({"x", "", "nan", "inf", "-inf", str(kind.low - 1), "1e300", *low})
    if isinstance(kind, flags.Name):
        return ["", " "]
    if isinstance(kind, flags.InputFolder):
        return ["", "missing", FILE]
    assert isinstance(kind, flags.OutputPath), f"{action.option_strings or action.dest} declares no kind of flags"
    unwritable = ["/proc/x", "/proc/x/y", f"{FILE}/x"]
    if not kind.suffixes:
        return ["", *unwritable, FILE]
    unknown_type = [] if kind.or_folder else ["x.unknown"]  # else a folder of that name
    return ["", FILE, *unknown_type, *(f"{path}{kind.suffixes[0]}" for path in unwritable)]


def cases() -> Iterator[tuple[str, list[str]]]:
    for command, parser in commands().items():
        positionals, options = BASES[command]
        for action in valued_actions(parser):
            for value in bad_values(action):
                values = [value] * action.nargs if isinstance(action.nargs, int) else [value]
                yield (
                    f"{command} {action.option_strings[:1] or [action.dest]} {value!r}",
                    _argv(command, parser, action, values, positionals, options),
                )


def _argv(
    command: str,
    parser: argparse.ArgumentParser,
    action: argparse.Action,
    values: list[str],
    positionals: list[str],
    options: dict[str, str],
) -> list[str]:
    """The base command line of ``command`` with ``values`` given to ``action``, its rivals of a
    mutually exclusive group left out."""
    rivals = {action.option_strings[0]} if action.option_strings else set()
    for group in parser._mutually_exclusive_groups:
        if action in group._group_actions:
            rivals |= {a.option_strings[0] for a in group._group_actions}
    if not action.option_strings:
        return [command, *values, *(a for flag, v in options.items() for a in (flag, v))]
    kept = [a for flag, v in options.items() if flag not in rivals for a in (flag, v)]
    return [command, *positionals, *kept, action.option_strings[0], *values]


CASES = list(cases())


def test_every_command_has_a_base_and_every_flag_a_kind() -> None:
    assert set(BASES) == set(commands())
    for parser in commands().values():
        for action in valued_actions(parser):
            assert action.choices is not None or isinstance(action.type, flags.KINDS), action
    assert len(CASES) > 250


def folder_state(folder: Path) -> set[str]:
    return {str(path.relative_to(folder)) for path in folder.rglob("*")}


@pytest.mark.parametrize("argv", [case[1] for case in CASES], ids=[case[0] for case in CASES])
def test_a_bad_flag_value_is_one_line_exit_2_and_nothing_written(
    argv: list[str], tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.chdir(tmp_path)  # default output folders land here, where a write would show
    (tmp_path / FILE).write_text("mine\n")
    before = folder_state(tmp_path)
    code = main(argv)
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert code == 2 and len(lines) == 1, captured.err
    assert lines[0].startswith(f"rn-gym {argv[0]}: error: ") and "Traceback" not in captured.err
    assert captured.out == ""
    assert folder_state(tmp_path) == before and (tmp_path / FILE).read_text() == "mine\n"


def rn_gym(argv: list[str], cwd: Path) -> subprocess.Popen[str]:
    """``rn-gym argv`` in a new process whose SIGINT is Python's own (a shell in the background
    passes it on ignored)."""
    script = Path(sys.executable).with_name("rn-gym")
    return subprocess.Popen(
        [str(script), *argv],
        cwd=cwd,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )


def test_a_bad_flag_value_exits_2_from_a_real_process(tmp_path: Path) -> None:
    process = rn_gym(["enjoy", "--env", "rn_gym/Deploy-v1", "--policy", "zero", "--video", "/proc/x.gif"], tmp_path)
    _, err = process.communicate(timeout=60)
    assert process.returncode == 2 and len(err.strip().splitlines()) == 1 and "/proc" in err, err


def wait_until(condition: Callable[[], bool], process: subprocess.Popen[str]) -> None:
    deadline = time.monotonic() + 120
    while not condition():
        assert process.poll() is None and time.monotonic() < deadline, process.stderr and process.stderr.read()
        time.sleep(0.02)


MOMENTS: dict[str, Callable[[int, Path], bool]] = {
    "importing the physics": lambda pid, runs: "pinocchio" in Path(f"/proc/{pid}/maps").read_text(),
    "parsing, torch half imported": lambda pid, runs: "libtorch" in Path(f"/proc/{pid}/maps").read_text(),
    "making the run's envs": lambda pid, runs: any(runs.glob("*/monitor")),
    "training": lambda pid, runs: any(runs.glob("*/tb")),
}
"""Moments of ``rn-gym train``, each seen from outside the process: where a Ctrl-C lands."""


@pytest.mark.parametrize("moment", list(MOMENTS))
def test_a_ctrl_c_exits_130_with_one_line(moment: str, tmp_path: Path) -> None:
    runs = tmp_path / "runs"
    process = rn_gym(["train", "--runs", str(runs), "--timesteps", "100000", "-params", "n_envs:1"], tmp_path)
    wait_until(lambda: MOMENTS[moment](process.pid, runs), process)
    process.send_signal(signal.SIGINT)
    _, err = process.communicate(timeout=120)
    assert process.returncode == 130 and len(err.strip().splitlines()) == 1, err
    assert err.startswith("rn-gym train: interrupted") and "Traceback" not in err
