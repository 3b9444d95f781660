"""A benchmark grid: envs x methods x seeds, read from YAML and checked whole before any run starts
(``rn-gym benchmark CONFIG.yaml``; the shipped grids: ``configs/benchmark.yaml``, ``configs/benchmark-quick.yaml``).

The file::

    evaluation: {episodes: 50, seed: 1000000, scenario: random}  # every run's test episodes
    env_kwargs: {}            # episode-defining env arguments of every run (model_error, rates)
    envs: [rn_gym/Inspect-v1, rn_gym/Deploy-v1, rn_gym/PTP-v1]
    seeds: 3                  # each method's seeds (0, 1, 2) unless it gives its own
    methods:
      controllers: {policy: controllers}     # each analytic controller of the env's task
      shipped: {policy: pretrained}          # the env task's shipped agent, pretrained:<task>
      zero: {policy: zero}
      random: {policy: random}
      ppo: {algo: ppo, seeds: 5, params: {n_timesteps: 200000}}
      dagger: {algo: dagger}
      ppo_finetune: {algo: ppo, config: ppo_finetune, init: dagger}
      sac_from_clone: {algo: sac, init: dagger, demos: dagger, action_mode: null_space}

A method is a fixed ``policy`` (``controllers``, ``pretrained``, ``zero``, ``random``, ``pretrained:<name>``),
only evaluated, or an ``algo`` (an RL algorithm of :data:`~rn_gym.agents.algos.ALGOS` or an
imitation method of :data:`~rn_gym.agents.algos.IMITATION`) trained with the hyperparameters of
``configs/<config>.yaml`` (default: the algorithm's), ``params`` overrides, an ``action_mode``,
``init`` (start from that method's run on the same env and seed) and ``demos`` (preload the
Minari dataset that imitation method's run wrote). ``envs: {ENV: {params: ..., seeds: ...,
action_mode: ...}}`` in a method overrides those on one env. A deterministic policy (a controller,
``zero``, a shipped agent) is one run; ``seeds`` is a count (seeds 0..n-1) or a list.

Every run is named by a hash of what decides its result (env, resolved configuration, seed,
evaluation, and the ids of the runs it starts from): editing a method makes new runs, rerunning
the same grid finds the old ones. Every refusal is a ``ValueError`` naming the problem.
"""

from __future__ import annotations

import hashlib
import importlib.util
import json
import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

from rn_gym import ENV_IDS
from rn_gym.agents.training.config import TrainConfig, algo_class, build_config, config_values, run_identity
from rn_gym.baselines import controllers_for
from rn_gym.envs import check_env_kwargs, make_env, task_of
from rn_gym.envs.choices import SCENARIOS, check_choice
from rn_gym.evaluation.episodes import EVALUATION_SEED
from rn_gym.util.yaml_text import load_yaml, parse_yaml
from rn_gym.validation import check_integer, check_keys

GRID_KEYS = ("evaluation", "env_kwargs", "envs", "seeds", "methods")
EVALUATION_KEYS = ("episodes", "seed", "scenario")
METHOD_KEYS = ("policy", "algo", "config", "params", "action_mode", "init", "demos", "seeds", "envs")
ENV_OVERRIDE_KEYS = ("params", "seeds", "action_mode")
FIXED_POLICIES = ("controllers", "pretrained", "zero", "random")
"""The ``policy`` values besides ``pretrained:<name>``; ``controllers`` stands for each analytic
controller of the env's task, run as the method ``controller:<name>``, and ``pretrained`` for the
task's shipped agent, run as the method ``pretrained:<task>`` (in its own action mode)."""
SEEDED_POLICIES = ("random",)
"""The fixed policies whose actions depend on a seed; every other one is one run."""
NAME = re.compile(r"[A-Za-z0-9][-\w]*")


@dataclass(frozen=True)
class Evaluation:
    """The test episodes of every run: ``episodes`` reset with ``seed``, ``seed + 1``, ... in
    ``scenario`` (item 1 of the side-by-side protocol, :mod:`rn_gym.agents.scoring.side_by_side`)."""

    episodes: int = 50
    seed: int = EVALUATION_SEED
    scenario: str = "random"


