"""The package's structure: layers that import one way, public names that stay, one owner per fact.

Read from the source with ``ast`` (every import, lazy ones inside functions included), so the
checks hold for code paths no other test runs.
"""

from __future__ import annotations

import argparse
import ast
import importlib
import inspect
import subprocess
import sys
from collections import Counter
from pathlib import Path

import pytest

import rn_gym
import rn_gym.agents
from rn_gym.baselines import CONTROLLERS, controllers_for, expert_for
from rn_gym.cli import DEPRECATED_COMMANDS, build_parser
from rn_gym.envs import DeployEnv, InspectEnv, PTPEnv, task_of
from rn_gym.envs.choices import CAMERAS
from rn_gym.evaluation.episodes import EVALUATION_SEED, TRAINING_POOL_SEED, VALIDATION_SEED
from rn_gym.util.deprecated import MOVED_MODULES

ROOT = Path(__file__).resolve().parents[1]
PACKAGE_DIRS = {"rn_gym": ROOT / "rn_gym", "rn_gym.baselines": ROOT / "baselines", "rn_gym.agents": ROOT / "agents"}

LAYERS: tuple[tuple[str, ...], ...] = (
    ("rn_gym.validation", "rn_gym.util"),
    ("rn_gym.physics", "rn_gym"),  # the package's __init__ exports physics names and registers the envs
    ("rn_gym.control",),
    ("rn_gym.control.planning",),  # joint paths and the PTP planner, on the reaction null space
    ("rn_gym.baselines",),
    ("rn_gym.envs",),
    ("rn_gym.policies",),
    ("rn_gym.evaluation",),
    ("rn_gym.agents",),
    ("rn_gym.cli",),
)
"""From the bottom: a module may import only from its own layer or below."""


