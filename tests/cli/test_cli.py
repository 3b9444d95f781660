"""The `rn-gym` command: its help, its one-line refusals of a user's mistakes, and train, resume
and evaluate end to end on tiny budgets."""

from __future__ import annotations

import argparse
import json
import os
import re
import signal
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3 import PPO
from stable_baselines3.common.save_util import load_from_pkl

from rn_gym import __version__
from rn_gym.agents.training import train as train_module
from rn_gym.agents.training.run_folder import saved_timesteps
from rn_gym.cli import DEPRECATED_COMMANDS, build_parser, main, speed
from rn_gym.evaluation.episodes import evaluate
from rn_gym.util.progress import progress_bar

PPO_TINY = [
    "-params",
    "n_envs:2",
    "n_steps:64",
    "batch_size:32",
    "n_epochs:1",
    "eval_freq:128",
    "n_eval_episodes:1",
    "checkpoint_freq:128",
    "policy_kwargs:{net_arch: [16]}",
]
PPO_ROLLOUT = 64 * 2  # n_steps * n_envs: PPO's learn ends on a whole rollout
SAC_TINY = [
    "--algo",
    "sac",
    "-params",
    "learning_starts:50",
    "buffer_size:1000",
    "batch_size:32",
    "eval_freq:1000",
    "n_eval_episodes:1",
    "checkpoint_freq:100",
    "policy_kwargs:{net_arch: [16]}",
]


def run_cli(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str]:
    """The exit status of ``rn-gym argv`` (argparse's own errors included) and its stderr."""
    try:
        code = main(argv)
    except SystemExit as exc:
        code = exc.code if isinstance(exc.code, int) else 1
    return code, capsys.readouterr().err


def assert_refused(code: int, err: str, message: str) -> None:
    """A refusal: exit status 2 and one line on stderr naming the problem (``message`` in it)."""
    assert code == 2 and message in err and len(err.strip().splitlines()) == 1, err


def interrupt_at(monkeypatch: pytest.MonkeyPatch, steps: int) -> None:
    """Send this process a real SIGINT (a Ctrl-C) once training reaches ``steps``. Python's own
    handler is installed for the test: a process started in the background by a non-interactive
    shell inherits SIGINT ignored, and a Ctrl-C would then never arrive."""
    signal.signal(signal.SIGINT, signal.default_int_handler)  # Python's default: left in place after

    def on_step(self: train_module.ProgressBar) -> bool:
        if self.num_timesteps >= steps:
            os.kill(os.getpid(), signal.SIGINT)
        return True

    monkeypatch.setattr(train_module.ProgressBar, "_on_step", on_step)


def folder_state(folder: Path) -> dict[str, bytes]:
    """Every path under ``folder`` with its content, to show that a refused command changed nothing."""
    return {str(p.relative_to(folder)): p.read_bytes() if p.is_file() else b"" for p in folder.rglob("*")}