@dataclass(frozen=True)
class RunSpec:
    """One run of the grid: ``kind`` ``policy`` (evaluated only: ``policy`` is its SPEC), ``rl`` or
    ``imitation`` (trained with ``config``); ``init``, ``demos``: the ids of the runs it starts from."""

    run_id: str
    env_id: str
    method: str
    seed: int
    kind: str
    policy: str | None = None
    config: Any = None  # TrainConfig (rl) or ImitationConfig (imitation)
    init: str | None = None
    demos: str | None = None

    @property
    def needs(self) -> tuple[str, ...]:
        """The runs this one starts from, each once."""
        return tuple(dict.fromkeys(run for run in (self.init, self.demos) if run is not None))

    def describe(self) -> dict[str, Any]:
        """What decides the run's result (its configuration's :func:`run_identity`), as plain data."""
        if self.kind == "policy":
            return {"policy": self.policy}
        return {"config": run_identity(self.config.as_dict()), "init": self.init, "demos": self.demos}


@dataclass(frozen=True)
class Grid:
    """A checked grid: its runs in the order they are listed (env, method, seed)."""

    source: str
    evaluation: Evaluation
    env_kwargs: dict[str, Any]
    envs: tuple[str, ...]
    methods: dict[str, tuple[str, ...]]  # per env, the method names in order (controllers expanded)
    runs: tuple[RunSpec, ...] = field(default=())

    @property
    def config_hash(self) -> str:
        """A digest of the resolved grid: its evaluation and every run id."""
        return _digest({"evaluation": self.evaluation.__dict__, "runs": sorted(run.run_id for run in self.runs)})

    def run(self, run_id: str) -> RunSpec:
        return next(run for run in self.runs if run.run_id == run_id)


def _digest(data: Any) -> str:
    return hashlib.sha256(json.dumps(data, sort_keys=True, default=str).encode()).hexdigest()[:12]


def shipped_grids() -> list[str]:
    """The grid files of ``configs/`` (those with ``methods``), by name."""
    folder = resources.files("rn_gym.configs")
    names = []
    for entry in folder.iterdir():
        if entry.name.endswith(".yaml") and "methods" in (load_yaml(entry.read_text()) or {}):
            names.append(entry.name.removesuffix(".yaml"))
    return sorted(names)


def grid_path(config: str) -> Path:
    """The grid file ``config`` names: a path, or the bare name of a grid of ``configs/``
    (``benchmark``, ``benchmark-quick``)."""
    path = Path(config)
    if path.is_file():
        return path
    if path.name == config and path.stem in shipped_grids():
        return Path(str(resources.files("rn_gym.configs").joinpath(f"{path.stem}.yaml")))
    raise ValueError(f"no benchmark grid {config}: give a YAML file or a grid of configs/, one of {shipped_grids()}")


def _mapping(value: object, where: str) -> dict[str, Any]:
    """``value`` (``None`` for none) as a dict; ``ValueError`` unless a mapping."""
    if value is None:
        return {}
    if not isinstance(value, Mapping):
        raise ValueError(f"{where} must be a mapping, got {value!r}")
    return dict(value)


def _check_keys(value: object, keys: tuple[str, ...], where: str) -> dict[str, Any]:
    value = _mapping(value, where)
    check_keys(value, keys, "key", where)
    return value


def _seeds(value: object, where: str) -> tuple[int, ...]:
    """A count ``n`` as seeds 0..n-1, or a list of distinct seeds, each an integer >= 0."""
    if isinstance(value, int) and not isinstance(value, bool):
        if value < 1:
            raise ValueError(f"seeds of {where} must be a count >= 1 or a list of seeds, got {value}")
        return tuple(range(value))
    if not isinstance(value, list) or not value:
        raise ValueError(f"seeds of {where} must be a count >= 1 or a list of seeds, got {value!r}")
    for seed in value:
        check_integer(seed, f"a seed of {where}", 0)
    if len(set(value)) != len(value):
        raise ValueError(f"seeds of {where} repeat a seed: {value}")
    return tuple(value)


def _evaluation(value: object) -> Evaluation:
    values = _check_keys(value or {}, EVALUATION_KEYS, "evaluation")
    evaluation = Evaluation(**values)
    check_integer(evaluation.episodes, "evaluation episodes")
    check_integer(evaluation.seed, "evaluation seed", 0)
    check_choice(evaluation.scenario, SCENARIOS, "evaluation scenario")
    return evaluation


