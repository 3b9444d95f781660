"""``rn-gym benchmark`` on a local Ray: a grid runs once, a second invocation runs nothing, a run
that raises is reported while the others finish, an interrupted run goes on where it stopped, and
an unreachable cluster is refused within 30 s."""

from __future__ import annotations

import json
import os
import signal
import socket
import threading
import time
from pathlib import Path

import pytest

from rn_gym.agents.benchmark import driver as benchmark_module
from rn_gym.agents.benchmark import ray_cluster
from rn_gym.agents.benchmark.driver import benchmark
from rn_gym.agents.benchmark.grid import load_grid
from rn_gym.agents.benchmark.run import CPU_SPENT, execute_run
from rn_gym.agents.benchmark.store import summary_path
from rn_gym.agents.training import train as train_module
from rn_gym.agents.training.run_folder import latest_model, saved_timesteps
from rn_gym.cli import main
from tests.agents.benchmark.test_benchmark_grid import TINY_PPO, write_grid
from tests.cli.test_cli import assert_refused

TWO_RUNS = {
    "evaluation": {"episodes": 2},
    "envs": ["rn_gym/Deploy-v1"],
    "seeds": 1,
    "methods": {"controllers": {"policy": "controllers"}, "ppo": {"algo": "ppo", "params": TINY_PPO}},
}