@pytest.fixture(scope="module")
def null_space_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A tiny PPO run on Deploy-v1 in the null_space action mode, shorter than its evaluation period."""
    runs = tmp_path_factory.mktemp("runs")
    argv = [
        "train",
        "--runs",
        str(runs),
        "--timesteps",
        "256",
        *PPO_TINY,
        "eval_freq:1000",
        "env_kwargs:{action_mode: null_space}",
    ]
    assert main(argv) == 0
    (run,) = runs.iterdir()
    return run


def test_version_is_the_package_version(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["--version"]) == 0
    assert capsys.readouterr().out.strip() == f"rn-gym {__version__}"


def test_every_flag_of_every_subcommand_has_help_and_shows_its_default() -> None:
    parser = build_parser()
    (commands,) = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    assert set(commands.choices) == {
        "analyze",
        "reproduce",
        "model-error",
        "train",
        "evaluate",
        "demos",
        "enjoy",
        "render",
        "curves",
        "benchmark",
        "speed",
        "ptp-study",
        *DEPRECATED_COMMANDS,
    }
    for name, sub in commands.choices.items():
        assert sub.formatter_class is argparse.ArgumentDefaultsHelpFormatter, name
        for action in sub._actions:
            if not isinstance(action, argparse._HelpAction):
                assert action.help, f"{name} {action.option_strings or action.dest} has no help"
    assert "(default: ppo)" in commands.choices["train"].format_help()
    for text in [parser.format_help(), *(sub.format_help() for sub in commands.choices.values())]:
        assert "``" not in text and not re.search(r":(func|class|mod|data|meth):", text), text  # plain text


def test_commands_that_do_not_train_import_no_torch() -> None:
    code = (
        "import sys; from rn_gym.cli import build_parser; build_parser().parse_args(['analyze']); "
        "print(sorted(m for m in ('torch', 'stable_baselines3') if m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"


MISTAKES = [
    ("zero timesteps", ["train", "--timesteps", "0"], "--timesteps"),
    ("negative timesteps", ["train", "--timesteps", "-5"], "--timesteps"),
    ("misspelt hyperparameter", ["train", "-params", "learning_rat:0.001"], "learning_rate"),
    ("hyperparameter set by the trainer", ["train", "-params", "seed:3"], "--seed"),
    ("value the algorithm refuses", ["train", "-params", "learning_rate:fast"], "learning rate"),
    ("override without colon", ["train", "-params", "n_steps=64"], "key:value"),
    ("override not YAML", ["train", "-params", "policy_kwargs:{net_arch: [8"], "YAML"),
    ("env kwarg of the wrong type", ["train", "-params", "env_kwargs:{control_hz: fast}"], "control_hz"),
    ("unknown env kwarg", ["train", "-params", "env_kwargs:{contrl_hz: 10}"], "did you mean control_hz"),
    (
        "misspelt --env-kwargs",
        ["evaluate", "--controller", "rns_deploy", "--env", "rn_gym/Deploy-v1", "--env-kwargs", "{model_eror: 0.1}"],
        "did you mean model_error",
    ),
    ("--env-kwargs not YAML", ["evaluate", "--model", "{run}", "--env-kwargs", "{a: [1"], "line 1, column"),
    ("a file that is not a model", ["evaluate", "--model", "{run}/config.yaml"], "config.yaml is neither"),
    ("env_kwargs not a mapping", ["train", "-params", "env_kwargs:[1,2]"], "mapping"),
    ("fewer steps than learning_starts", ["train", "--algo", "sac", "--timesteps", "100"], "learning_starts"),
    ("unknown algorithm", ["train", "--algo", "a2c"], "a2c"),
    ("unknown env id to train on", ["train", "--env", "rn_gym/Nope-v0"], "Nope-v0"),
    ("unknown env id to evaluate on", ["evaluate", "--controller", "rns_deploy", "--env", "Nope-v0"], "Nope-v0"),
    ("missing run folder to resume", ["train", "--resume", "{tmp}/no_such_run"], "no_such_run"),
    ("missing run folder to evaluate", ["evaluate", "--model", "{tmp}/no_such_run"], "no_such_run"),
    ("folder that is not a run", ["evaluate", "--model", "{tmp}"], "config.yaml"),
    ("model on another env", ["evaluate", "--model", "{run}", "--env", "rn_gym/Inspect-v1"], "trained on"),
    ("--env-kwargs not a mapping", ["evaluate", "--model", "{run}", "--env-kwargs", "[1]"], "mapping"),
    (
        "--env-kwargs the env refuses",
        ["evaluate", "--model", "{run}", "--env-kwargs", "{control_hz: fast}"],
        "control_hz",
    ),
    ("controller of another task", ["evaluate", "--controller", "rns_deploy", "--env", "rn_gym/Inspect-v1"], "serves"),
    ("unknown controller", ["evaluate", "--controller", "rns_nope", "--env", "rn_gym/Deploy-v1"], "rns_nope"),
    ("controller without env", ["evaluate", "--controller", "rns_deploy"], "--env"),
    (
        "no episodes",
        ["evaluate", "--controller", "rns_deploy", "--env", "rn_gym/Deploy-v1", "--episodes", "0"],
        "--episodes",
    ),
    ("resume with a config flag", ["train", "--resume", "{run}", "--algo", "sac"], "--algo"),
    ("resume of a finished run", ["train", "--resume", "{run}"], "256 of its 256"),
    ("resume lowering the total", ["train", "--resume", "{run}", "--timesteps", "100"], "raise"),
]


@pytest.mark.parametrize(("argv", "word"), [m[1:] for m in MISTAKES], ids=[m[0] for m in MISTAKES])
def test_a_mistake_is_one_line_on_stderr_and_leaves_nothing(
    argv: list[str], word: str, tmp_path: Path, null_space_run: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    argv = [a.replace("{tmp}", str(tmp_path)).replace("{run}", str(null_space_run)) for a in argv]
    if argv[0] == "train":
        argv += ["--runs", str(tmp_path)]
    run_before = folder_state(null_space_run)
    code, err = run_cli(argv, capsys)
    assert code != 0
    assert word in err and "Traceback" not in err
    assert err.strip().splitlines()[-1].startswith(f"rn-gym {argv[0]}: error: ")
    assert list(tmp_path.iterdir()) == []
    assert folder_state(null_space_run) == run_before


def test_a_bug_keeps_its_traceback(monkeypatch: pytest.MonkeyPatch) -> None:
    """Only a usage error is one line: a ``ValueError`` of a bug in the work goes up as itself."""

    def broken(args: argparse.Namespace) -> None:
        raise ValueError("a bug, not a mistake")

    monkeypatch.setattr(speed, "bench_model", broken)
    with pytest.raises(ValueError, match="a bug"):
        main(["speed", "model"])


def test_a_bug_deep_in_training_keeps_its_traceback(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """The checks of a run are refusals; a ``ValueError`` of the training after them is not."""

    def broken(*args: object) -> None:
        raise ValueError("a bug deep in training")

    monkeypatch.setattr(train_module, "_learn", broken)
    with pytest.raises(ValueError, match="a bug deep in training"):
        main(["train", "--runs", str(tmp_path), "--timesteps", "256", *PPO_TINY])


def test_an_old_command_name_runs_its_command_with_a_one_line_notice(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    ran = []
    monkeypatch.setattr(speed, "bench_model", ran.append)
    assert main(["bench", "model"]) == 0
    (line,) = capsys.readouterr().err.strip().splitlines()
    assert len(ran) == 1 and line == "rn-gym bench: deprecated, now rn-gym speed; the old name goes in the next version"


def test_a_short_run_ends_on_an_evaluation(null_space_run: Path) -> None:
    evaluations = np.load(null_space_run / "evaluations.npz")
    assert list(evaluations["timesteps"]) == [256]
    assert (null_space_run / "command.txt").read_text().startswith("rn-gym train ")


def test_evaluate_scores_a_run_on_the_env_it_was_trained_on(null_space_run: Path, tmp_path: Path) -> None:
    """``--model RUN`` is ``--policy RUN`` on the run's env and episode kwargs: the same numbers."""
    out, spelt = tmp_path / "model", tmp_path / "policy"
    assert main(["evaluate", "--model", str(null_space_run), "--episodes", "2", "--seed", "7", "--out", str(out)]) == 0
    argv = ["--policy", str(null_space_run), "--env", "rn_gym/Deploy-v1", "--episodes", "2", "--seed", "7"]
    assert main(["evaluate", *argv, "--out", str(spelt)]) == 0
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics == json.loads((spelt / "metrics.json").read_text())
    model = PPO.load(null_space_run / "best_model.zip", device="cpu")
    with gym.make("rn_gym/Deploy-v1", action_mode="null_space") as env:
        expected = evaluate(model, env, 2, 7, {"scenario": "random"}).summary()
    scored = metrics[str(null_space_run)]
    assert scored["success_rate"]["mean"] == expected["success_rate"]
    assert scored["episode_length"]["mean"] == expected["mean_length"]
    assert scored["peak_base_deviation_deg"]["mean"] == expected["mean_peak_base_deviation_deg"]