def module_files() -> dict[str, Path]:
    """Every module of the installed package, by dotted name (the package-dir mapping applied)."""
    modules = {}
    for package, folder in PACKAGE_DIRS.items():
        for path in folder.rglob("*.py"):
            parts = list(path.relative_to(folder).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts = parts[:-1]
            name = ".".join([package, *parts])
            if name.startswith("rn_gym.baselines") or name.startswith("rn_gym.agents") or package == "rn_gym":
                modules.setdefault(name, path)
    return modules


MODULES = module_files()


def layer_of(module: str) -> int:
    """The layer of ``module``: that of the longest prefix listed in LAYERS."""
    best, best_len = None, -1
    for index, prefixes in enumerate(LAYERS):
        for prefix in prefixes:
            if (module == prefix or module.startswith(prefix + ".")) and len(prefix) > best_len:
                best, best_len = index, len(prefix)
    assert best is not None, f"{module} is in no layer"
    return best


def imported_modules(path: Path) -> set[str]:
    """The rn_gym modules ``path`` imports anywhere in its body."""
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            found |= {alias.name for alias in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            for alias in node.names:  # `from rn_gym import cli` imports the module rn_gym.cli
                candidate = f"{node.module}.{alias.name}"
                found.add(candidate if candidate in MODULES or candidate in MOVED_MODULES else node.module)
    return {name for name in found if name == "rn_gym" or name.startswith("rn_gym.")}


def test_every_module_is_in_a_layer() -> None:
    assert len(MODULES) > 40
    for module in MODULES:
        layer_of(module)


@pytest.mark.parametrize("module", sorted(MODULES))
def test_no_module_imports_from_a_layer_above_its_own(module: str) -> None:
    own = layer_of(module)
    above = sorted(name for name in imported_modules(MODULES[module]) if layer_of(name) > own)
    assert not above, f"{module} (layer {own}) imports {above} from above"


def test_the_import_check_catches_an_upward_import(tmp_path: Path) -> None:
    """The checker itself: a physics module importing an env, lazily, is found."""
    bad = tmp_path / "bad.py"
    bad.write_text("def f():\n    from rn_gym.envs.space_robot_env import SpaceRobotEnv\n    return SpaceRobotEnv\n")
    assert any(layer_of(name) > layer_of("rn_gym.physics.model") for name in imported_modules(bad))


def test_registration_imports_no_env_module() -> None:
    assert not any(name.startswith("rn_gym.envs") for name in imported_modules(MODULES["rn_gym"]))
    code = "import sys, rn_gym; print(sorted(m for m in sys.modules if m.startswith('rn_gym.envs')))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"


PUBLIC_NAMES = [
    ("rn_gym", "SpaceRobotModel"),
    ("rn_gym", "FreeFloatingSimulator"),
    ("rn_gym", "DEFAULT_ROBOT"),
    ("rn_gym", "RobotParams"),
    ("rn_gym", "ENV_IDS"),
    ("rn_gym", "__version__"),
    ("rn_gym.baselines", "CONTROLLERS"),
    ("rn_gym.baselines", "ControlInput"),
    ("rn_gym.baselines", "Controller"),
    ("rn_gym.policies", "ControllerPolicy"),
    ("rn_gym.envs", "InspectEnv"),
    ("rn_gym.envs", "DeployEnv"),
    ("rn_gym.envs", "PTPEnv"),
    ("rn_gym.envs", "SpaceRobotEnv"),
    ("rn_gym.evaluation.episodes", "evaluate"),
    ("rn_gym.evaluation.episodes", "EVALUATION_SEED"),
    ("rn_gym.physics.model", "SpaceRobotModel"),
    ("rn_gym.physics.params", "DEFAULT_ROBOT"),
    ("rn_gym.physics.simulator", "FreeFloatingSimulator"),
    ("rn_gym.control.reaction_null_space", "reaction_null_space_projector"),
    ("rn_gym.agents.training.train", "train"),
    ("rn_gym.agents.pretrained", "load_pretrained"),
    ("rn_gym.cli", "main"),
]


@pytest.mark.parametrize(("module", "name"), PUBLIC_NAMES)
def test_public_names_resolve(module: str, name: str) -> None:
    assert getattr(importlib.import_module(module), name) is not None


def test_readme_imports_resolve() -> None:
    """Every ``from rn_gym... import ...`` the README shows works."""
    text = (ROOT / "README.md").read_text()
    statements = [line.strip() for line in text.splitlines() if line.strip().startswith("from rn_gym")]
    assert statements
    for statement in statements:
        exec(statement.split("#")[0], {})


# ---------------------------------------------------------------------- folders, names, old paths
MAX_LOOSE_MODULES = 8
MAX_LINES = 450
FOLDERS = sorted({path.parent for path in MODULES.values()})
"""Every folder of the package (``rn_gym/``, ``agents/``, ``baselines/`` and their subpackages)."""


def folder_id(folder: Path) -> str:
    return str(folder.relative_to(ROOT))


def loose_modules(folder: Path) -> list[Path]:
    return sorted(path for path in folder.glob("*.py") if path.name != "__init__.py")


@pytest.mark.parametrize("folder", FOLDERS, ids=folder_id)
def test_a_folder_has_at_most_eight_loose_modules(folder: Path) -> None:
    assert len(loose_modules(folder)) <= MAX_LOOSE_MODULES, [path.name for path in loose_modules(folder)]


@pytest.mark.parametrize("path", sorted(set(MODULES.values())), ids=lambda path: str(path.relative_to(ROOT)))
def test_no_module_is_over_450_lines(path: Path) -> None:
    assert len(path.read_text().splitlines()) <= MAX_LINES


def one_letter_apart(a: str, b: str) -> bool:
    """Whether ``b`` is ``a`` with one letter changed, added or removed."""
    if len(a) > len(b):
        a, b = b, a
    if len(a) == len(b):
        return sum(x != y for x, y in zip(a, b, strict=True)) == 1
    return len(b) == len(a) + 1 and any(b[:i] + b[i + 1 :] == a for i in range(len(b)))


def test_no_two_modules_are_named_a_letter_apart() -> None:
    names = {module.rsplit(".", 1)[-1] for module in MODULES}
    close = sorted({tuple(sorted((a, b))) for a in names for b in names if one_letter_apart(a, b)})
    assert close == []


def test_the_letter_check_finds_curve_and_curves() -> None:
    assert one_letter_apart("curve", "curves") and one_letter_apart("curves", "curve")
    assert one_letter_apart("demos", "demo") and not one_letter_apart("train", "training")


def command_names() -> list[str]:
    """The commands of ``rn-gym``, in the order ``--help`` lists them (not their old names)."""
    (commands,) = [a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction)]
    return [action.dest for action in commands._choices_actions]


def test_no_command_name_is_the_start_of_another() -> None:
    names = command_names()
    assert len(names) > 10
    assert not [(a, b) for a in names for b in names if a != b and b.startswith(a)]
    assert not set(DEPRECATED_COMMANDS) & set(names)


def test_every_package_is_listed_for_the_wheel() -> None:
    """``pyproject.toml`` lists the packages (the package-dir mapping needs it): a folder missed
    there installs from a checkout and is missing from a wheel."""
    import tomllib

    listed = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]["packages"]
    packages = {module for module, path in MODULES.items() if path.name == "__init__.py"}
    assert packages <= set(listed), sorted(packages - set(listed))