def _envs(value: object) -> tuple[str, ...]:
    if not isinstance(value, list) or not value:
        raise ValueError(f"envs must be a list of env ids, got {value!r}")
    for env_id in value:
        if env_id not in ENV_IDS:
            raise ValueError(f"unknown env {env_id!r}; the envs are {list(ENV_IDS)}")
    return tuple(dict.fromkeys(value))


def _check_policy_method(name: str, method: dict[str, Any]) -> None:
    policy = method["policy"]
    if not isinstance(policy, str) or not (policy in FIXED_POLICIES or policy.startswith("pretrained:")):
        choices = [*FIXED_POLICIES, "pretrained:<name>"]
        raise ValueError(f"unknown policy {policy!r} of method {name}; give one of {choices}")
    extra = [key for key in method if key not in ("policy", "seeds")]
    if extra:
        raise ValueError(f"method {name} is a fixed policy: {extra[0]!r} applies only to a trained method")


def _check_method(name: str, method: dict[str, Any], methods: Mapping[str, Any], envs: tuple[str, ...]) -> None:
    """The method's own keys: one of policy and algo, known names, sources among the grid's
    trained methods."""
    if not isinstance(name, str) or not NAME.fullmatch(name):  # YAML reads `1:` and `on:` as a number, a bool
        raise ValueError(f"method name {name!r} must be letters, digits, - and _ (quote it in YAML)")
    if ("policy" in method) == ("algo" in method):
        raise ValueError(f"method {name} must give either a policy or an algo")
    if "policy" in method:
        _check_policy_method(name, method)
        return
    algo_class(method["algo"])
    for key in ("init", "demos"):
        source = method.get(key)
        if source is None:
            continue
        if not isinstance(source, str) or source not in methods or "algo" not in methods[source]:
            raise ValueError(f"{key} of method {name} must name a trained method of the grid, got {source!r}")
        if source == name:
            raise ValueError(f"method {name} cannot start from itself")
    from rn_gym.agents.algos import IMITATION

    if method.get("demos") is not None and methods[method["demos"]]["algo"] not in IMITATION:
        raise ValueError(
            f"demos of method {name} must name an imitation method {list(IMITATION)}: its runs write datasets"
        )
    _mapping(method.get("params"), f"params of method {name}")
    for env_id, override in _mapping(method.get("envs"), f"envs of method {name}").items():
        if env_id not in envs:
            raise ValueError(f"method {name} overrides env {env_id!r}, which is not among the grid's envs {list(envs)}")
        _mapping(
            _check_keys(override, ENV_OVERRIDE_KEYS, f"method {name} on {env_id}").get("params"),
            f"params of method {name} on {env_id}",
        )


def _method_order(methods: Mapping[str, dict[str, Any]]) -> list[str]:
    """The method names with every source before the methods that start from it; ``ValueError``
    on a cycle."""
    order: list[str] = []
    visiting: set[str] = set()

    def visit(name: str) -> None:
        if name in order:
            return
        if name in visiting:
            raise ValueError(f"methods start from each other in a cycle through {name}")
        visiting.add(name)
        for key in ("init", "demos"):
            if methods[name].get(key) is not None:
                visit(methods[name][key])
        visiting.discard(name)
        order.append(name)

    for name in methods:
        visit(name)
    return order


def _trained_config(
    name: str, method: dict[str, Any], env_id: str, env_kwargs: dict[str, Any], sources: dict[str, str]
) -> Any:
    """The checked configuration of trained method ``name`` on ``env_id``; ``sources`` holds the
    run ids of its ``init`` and ``demos`` (recorded as ``benchmark:<run id>``, replaced by the run
    folder and its dataset when the run starts)."""
    from rn_gym.agents.algos import IMITATION

    algo = method["algo"]
    override = (method.get("envs") or {}).get(env_id) or {}
    values = config_values(
        method.get("config") or algo, env_id, {**(method.get("params") or {}), **(override.get("params") or {})}
    )
    own = check_env_kwargs(values.get("env_kwargs"), f"env_kwargs of method {name}")
    values["env_kwargs"] = {**own, **env_kwargs}
    mode = override.get("action_mode", method.get("action_mode"))
    if mode is not None:
        values["env_kwargs"]["action_mode"] = mode
    for key, run_id in sources.items():
        values[key] = f"benchmark:{run_id}"
    if algo in IMITATION:
        from rn_gym.agents.imitation.config import build_imitation_config

        return build_imitation_config(algo, env_id, values)
    return build_config(algo, env_id, values)