def test_a_two_run_grid_runs_on_local_ray_and_a_second_invocation_runs_nothing(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    config, out = write_grid(tmp_path, TWO_RUNS), tmp_path / "out"
    outcome, paths = benchmark(config, out, max_concurrent=2)
    grid = load_grid(config)
    assert sorted(outcome.finished) == sorted(run.run_id for run in grid.runs) and not outcome.failed
    for run in grid.runs:
        summary = json.loads(summary_path(out, run.run_id).read_text())
        assert summary["run_id"] == run.run_id and len(summary["episodes"]["success_rate"]) == 2
    ppo = next(run for run in grid.runs if run.method == "ppo")
    assert saved_timesteps(out / "runs" / ppo.run_id / "final_model.zip") == 256
    evaluations = json.loads(summary_path(out, ppo.run_id).read_text())["evaluations"]
    assert evaluations["timesteps"] == [256] and len(evaluations["success_rate"]) == 1
    results = json.loads((out / "results.json").read_text())
    assert results["runs"] == {"expected": 2, "finished": 2, "missing": []}
    rows = results["envs"]["rn_gym/Deploy-v1"]["methods"]
    assert set(rows) == {"controller:rns_deploy", "ppo"}
    assert all(row["finished_seeds"] == [0] and "iqm" in row for row in rows.values())
    assert out / "results.md" in paths

    def no_ray(*args: object) -> None:
        raise AssertionError("a finished grid started Ray")

    monkeypatch.setattr(ray_cluster, "connect", no_ray)
    again, _ = benchmark(config, out, max_concurrent=2)
    assert again.finished == [] and again.skipped == 2


def test_a_failing_run_is_reported_and_the_others_finish(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """PPO refuses a batch of 1 when it is built, in the run: that run fails with its refusal, the
    chain of runs starting from it is not run, the zero policy's finishes; the command exits 1
    naming them."""
    grid = {
        "evaluation": {"episodes": 1},
        "envs": ["rn_gym/Deploy-v1"],
        "seeds": 1,
        "methods": {
            "zero": {"policy": "zero"},
            "broken": {"algo": "ppo", "params": {**TINY_PPO, "batch_size": 1}},
            "finetune2": {"algo": "ppo", "init": "finetune", "params": TINY_PPO},  # listed first: a chain
            "finetune": {"algo": "ppo", "init": "broken", "params": TINY_PPO},
        },
    }
    config, out = write_grid(tmp_path, grid), tmp_path / "out"
    runs = {run.method: run.run_id for run in load_grid(config).runs}
    assert main(["benchmark", config, "--out", str(out), "--max-concurrent", "2"]) == 1
    captured = capsys.readouterr()
    report = captured.out
    assert "1 runs finished, 0 already done, 1 failed, 2 not run" in report
    assert "4 runs to run, 0 done already, at most 2 at a time" in captured.err  # a line per run, kept in a log
    assert f"{runs['zero']} finished" in captured.err
    assert f"{runs['broken']} failed: UsageError: PPO refused the configuration" in captured.err
    assert f"{runs['finetune2']}: not run: it starts from {runs['finetune']}, which did not finish" in report
    assert f"{runs['broken']}: UsageError: PPO refused the configuration" in report
    assert f"{runs['finetune']}: not run: it starts from {runs['broken']}, which did not finish" in report
    assert summary_path(out, runs["zero"]).is_file()
    assert "PPO refused the configuration" in (out / "runs" / f"{runs['broken']}.error.txt").read_text()
    results = json.loads((out / "results.json").read_text())
    assert results["runs"]["missing"] == [runs["broken"], runs["finetune2"], runs["finetune"]]


def test_an_interrupted_run_goes_on_from_its_latest_model(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """A run stopped half-way (an exception at 128 of its 256 steps) is resumed by the next
    invocation, not started again: its command.txt has both invocations, its model 256 steps,
    its CPU time both invocations'."""
    grid = load_grid(write_grid(tmp_path, {**TWO_RUNS, "methods": {"ppo": TWO_RUNS["methods"]["ppo"]}}))
    (run,) = grid.runs
    runs = tmp_path / "runs"
    original = train_module.ProgressBar._on_step

    def stop_half_way(self: train_module.ProgressBar) -> bool:
        if self.num_timesteps >= 128:
            raise RuntimeError("the machine went away")
        return original(self)

    monkeypatch.setattr(train_module.ProgressBar, "_on_step", stop_half_way)
    with pytest.raises(RuntimeError, match="went away"):
        execute_run(run, grid.evaluation, grid.env_kwargs, str(runs))
    assert saved_timesteps(latest_model(runs / run.run_id)) == 128
    monkeypatch.setattr(train_module.ProgressBar, "_on_step", original)
    summary = execute_run(run, grid.evaluation, grid.env_kwargs, str(runs))
    assert saved_timesteps(runs / run.run_id / "final_model.zip") == 256
    assert len((runs / run.run_id / "command.txt").read_text().splitlines()) == 2
    assert summary["env_steps"] == 256
    spent = [float(line) for line in (runs / run.run_id / CPU_SPENT).read_text().split()]
    assert len(spent) == 2 and summary["cpu_s"] == pytest.approx(sum(spent)) and min(spent) > 0


def _closed_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return int(sock.getsockname()[1])


@pytest.mark.parametrize("address", [f"127.0.0.1:{_closed_port()}", "ray://192.0.2.1:10001", "10.255.255.1:6379"])
def test_an_unreachable_address_fails_within_10_s_in_one_line_touching_nothing(
    tmp_path: Path, capfd: pytest.CaptureFixture[str], address: str
) -> None:
    """Refused by the check of the address, or where something answers that is no Ray cluster
    (a proxy), by the connection's deadline; Ray's own log of its tries (on file descriptor 2,
    hence ``capfd``) kept off the terminal."""
    pytest.importorskip("ray")
    config, out = write_grid(tmp_path, TWO_RUNS), tmp_path / "out"
    start = time.monotonic()
    code = main(["benchmark", config, "--out", str(out), "--address", address])
    assert time.monotonic() - start < 10.0
    assert_refused(code, capfd.readouterr().err, address)
    assert not out.exists()


@pytest.mark.slow
def test_the_quick_grid_runs_every_method_end_to_end(tmp_path: Path) -> None:
    """configs/benchmark-quick.yaml: every run finishes and is aggregated (its wall time is a
    measurement, stated in the README, not asserted here: the machines are noisy)."""
    start = time.monotonic()
    outcome, _ = benchmark("benchmark-quick", tmp_path / "out")
    grid = load_grid("benchmark-quick")
    assert not outcome.failed and not outcome.blocked and len(outcome.finished) == len(grid.runs)
    results = json.loads((tmp_path / "out" / "results.json").read_text())
    assert results["runs"]["finished"] == len(grid.runs)
    for env_id in grid.envs:
        assert set(results["envs"][env_id]["methods"]) == set(grid.methods[env_id])
    print(f"benchmark-quick: {len(grid.runs)} runs in {time.monotonic() - start:.0f} s")


def test_a_sigterm_stops_the_grid_and_the_run_in_flight_saves_its_model(tmp_path: Path) -> None:
    """A job scheduler's stop (SIGTERM to the command) is a Ctrl-C: the run in flight is cancelled,
    its training saves the interrupted model, and the next invocation has it to go on from."""
    long_ppo = {**TINY_PPO, "n_timesteps": 200_000, "checkpoint_freq": 1_000_000}
    config = write_grid(tmp_path, {**TWO_RUNS, "methods": {"ppo": {"algo": "ppo", "params": long_ppo}}})
    out = tmp_path / "out"
    (run,) = load_grid(config).runs
    monitor = out / "runs" / run.run_id / "monitor"

    def stop_once_training() -> None:
        deadline = time.monotonic() + 120
        while not monitor.exists() and time.monotonic() < deadline:
            time.sleep(0.2)
        time.sleep(2.0)
        os.kill(os.getpid(), signal.SIGTERM)

    threading.Thread(target=stop_once_training, daemon=True).start()
    with pytest.raises(KeyboardInterrupt):
        benchmark(config, out, max_concurrent=1)
    steps = saved_timesteps(out / "runs" / run.run_id / "interrupted_model.zip")
    assert 0 < steps < 200_000
    assert signal.getsignal(signal.SIGTERM) is not benchmark_module._interrupt  # set for the run only
    assert not summary_path(out, run.run_id).exists()


def test_a_run_killed_with_only_its_best_model_starts_again(tmp_path: Path) -> None:
    """best_model.zip is no model to go on from: a run killed before it saved any other starts
    cleanly rather than failing on "holds no model"."""
    from rn_gym.agents.benchmark.run import _trained_steps

    (tmp_path / "checkpoints").mkdir()
    (tmp_path / "best_model.zip").write_bytes(b"evaluated, not resumable")
    assert _trained_steps(tmp_path) is None