TESTS = ROOT / "tests"
REPOSITORY_WIDE_TESTS = ["test_docs.py", "test_mutations.py", "test_readme.py", "test_structure.py"]
"""The tests of the repository as a whole, on top of ``tests/``; every other sits in a room."""


def test_the_tests_mirror_the_packages() -> None:
    """``tests/envs/`` holds the tests of ``rn_gym.envs``, ``tests/agents/benchmark/`` those of
    ``rn_gym.agents.benchmark``, and so on: each folder of ``tests/`` is named after a package."""
    rooms = sorted(path.parent.relative_to(TESTS) for path in TESTS.rglob("test_*.py") if path.parent != TESTS)
    assert rooms and all(".".join(("rn_gym", *room.parts)) in MODULES for room in rooms), rooms
    assert all((TESTS / room / "__init__.py").is_file() for room in rooms)
    assert sorted(path.name for path in TESTS.glob("test_*.py")) == REPOSITORY_WIDE_TESTS


OLD_PATHS = {
    **{
        f"rn_gym.agents.{old}": f"rn_gym.agents.{new}"
        for old, new in {
            "config": "training.config",
            "run_folder": "training.run_folder",
            "train": "training.train",
            "expert_start": "training.expert_start",
            "curve": "training.learning_curve",
            "curves": "training.curve_figure",
            "dataset": "datasets.aggregate",
            "demos": "datasets.minari_demos",
            "benchmark_grid": "benchmark.grid",
            "benchmark_run": "benchmark.run",
            "benchmark_results": "benchmark.results",
            "ray_cluster": "benchmark.ray_cluster",
            "evaluate": "scoring.evaluate",
            "side_by_side": "scoring.side_by_side",
            "policy_spec": "scoring.resolver",
            "enjoy": "scoring.enjoy",
            "model_error_comparison": "scoring.model_error_comparison",
        }.items()
    },
    **{
        f"rn_gym.control.{name}": f"rn_gym.control.planning.{name}"
        for name in ("joint_paths", "path_optimization", "path_reaction", "plan_cache", "ptp_planner")
    },
    **{f"rn_gym.envs.{name}": f"rn_gym.envs.paper_tasks.{name}" for name in ("task", "inspect", "deploy", "ptp")},
    "rn_gym.bench": "rn_gym.cli.speed",
    **{f"rn_gym.{name}": f"rn_gym.util.{name}" for name in ("files", "flags", "progress", "startup", "yaml_text")},
}
"""The modules that moved, from their old paths: served one version by :mod:`rn_gym.util.deprecated`."""


