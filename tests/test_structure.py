"""The package's structure: layers that import one way, public names that stay, one owner per fact.

Read from the source with ``ast`` (every import, lazy ones inside functions included), so the
checks hold for code paths no other test runs.
"""

from __future__ import annotations

import ast
import importlib
import inspect
import subprocess
import sys
from collections import Counter
from pathlib import Path

import pytest

import rn_gym
from rn_gym.baselines import CONTROLLERS, controllers_for, expert_for
from rn_gym.envs import DeployEnv, InspectEnv, PTPEnv, task_of

ROOT = Path(__file__).resolve().parents[1]
PACKAGE_DIRS = {"rn_gym": ROOT / "rn_gym", "rn_gym.baselines": ROOT / "baselines", "rn_gym.agents": ROOT / "agents"}

LAYERS: tuple[tuple[str, ...], ...] = (
    ("rn_gym.validation", "rn_gym.progress", "rn_gym.yaml_text", "rn_gym.files", "rn_gym.flags"),
    ("rn_gym.physics", "rn_gym"),  # the package's __init__ exports physics names and registers the envs
    ("rn_gym.control",),
    ("rn_gym.baselines",),
    ("rn_gym.envs",),
    ("rn_gym.policies",),
    ("rn_gym.evaluation",),
    ("rn_gym.agents",),
    ("rn_gym.cli", "rn_gym.bench"),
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
            for alias in node.names:  # `from rn_gym import bench` imports the module rn_gym.bench
                candidate = f"{node.module}.{alias.name}"
                found.add(candidate if candidate in MODULES else node.module)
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


# ---------------------------------------------------------------------- the rooms of agents/
AGENTS = ROOT / "agents"
MAX_LOOSE_MODULES = 8
MAX_LINES = 450


def is_shim(path: Path) -> bool:
    """A module kept at an old flat path of ``agents/`` for one version (it warns on import)."""
    return path.parent == AGENTS and "warn_moved(__name__" in path.read_text()


SHIMS = sorted(path for path in AGENTS.glob("*.py") if is_shim(path))
ROOMS = sorted({path.parent for path in AGENTS.rglob("*.py")})


def one_letter_apart(a: str, b: str) -> bool:
    """Whether ``b`` is ``a`` with one letter changed, added or removed."""
    if len(a) > len(b):
        a, b = b, a
    if len(a) == len(b):
        return sum(x != y for x, y in zip(a, b, strict=True)) == 1
    return len(b) == len(a) + 1 and any(b[:i] + b[i + 1 :] == a for i in range(len(b)))


def test_the_shims_are_the_old_flat_modules() -> None:
    assert [path.stem for path in SHIMS] == sorted(
        ["config", "run_folder", "train", "expert_start", "curve", "curves", "dataset", "demos", "benchmark_grid",
         "benchmark_run", "benchmark_results", "ray_cluster", "evaluate", "side_by_side", "policy_spec", "enjoy",
         "model_error_comparison"]
    )  # fmt: skip


@pytest.mark.parametrize("room", ROOMS, ids=lambda room: str(room.relative_to(ROOT)))
def test_a_room_has_at_most_eight_loose_modules(room: Path) -> None:
    loose = [path for path in room.glob("*.py") if path.name != "__init__.py" and not is_shim(path)]
    assert len(loose) <= MAX_LOOSE_MODULES, sorted(path.name for path in loose)


@pytest.mark.parametrize("path", sorted(AGENTS.rglob("*.py")), ids=lambda path: str(path.relative_to(ROOT)))
def test_no_module_of_agents_is_over_450_lines(path: Path) -> None:
    assert len(path.read_text().splitlines()) <= MAX_LINES


def test_no_module_of_agents_is_named_a_letter_away_from_another() -> None:
    def name(path: Path) -> str:
        return path.parent.name if path.name == "__init__.py" else path.stem

    ours = {name(path) for path in AGENTS.rglob("*.py") if not is_shim(path)}
    others = {name(path) for path in MODULES.values() if not is_shim(path)}
    close = sorted({tuple(sorted((a, b))) for a in ours for b in others if one_letter_apart(a, b)})
    assert not close


def test_the_letter_check_finds_curve_and_curves() -> None:
    assert one_letter_apart("curve", "curves") and one_letter_apart("curves", "curve")
    assert one_letter_apart("demos", "demo") and not one_letter_apart("train", "training")


def test_the_package_imports_no_old_flat_path() -> None:
    """Only the shims import from where a module was before; the package imports where it is."""
    old = {f"rn_gym.agents.{path.stem}" for path in SHIMS}
    for module, path in MODULES.items():
        if not is_shim(path):
            assert not imported_modules(path) & old, module


@pytest.mark.parametrize("shim", SHIMS, ids=lambda path: path.stem)
def test_an_old_flat_path_warns_and_serves_the_new_names(shim: Path) -> None:
    name = f"rn_gym.agents.{shim.stem}"
    sys.modules.pop(name, None)  # imported afresh, so that it warns again
    with pytest.warns(DeprecationWarning, match=name):
        old = importlib.import_module(name)
    new = importlib.import_module(old.__doc__.split("`")[1])
    public = [name for name in vars(new) if not name.startswith("_")]
    assert public and all(getattr(old, name) is getattr(new, name) for name in public)


@pytest.mark.parametrize(("package", "name"), [("imitation", "train_imitation"), ("benchmark", "read_summaries")])
def test_an_old_module_now_a_room_serves_its_names_with_a_warning(package: str, name: str) -> None:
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
]


@pytest.mark.parametrize("name", ONE_OWNER)
def test_each_fact_is_assigned_once(name: str) -> None:
    assert assignments()[name] == 1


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
    assert defined["run_episode"] == 0
    assert defined["run_policy_episode"] == defined["run_scenario"] == defined["read_state"] == 1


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
