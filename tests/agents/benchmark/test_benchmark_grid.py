"""The benchmark grid: what a grid file expands to, the run ids that name its runs, and every
refusal before any run starts (``rn-gym benchmark``, :mod:`rn_gym.agents.benchmark.grid`)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import yaml

from rn_gym.agents.benchmark.driver import list_runs, runs_to_do
from rn_gym.agents.benchmark.grid import load_grid
from rn_gym.agents.benchmark.store import summary_path
from rn_gym.agents.plan_generator.study import GENERATOR_EXPERT_OPTIONS
from rn_gym.baselines import controllers_for, expert_for
from rn_gym.envs import task_of
from tests.cli.test_cli import assert_refused, run_cli

TINY_PPO = {"n_timesteps": 256, "n_envs": 1, "n_steps": 128, "batch_size": 64, "eval_freq": 256, "n_eval_episodes": 1}
GRID = {
    "evaluation": {"episodes": 2},
    "envs": ["rn_gym/Inspect-v1", "rn_gym/Deploy-v1"],
    "seeds": 2,
    "methods": {
        "controllers": {"policy": "controllers"},
        "random": {"policy": "random"},
        "zero": {"policy": "zero", "seeds": 4},
        "dagger": {
            "algo": "dagger",
            "action_mode": "null_space",
            "params": {"n_rounds": 1},
            "envs": {"rn_gym/Deploy-v1": {"seeds": [0, 7]}},
        },
        "finetune": {"algo": "ppo", "config": "ppo_finetune", "init": "dagger", "params": TINY_PPO, "seeds": [0]},
    },
}


def write_grid(tmp_path: Path, grid: dict, name: str = "grid.yaml") -> str:
    path = tmp_path / name
    path.write_text(yaml.safe_dump(grid, sort_keys=False))
    return str(path)


def test_a_grid_reads_an_exponent_without_a_dot_as_a_number(tmp_path: Path) -> None:
    path = tmp_path / "grid.yaml"
    path.write_text("envs: [rn_gym/PTP-v1]\nmethods:\n  ppo: {algo: ppo, seeds: 1, params: {learning_rate: 3e-4}}\n")
    (run,) = load_grid(str(path)).runs
    assert run.config.algo_kwargs["learning_rate"] == 3e-4


def test_a_grid_expands_to_envs_x_methods_x_seeds(tmp_path: Path) -> None:
    grid = load_grid(write_grid(tmp_path, GRID))
    runs = {
        (run.env_id, run.method): [r.seed for r in grid.runs if (r.env_id, r.method) == (run.env_id, run.method)]
        for run in grid.runs
    }
    inspect_controllers = [f"controller:{name}" for name in controllers_for("inspect")]
    assert list(grid.methods["rn_gym/Inspect-v1"]) == [*inspect_controllers, "random", "zero", "dagger", "finetune"]
    for name in inspect_controllers:
        assert runs[("rn_gym/Inspect-v1", name)] == [0]  # a deterministic policy is one run
    assert runs[("rn_gym/Inspect-v1", "zero")] == [0]
    assert runs[("rn_gym/Inspect-v1", "random")] == [0, 1]  # the grid's seeds
    assert runs[("rn_gym/Inspect-v1", "dagger")] == [0, 1]
    assert runs[("rn_gym/Deploy-v1", "dagger")] == [0, 7]  # the env's own seeds
    finetune = next(run for run in grid.runs if run.method == "finetune" and run.env_id == "rn_gym/Inspect-v1")
    dagger = next(
        run for run in grid.runs if run.method == "dagger" and run.env_id == "rn_gym/Inspect-v1" and run.seed == 0
    )
    assert finetune.needs == (dagger.run_id,) and finetune.config.init == f"benchmark:{dagger.run_id}"
    assert len({run.run_id for run in grid.runs}) == len(grid.runs)


def test_run_ids_change_with_what_decides_the_result_only(tmp_path: Path) -> None:
    """The same grid gives the same ids; editing a method renames its runs and those that start
    from them, and no other."""
    before = {(r.env_id, r.method, r.seed): r.run_id for r in load_grid(write_grid(tmp_path, GRID)).runs}
    again = {(r.env_id, r.method, r.seed): r.run_id for r in load_grid(write_grid(tmp_path, GRID, "copy.yaml")).runs}
    assert again == before
    edited = json.loads(json.dumps(GRID))
    edited["methods"]["dagger"]["params"]["n_rounds"] = 2
    after = {(r.env_id, r.method, r.seed): r.run_id for r in load_grid(write_grid(tmp_path, edited)).runs}
    changed = {key[1] for key in before if before[key] != after[key]}
    assert changed == {"dagger", "finetune"}


def test_runs_to_do_skip_summaries_and_rebuild_a_source_whose_folder_is_gone(tmp_path: Path) -> None:
    grid = load_grid(write_grid(tmp_path, GRID))
    out, runs = tmp_path / "out", tmp_path / "runs"
    out.mkdir()
    assert [run.run_id for run in runs_to_do(grid, out, runs)] == sorted(
        (run.run_id for run in grid.runs),
        key=lambda run_id: (grid.run(run_id).seed, [r.run_id for r in grid.runs].index(run_id)),
    )
    finetune = next(run for run in grid.runs if run.method == "finetune")
    for run in grid.runs:
        if run.run_id != finetune.run_id:
            summary_path(out, run.run_id).write_text("{}")
    # the finetune's source has a summary but no run folder: it is run again first
    assert [run.run_id for run in runs_to_do(grid, out, runs)] == [finetune.needs[0], finetune.run_id]
    listed = list_runs(grid.source, out, runs).splitlines()
    assert f"again  {finetune.needs[0]}" in listed and f"to do  {finetune.run_id}  (from {finetune.needs[0]})" in listed
    assert listed[-1] == f"{len(grid.runs) - 1} of {len(grid.runs)} runs done, 2 to run"
    (runs / finetune.needs[0]).mkdir(parents=True)
    (runs / finetune.needs[0] / "final_model.zip").write_bytes(b"")
    assert [run.run_id for run in runs_to_do(grid, out, runs)] == [finetune.run_id]


def test_a_grid_is_a_file_or_the_bare_name_of_a_shipped_grid(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert load_grid("benchmark-quick").source.endswith("benchmark-quick.yaml")
    for name in ("ppo", "no/such/dir/benchmark.yaml", "benchmark-quik"):
        code, err = run_cli(["benchmark", name, "--out", str(tmp_path / "out")], capsys)
        assert_refused(code, err, f"no benchmark grid {name}: give a YAML file or a grid of configs/")


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (lambda g: g.update(evaluations={}), "unknown key 'evaluations'"),
        (lambda g: g["methods"]["dagger"].update(parms={}), "'parms' for method dagger; did you mean params"),
        (lambda g: g["envs"].append("rn_gym/Reach-v1"), "unknown env 'rn_gym/Reach-v1'"),
        (lambda g: g["methods"]["dagger"].update(algo="a2c"), "unknown algorithm 'a2c'"),
        (lambda g: g["methods"]["finetune"].update(init="gail"), "init of method finetune must name a trained method"),
        (lambda g: g["methods"]["zero"].update(policy="hover"), "unknown policy 'hover'"),
        (lambda g: g["methods"].update({1: {"policy": "zero"}}), "method name 1 must be letters, digits"),
        (
            lambda g: g["methods"]["finetune"].update(init=["dagger"]),
            "init of method finetune must name a trained method of the grid, got ['dagger']",
        ),
        (
            lambda g: g["methods"]["dagger"].update(seeds=[0, -1]),
            "a seed of method dagger must be an integer >= 0, got -1",
        ),
        (lambda g: g.update(seeds=0), "seeds of the grid must be a count >= 1"),
        (
            lambda g: g.update(env_kwargs={"no_such_argument": 3}, methods={"zero": {"policy": "zero"}}),
            "unknown env argument 'no_such_argument' for rn_gym/Inspect-v1",
        ),
        (
            lambda g: g["methods"]["finetune"].update(seeds=[3]),
            "finetune starts from dagger, which has no run on rn_gym/Inspect-v1 with seed 3",
        ),
        (lambda g: g["methods"]["dagger"]["params"].update(n_round=1), "unknown hyperparameter 'n_round' for dagger"),
        (lambda g: g["methods"]["dagger"].update(envs={"rn_gym/PTP-v1": {"seeds": 1}}), "not among the grid's envs"),
        (lambda g: g["methods"]["dagger"].update(init="finetune"), "cycle"),
        (lambda g: g["methods"]["dagger"].update(params="n_rounds: 1"), "params of method dagger must be a mapping"),
        (lambda g: g["methods"]["dagger"].update(envs=["rn_gym/Deploy-v1"]), "envs of method dagger must be a mapping"),
        (lambda g: g["methods"].update(again={"policy": "controllers"}), "is made twice"),
        (
            lambda g: g["methods"]["dagger"].update(algo="sac", params={"n_timesteps": 300, "learning_starts": 0}),
            "init needs a PPO",
        ),
        (
            lambda g: g["methods"]["finetune"]["params"].update(policy_kwargs={"net_arch": {"pi": [32], "vf": [32]}}),
            "method finetune's actor has hidden layers [32], but its init dagger's has [256, 256]",
        ),
        (
            lambda g: g["methods"]["finetune"].update(action_mode="joint_velocity"),
            "acts in action_mode joint_velocity, but its init dagger acts in null_space",
        ),
        (
            lambda g: g["methods"].update(
                sac={
                    "algo": "sac",
                    "demos": "dagger",
                    "params": {"n_timesteps": 300, "learning_starts": 0},
                    "seeds": [0],
                }
            ),
            "but the demos of dagger were recorded on {'action_mode': 'null_space'}",
        ),
    ],
)
def test_a_bad_grid_is_refused_before_any_run(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], change: object, message: str
) -> None:
    grid = json.loads(json.dumps(GRID))
    change(grid)  # type: ignore[operator]
    out = tmp_path / "out"
    code, err = run_cli(["benchmark", write_grid(tmp_path, grid), "--out", str(out)], capsys)
    assert_refused(code, err, message)
    assert not out.exists()


def test_a_grid_that_is_not_yaml_is_refused_with_its_line_and_column(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    grid = tmp_path / "grid.yaml"
    grid.write_text("envs: [rn_gym/Deploy-v1]\nmethods:\n  zero: {policy: zero}\n   ppo: {algo: ppo}\nseeds: 1\n")
    code, err = run_cli(["benchmark", str(grid), "--out", str(tmp_path / "out")], capsys)
    assert_refused(code, err, f"{grid} is not valid YAML at line 4, column 4")
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("name", ["benchmark", "benchmark-quick"])
def test_the_imitation_methods_learn_ptp_from_the_planner_on_its_plan_pool(name: str) -> None:
    """On PTP the imitation methods of the shipped grids learn from ``optimized_ptp`` with the
    options of its plan pool, on the pool's training episodes (so the pool's plans are read, not
    made), and the runs that start from them inherit that expert; on the other tasks they learn
    from the task's expert."""
    grid = load_grid(name)
    imitation = [run for run in grid.runs if run.kind != "policy" and run.config.algo in ("bc", "dagger")]
    assert {run.method for run in imitation} == {"bc", "dagger"}
    for run in imitation:
        if run.env_id == "rn_gym/PTP-v1":
            assert run.config.expert == "optimized_ptp" and run.config.episode_pool > 0
            assert run.config.expert_options == GENERATOR_EXPERT_OPTIONS
        else:
            assert run.config.expert == expert_for(task_of(run.env_id))
    started = [run for run in grid.runs if run.env_id == "rn_gym/PTP-v1" and run.init]
    assert started and all(grid.run(run.init).method == "dagger" for run in started)


def test_the_shipped_agents_are_one_run_per_env_in_their_own_name(tmp_path: Path) -> None:
    """``policy: pretrained`` is each env task's shipped agent, one run named ``pretrained:<task>``."""
    grid = load_grid(write_grid(tmp_path, {**GRID, "methods": {"shipped": {"policy": "pretrained"}}}))
    assert [(run.env_id, run.method, run.policy) for run in grid.runs] == [
        ("rn_gym/Inspect-v1", "pretrained:inspect", "pretrained:inspect"),
        ("rn_gym/Deploy-v1", "pretrained:deploy", "pretrained:deploy"),
    ]