def test_the_old_paths_served_are_the_modules_that_moved_and_no_file_is_left_there() -> None:
    assert MOVED_MODULES == OLD_PATHS
    assert not set(OLD_PATHS) & set(MODULES)
    assert set(OLD_PATHS.values()) <= set(MODULES)


def test_the_package_imports_no_old_path() -> None:
    """Only users' code imports from where a module was before; the package imports where it is."""
    for module, path in MODULES.items():
        assert not imported_modules(path) & set(OLD_PATHS), module


@pytest.mark.parametrize(("old", "new"), sorted(OLD_PATHS.items()))
def test_an_old_path_warns_and_serves_the_new_names(old: str, new: str) -> None:
    sys.modules.pop(old, None)  # imported afresh, so that it warns again
    with pytest.warns(DeprecationWarning, match=f"{old} moved to {new}"):
        module = importlib.import_module(old)
    moved = importlib.import_module(new)
    public = [name for name in vars(moved) if not name.startswith("_")]
    assert public and all(getattr(module, name) is getattr(moved, name) for name in public)
    private = [name for name in vars(moved) if name.startswith("_") and not name.startswith("__")]
    assert all(getattr(module, name) is getattr(moved, name) for name in private)


def test_an_old_path_serves_the_forms_of_import_a_user_writes() -> None:
    for name in ("rn_gym.agents.train", "rn_gym.control.ptp_planner"):  # as in a fresh process
        sys.modules.pop(name, None)
        package, _, child = name.rpartition(".")
        vars(sys.modules[package]).pop(child, None)
    with pytest.warns(DeprecationWarning):
        from rn_gym.agents.train import train  # type: ignore[import-not-found]
    with pytest.warns(DeprecationWarning):
        from rn_gym.control import ptp_planner  # type: ignore[attr-defined]
    assert train is importlib.import_module("rn_gym.agents.training.train").train
    assert ptp_planner.PTPPlanner is importlib.import_module("rn_gym.control.planning.ptp_planner").PTPPlanner
    with pytest.raises(ModuleNotFoundError):
        importlib.import_module("rn_gym.agents.no_such_module")


@pytest.mark.parametrize(
    ("package", "name"),
    [
        ("imitation", "train_imitation"),
        ("benchmark", "read_summaries"),
        ("training.config", "action_mode_of"),
        ("training.config", "parse_env_kwargs"),
    ],
)
def test_the_names_a_module_had_are_served_with_a_warning(package: str, name: str) -> None:
    room = importlib.import_module(f"rn_gym.agents.{package}")
    with pytest.warns(DeprecationWarning, match=name):
        assert callable(getattr(room, name))
    with pytest.raises(AttributeError):
        room.no_such_name  # noqa: B018


# ---------------------------------------------------------------------- one owner per fact
def assignments() -> Counter[str]:
    """How many times each name is assigned anywhere in the package (targets of = and :=)."""
    counts: Counter[str] = Counter()
    for path in set(MODULES.values()):
        for node in ast.walk(ast.parse(path.read_text())):
            targets = (
                node.targets
                if isinstance(node, ast.Assign)
                else [node.target]
                if isinstance(node, ast.AnnAssign | ast.NamedExpr)
                else []
            )
            counts.update(t.id for t in targets if isinstance(t, ast.Name))
    return counts


ONE_OWNER = [
    "ARM_JOINTS",
    "WRIST_JOINTS",
    "SUCCESS_ERROR_DEG",
    "ATTITUDE_TOLERANCE_DEG",
    "REACTIONLESS_PEAK_DEG",
    "BOUNDS",
    "CONTROLLERS",
    "ALGOS",
    "ENV_IDS",
    "EVALUATION_SEED",
    "INSPECTION_SPLIT",
    "FOLD_SPLIT",
    "LOG_STD_BOUNDS",
    "ACTION_MODES",
    "SCENARIOS",
    "METRICS",
    "SUMMARY",
    "CAMERAS",
    "INIT_ENV_STEPS",
    "VALIDATION_SEED",
    "TRAINING_POOL_SEED",
    "TEST_SEED",
    "TRAINING_SEED",
    "EVAL_SEED_OFFSET",
    "BOOTSTRAP_SEED",
    "SEED_HIGH",
]