def test_an_interrupted_run_resumes_to_its_total_and_keeps_everything(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    interrupt_at(monkeypatch, 192)
    assert main(["train", "--runs", str(tmp_path), "--timesteps", "256", *PPO_TINY]) == 130
    monkeypatch.undo()
    (run,) = tmp_path.iterdir()
    assert saved_timesteps(run / "interrupted_model.zip") == 192 and not (run / "final_model.zip").exists()
    config = (run / "config.yaml").read_text()

    assert main(["train", "--resume", str(run)]) == 0
    assert 256 <= saved_timesteps(run / "final_model.zip") < 256 + PPO_ROLLOUT
    trained = saved_timesteps(run / "final_model.zip")
    assert (run / "config.yaml").read_text() == f"{config}trained_timesteps: {trained}\n"
    timesteps = list(np.load(run / "evaluations.npz")["timesteps"])
    assert timesteps[0] == 128 < 192 < timesteps[-1] and len(timesteps) == 2
    assert len(list((run / "monitor").glob("*.monitor.csv"))) == 2
    assert len(list((run / "monitor" / "resume1").glob("*.monitor.csv"))) == 2
    assert [line.split()[2] for line in (run / "command.txt").read_text().splitlines()] == ["--runs", "--resume"]

    assert main(["train", "--resume", str(run), "--timesteps", "448"]) == 0  # from the final model, not the stale one
    assert 448 <= saved_timesteps(run / "final_model.zip") < 448 + PPO_ROLLOUT
    assert "n_timesteps: 448" in (run / "config.yaml").read_text()
    assert len(np.load(run / "evaluations.npz")["timesteps"]) == 3


def test_a_resumed_sac_run_goes_on_with_its_replay_buffer(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    interrupt_at(monkeypatch, 150)
    assert main(["train", "--runs", str(tmp_path), "--timesteps", "300", *SAC_TINY]) == 130
    monkeypatch.undo()
    (run,) = tmp_path.iterdir()
    assert (run / "checkpoints" / "sac_replay_buffer_100_steps.pkl").is_file()
    steps_before = saved_timesteps(run / "interrupted_model.zip")
    size_before = load_from_pkl(run / "interrupted_replay_buffer.pkl").size()

    out = tmp_path / "interrupted"  # a folder with an interrupted model only can be evaluated
    assert main(["evaluate", "--model", str(run), "--episodes", "1", "--out", str(out)]) == 0
    assert f"--model {run}: {run / 'interrupted_model.zip'}" in capsys.readouterr().out
    assert (out / "metrics.json").is_file()

    assert main(["train", "--resume", str(run)]) == 0
    steps_after = saved_timesteps(run / "final_model.zip")
    assert steps_after == 300
    assert load_from_pkl(run / "final_replay_buffer.pkl").size() == size_before + steps_after - steps_before
    assert list(np.load(run / "evaluations.npz")["timesteps"]) == [300]


@pytest.mark.parametrize(("installed", "peers"), [(False, []), (True, ["panda_gym:PandaReach-v3", "Pusher-v5"])])
def test_bench_peers_are_found_without_importing_them(
    installed: bool, peers: list[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    found = {"panda_gym": installed, "mujoco": installed}
    monkeypatch.setattr(speed.importlib.util, "find_spec", lambda name: object() if found[name] else None)
    assert speed._peer_ids() == peers


def test_progress_off_a_terminal_is_plain_lines(capsys: pytest.CaptureFixture[str]) -> None:
    """Output captured is no terminal: each redraw is a line of its own (no carriage returns); with
    the default delay, short work prints nothing."""
    for _ in progress_bar(range(3), desc="work", delay=0, mininterval=0, miniters=1):
        pass
    lines = capsys.readouterr().err.splitlines()
    assert "\r" not in "".join(lines) and lines[0].startswith("work:   0%") and "3/3" in lines[-1]
    for _ in progress_bar(range(3), desc="short"):
        pass
    assert capsys.readouterr().err == ""