def _policy_runs(name: str, policy: str, seeds: tuple[int, ...], env_id: str, grid: dict[str, Any]) -> list[RunSpec]:
    """The runs of the fixed-policy method ``name``: one per controller of the env's task for
    ``controllers``, the task's shipped agent for ``pretrained``, one per seed for a seeded
    policy, else one."""
    if policy == "controllers":
        return [
            _spec(env_id, f"controller:{c}", 0, "policy", grid, policy=f"controller:{c}")
            for c in controllers_for(task_of(env_id))
        ]
    if policy == "pretrained":
        shipped = f"pretrained:{task_of(env_id)}"
        return [_spec(env_id, shipped, 0, "policy", grid, policy=shipped)]
    if policy.startswith("pretrained:"):
        from rn_gym.agents.scoring.resolver import resolve_policy

        resolve_policy(policy, env_id)  # a shipped agent of another env is refused here
    return [
        _spec(env_id, name, seed, "policy", grid, policy=policy)
        for seed in (seeds if policy in SEEDED_POLICIES else (0,))
    ]


def _sources_of(
    name: str, method: dict[str, Any], env_id: str, seed: int, built: dict[tuple[str, str, int], RunSpec]
) -> dict[str, RunSpec]:
    """The runs the ``init`` and ``demos`` of method ``name``'s run with ``seed`` name."""
    sources = {}
    for key in ("init", "demos"):
        source = method.get(key)
        if source is None:
            continue
        if (env_id, source, seed) not in built:
            raise ValueError(f"method {name} starts from {source}, which has no run on {env_id} with seed {seed}")
        sources[key] = built[(env_id, source, seed)]
    return sources


def _actor_layers(config: Any) -> Any:
    """The hidden layers of the actor of a PPO, BC or DAgger run: its ``policy_kwargs``'
    ``net_arch`` (a list, or its ``pi``), SB3's ``[64, 64]`` when it gives none."""
    kwargs = config.policy_kwargs if hasattr(config, "policy_kwargs") else config.algo_kwargs.get("policy_kwargs")
    arch = (kwargs or {}).get("net_arch") or [64, 64]
    return list(arch.get("pi") or []) if isinstance(arch, Mapping) else list(arch)


def _check_sources(name: str, config: Any, sources: Mapping[str, RunSpec]) -> None:
    """What the run would refuse only once its sources had trained: an ``init`` that is no PPO
    policy, acts in another action mode or, for a PPO run (which copies the actor), has other
    hidden layers; ``demos`` recorded on an env made otherwise."""
    from stable_baselines3 import PPO

    from rn_gym.envs import action_mode_of

    init, demos = sources.get("init"), sources.get("demos")
    if init is not None:
        if not issubclass(algo_class(init.config.algo), PPO):
            raise ValueError(
                f"method {name} starts from {init.method}, a {init.config.algo} run: init needs a PPO, BC or DAgger one"
            )
        theirs, ours = action_mode_of(init.config.env_kwargs), action_mode_of(config.env_kwargs)
        if theirs != ours:
            raise ValueError(f"method {name} acts in action_mode {ours}, but its init {init.method} acts in {theirs}")
        if issubclass(algo_class(config.algo), PPO) and _actor_layers(init.config) != _actor_layers(config):
            raise ValueError(
                f"method {name}'s actor has hidden layers {_actor_layers(config)}, but its init {init.method}'s has "
                f"{_actor_layers(init.config)}: give policy_kwargs the same net_arch"
            )
    if demos is not None and demos.config.env_kwargs != config.env_kwargs:
        raise ValueError(
            f"method {name} runs on env_kwargs {config.env_kwargs}, but the demos of {demos.method} were "
            f"recorded on {demos.config.env_kwargs}"
        )