@pytest.mark.parametrize("name", ONE_OWNER)
def test_each_fact_is_assigned_once(name: str) -> None:
    assert assignments()[name] == 1


def constants(value: object) -> list[Path]:
    """The modules where ``value`` is written as a constant (docstrings are other constants)."""
    return sorted(
        path
        for path in set(MODULES.values())
        for node in ast.walk(ast.parse(path.read_text()))
        if isinstance(node, ast.Constant) and type(node.value) is type(value) and node.value == value
    )


@pytest.mark.parametrize(
    ("value", "owner"),
    [
        (EVALUATION_SEED, "rn_gym/evaluation/episodes.py"),
        (VALIDATION_SEED, "rn_gym/evaluation/episodes.py"),
        (TRAINING_POOL_SEED, "rn_gym/evaluation/episodes.py"),
        ("init_env_steps", "agents/training/run_folder.py"),
    ],
)
def test_a_seed_or_a_record_key_is_written_once(value: object, owner: str) -> None:
    """The seeds of the test, validation and training episodes, and the key of the env steps an
    --init run started with, are written where they are defined and read by name elsewhere."""
    assert constants(value) == [ROOT / owner]


def annotations_of(tree: ast.AST) -> set[int]:
    """The ids of the nodes inside a type annotation (``Literal["a", "b"]`` spells out a type)."""
    inside = set()
    for node in ast.walk(tree):
        for annotation in (
            [node.annotation] if isinstance(node, ast.arg | ast.AnnAssign) and node.annotation else []
        ) + ([node.returns] if isinstance(node, ast.FunctionDef) and node.returns else []):
            inside |= {id(sub) for sub in ast.walk(annotation)}
    return inside


def test_the_cameras_are_listed_once() -> None:
    """CAMERAS is the list; elsewhere a camera is named one at a time (a type annotation aside)."""
    lists = []
    for path in set(MODULES.values()):
        tree = ast.parse(path.read_text())
        typed = annotations_of(tree)
        for node in ast.walk(tree):
            if isinstance(node, ast.Tuple | ast.List | ast.Set) and id(node) not in typed:
                strings = {e.value for e in node.elts if isinstance(e, ast.Constant)}
                if set(CAMERAS) <= strings:
                    lists.append(path)
    assert lists == [ROOT / "rn_gym/envs/choices.py"]


def test_one_close_name_suggester_and_one_key_checker() -> None:
    """A misspelt name or key, of an RL run, an imitation run, a grid, an env or the command line,
    is refused by ``rn_gym.validation`` (``unknown_name``, ``check_keys``), the one user of difflib."""
    users = sorted(module for module, path in MODULES.items() if "difflib" in imported_names(path))
    assert users == ["rn_gym.validation"]
    defined: Counter[str] = Counter()
    for path in set(MODULES.values()):
        defined.update(node.name for node in ast.walk(ast.parse(path.read_text())) if isinstance(node, ast.FunctionDef))
    assert defined["unknown_name"] == defined["check_keys"] == 1