def _runs_of(
    name: str, method: dict[str, Any], env_id: str, grid: dict[str, Any], built: dict[tuple[str, str, int], RunSpec]
) -> list[RunSpec]:
    """The runs of method ``name`` on ``env_id``, one per seed (``built`` holds those of the
    methods before it)."""
    override = (method.get("envs") or {}).get(env_id) or {}
    seeds = _seeds(override.get("seeds", method.get("seeds", grid.get("seeds", 3))), f"method {name}")
    if "policy" in method:
        return _policy_runs(name, method["policy"], seeds, env_id, grid)
    runs = []
    for seed in seeds:
        sources = _sources_of(name, method, env_id, seed, built)
        ids = {key: run.run_id for key, run in sources.items()}
        try:
            config = _trained_config(name, method, env_id, grid["env_kwargs"], ids)
            _check_sources(name, config, sources)
        except ValueError as exc:
            raise ValueError(f"method {name} on {env_id}: {exc}") from exc
        kind = "rl" if isinstance(config, TrainConfig) else "imitation"
        runs.append(_spec(env_id, name, seed, kind, grid, config=config, **ids))
    return runs


def _spec(env_id: str, method: str, seed: int, kind: str, grid: dict[str, Any], **fields: Any) -> RunSpec:
    draft = RunSpec("", env_id, method, seed, kind, **fields)
    digest = _digest(
        {
            "env_id": env_id,
            "seed": seed,
            "evaluation": grid["evaluation"].__dict__,
            "env_kwargs": grid["env_kwargs"],
            **draft.describe(),
        }
    )
    label = method.removeprefix("controller:").replace(":", "-")  # a file name: pretrained-ptp
    return RunSpec(f"{env_id.split('/')[-1]}_{label}_seed{seed}_{digest}", env_id, method, seed, kind, **fields)


def _check_unique(runs: list[RunSpec]) -> None:
    """``ValueError`` when two methods make the same run (``policy: controllers`` twice, say)."""
    seen: dict[str, str] = {}
    for run in runs:
        if run.run_id in seen:
            raise ValueError(f"run {run.run_id} is made twice, by {seen[run.run_id]} and {run.method}: drop one")
        seen[run.run_id] = run.method


def load_grid(config: str) -> Grid:
    """The checked grid of the YAML file ``config`` (a path or a grid of ``configs/``)."""
    path = grid_path(config)
    raw = parse_yaml(path.read_text(), str(path))
    grid = _check_keys(raw, GRID_KEYS, str(path))
    for key in ("envs", "methods"):
        if key not in grid:
            raise ValueError(f"{path} gives no {key}")
    grid["evaluation"] = _evaluation(grid.get("evaluation"))
    grid["env_kwargs"] = check_env_kwargs(grid.get("env_kwargs"), "env_kwargs")
    envs = _envs(grid["envs"])
    for env_id in envs:  # the fixed policies' runs would meet a bad argument only when they start
        make_env(env_id, grid["env_kwargs"]).close()
    methods = grid["methods"]
    if not isinstance(methods, Mapping) or not methods:
        raise ValueError(f"methods of {path} must be a mapping of method names to methods")
    methods = {name: _check_keys(method, METHOD_KEYS, f"method {name}") for name, method in methods.items()}
    for name, method in methods.items():
        _check_method(name, method, methods, envs)
    _seeds(grid.get("seeds", 3), "the grid")
    built: dict[tuple[str, str, int], RunSpec] = {}
    by_method: dict[tuple[str, str], list[RunSpec]] = {}
    for name in _method_order(methods):
        for env_id in envs:
            by_method[(env_id, name)] = _runs_of(name, methods[name], env_id, grid, built)
            built.update({(env_id, name, run.seed): run for run in by_method[(env_id, name)]})
    runs = [run for env_id in envs for name in methods for run in by_method[(env_id, name)]]
    _check_unique(runs)
    if any(method.get("demos") for method in methods.values()) and importlib.util.find_spec("minari") is None:
        raise ValueError("demos need Minari: pip install 'rn-gym[benchmark]'")
    listed = {env_id: tuple(dict.fromkeys(run.method for run in runs if run.env_id == env_id)) for env_id in envs}
    return Grid(str(path), grid["evaluation"], grid["env_kwargs"], envs, listed, tuple(runs))