def imported_names(path: Path) -> set[str]:
    """Every module ``path`` imports, rn_gym's or not."""
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            found |= {alias.name for alias in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module:
            found.add(node.module)
    return found


def test_every_model_is_saved_whole_by_the_run_folder() -> None:
    """No module calls an SB3 ``save`` itself: a model, its replay buffer included, goes through
    ``run_folder.save_model`` (``write_whole(path, model.save)``), so that a crash leaves the old
    file or none. The other ``.save(`` calls are the imitation dataset's and the plan generator's
    own, each written whole too."""
    calls = sorted(
        (str(path.relative_to(ROOT)), ast.unparse(node.func))
        for path in set(MODULES.values())
        for node in ast.walk(ast.parse(path.read_text()))
        if isinstance(node, ast.Call)
        and isinstance(node.func, ast.Attribute)
        and node.func.attr in {"save", "save_replay_buffer", "save_policy"}
    )
    assert calls == [
        ("agents/imitation/rounds.py", "self.data.save"),
        ("agents/plan_generator/study.py", "generator.save"),
    ]


def literal_collections() -> list[tuple[Path, set[str]]]:
    """The string constants of every literal tuple, list, set and dict keys in the package."""
    found = []
    for path in set(MODULES.values()):
        for node in ast.walk(ast.parse(path.read_text())):
            items = (
                node.keys
                if isinstance(node, ast.Dict)
                else node.elts
                if isinstance(node, ast.Tuple | ast.List | ast.Set)
                else []
            )
            strings = {i.value for i in items if isinstance(i, ast.Constant) and isinstance(i.value, str)}
            if strings:
                found.append((path, strings))
    return found


def test_no_list_of_algorithms_or_of_a_tasks_controllers_is_written_out() -> None:
    """The algorithms are listed once (ALGOS), and no code lists two controllers together."""
    algorithm_lists = [path for path, strings in literal_collections() if {"ppo", "sac", "td3"} <= strings]
    assert len(algorithm_lists) == 1, algorithm_lists
    controller_lists = [
        (path, strings & set(CONTROLLERS))
        for path, strings in literal_collections()
        if len(strings & set(CONTROLLERS)) >= 2
    ]
    assert not controller_lists


def test_joint_sets_are_not_written_out_twice() -> None:
    literals = []
    for path in set(MODULES.values()):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Tuple) and all(isinstance(e, ast.Constant) for e in node.elts):
                values = tuple(e.value for e in node.elts)
                if values in {(0, 1, 2, 3), (4, 5, 6)}:
                    literals.append(path.name)
    assert sorted(literals) == ["params.py", "params.py"]


def test_one_episode_loop_per_purpose_and_one_state_reader() -> None:
    defined: Counter[str] = Counter()
    for path in set(MODULES.values()):
        defined.update(node.name for node in ast.walk(ast.parse(path.read_text())) if isinstance(node, ast.FunctionDef))
    assert defined["run_episode"] == defined["record_episode"] == defined["_episode_frames"] == 0
    assert defined["rollout"] == defined["run_scenario"] == defined["read_state"] == 1


STEPPING_ALLOWED = {
    ("rn_gym.evaluation.rollout", "rollout"): "the one rollout: a policy stepped through an env",
    ("rn_gym.evaluation.paper.scenario_runner", "run_scenario"): "steps the simulator, not an env",
}
"""The functions that may step in a loop, each with why."""
STEPPING_MODULES = {"rn_gym.bench": "its benches time stepping itself, the env's and the simulator's"}
"""The modules whose every function may step in a loop, each with why."""
NOT_ENVS = {"optimizer", "schedule"}
"""Receivers of ``.step()`` that are no env: torch's optimisers and learning-rate schedules."""
LOOPS = (ast.For, ast.AsyncFor, ast.While, ast.ListComp, ast.SetComp, ast.DictComp, ast.GeneratorExp)


def steps_an_env(node: ast.AST) -> bool:
    """Whether ``node`` is a call ``x.step(...)`` with ``x`` not one of :data:`NOT_ENVS`."""
    return (
        isinstance(node, ast.Call)
        and isinstance(node.func, ast.Attribute)
        and node.func.attr == "step"
        and ast.unparse(node.func.value).split(".")[-1] not in NOT_ENVS
    )


def stepping_loops(source: str) -> set[str]:
    """The functions of ``source`` (``<module>``: its top level) that call ``.step(...)`` on an env
    inside a loop of their own: a ``for``, a ``while`` or a comprehension."""
    found: set[str] = set()

    def visit(node: ast.AST, function: str, in_loop: bool) -> None:
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
            function, in_loop = node.name, False
        elif isinstance(node, LOOPS):
            in_loop = True
        elif in_loop and steps_an_env(node):
            found.add(function)
        for child in ast.iter_child_nodes(node):
            visit(child, function, in_loop)

    visit(ast.parse(source), "<module>", False)
    return found


def test_only_the_rollout_steps_an_env_in_a_loop() -> None:
    stepping = {
        (module, function)
        for module, path in MODULES.items()
        if module not in STEPPING_MODULES
        for function in stepping_loops(path.read_text())
    }
    assert stepping == set(STEPPING_ALLOWED)


@pytest.mark.parametrize(
    ("snippet", "found"),
    [
        ("def f(env, policy):\n    obs, _ = env.reset()\n    for _ in range(9):\n        obs, *_ = env.step(obs)", "f"),
        ("class A:\n    def g(self):\n        while True:\n            self.env.step(0)\n", "g"),
        ("def h(env, actions):\n    return [env.step(a) for a in actions]\n", "h"),
        ("for a in range(3):\n    env.step(a)\n", "<module>"),
    ],
)
def test_the_stepping_check_catches_a_new_episode_loop(snippet: str, found: str) -> None:
    assert stepping_loops(snippet) == {found}


@pytest.mark.parametrize(
    "snippet",
    [
        "def h(optimizer):\n    for _ in range(3):\n        optimizer.step()\n",
        "def once(env):\n    return env.step(0)\n",
        "def k(env):\n    for _ in range(3):\n        def once():\n            return env.step(0)\n",
    ],
)
def test_the_stepping_check_passes_an_optimiser_and_a_single_step(snippet: str) -> None:
    """A function defined in a loop steps once per call: only its own loops count."""
    assert not stepping_loops(snippet)


def test_each_env_has_controllers_of_its_task_and_one_expert() -> None:
    for env_id in rn_gym.ENV_IDS:
        names = controllers_for(task_of(env_id))
        assert names and all(CONTROLLERS[n].task == task_of(env_id) for n in names)
        assert [n for n in names if CONTROLLERS[n].expert] == [expert_for(task_of(env_id))]
    assert {cls.task for cls in CONTROLLERS.values()} == {task_of(env_id) for env_id in rn_gym.ENV_IDS}


# ---------------------------------------------------------------------- env docstrings
def argument_table(env_class: type) -> list[tuple[str, object]]:
    """(name, default) of each row of the docstring's ``## Arguments`` table."""
    section = env_class.__doc__.split("## Arguments", 1)[1].split("## ", 1)[0]
    rows = [line.strip() for line in section.splitlines() if line.strip().startswith("| `")]
    table = []
    for row in rows:
        name, default = (cell.strip().strip("`") for cell in row.strip("|").split("|")[:2])
        table.append((name, ast.literal_eval(default)))
    return table


@pytest.mark.parametrize("env_class", [InspectEnv, DeployEnv, PTPEnv])
def test_docstring_argument_table_matches_the_constructor(env_class: type) -> None:
    signature = inspect.signature(env_class.__init__)
    expected = [(name, p.default) for name, p in signature.parameters.items() if name != "self"]
    assert argument_table(env_class) == expected


@pytest.mark.parametrize("env_class", [InspectEnv, DeployEnv, PTPEnv])
def test_docstring_has_the_mujoco_v5_sections(env_class: type) -> None:
    sections = [
        "Description",
        "Action Space",
        "Observation Space",
        "Rewards",
        "Starting State",
        "Episode End",
        "Arguments",
        "Version History",
    ]
    positions = [env_class.__doc__.index(f"## {s}") for s in sections]
    assert positions == sorted(positions)
