"""The paper's studies and the planner's: ``rn-gym analyze``, ``reproduce``, ``model-error`` and
``ptp-study``."""

from __future__ import annotations

import argparse
from typing import Any

from rn_gym.cli.options import (
    POLICY_SPECS,
    TEST_SEED,
    Subparsers,
    add_count_and_seed,
    add_out,
    add_policy,
    add_yaml,
    command,
    parse_env_kwargs,
    refusing,
)
from rn_gym.evaluation.episodes import TRAINING_POOL_SEED
from rn_gym.util import flags
from rn_gym.validation import UsageError


def _analyze(args: argparse.Namespace) -> None:
    from rn_gym.evaluation.paper.analysis import run

    run(args.out)


def add_analyze(sub: Subparsers) -> None:
    analyze = command(sub, "analyze", "reaction analysis of the paper's Figs. 3 and 4", _analyze)
    add_out(analyze, "out/analysis")


def _reproduce(args: argparse.Namespace) -> None:
    from rn_gym.evaluation.paper.reproduce import run

    run(args.out)


def add_reproduce(sub: Subparsers) -> None:
    reproduce = command(sub, "reproduce", "run the paper's three scenarios and redraw its figures", _reproduce)
    add_out(reproduce, "out/reproduce")


def _model_error(args: argparse.Namespace) -> None:
    """The study or, with ``--compare``, the comparison, each with its own number of episodes and
    first seed unless the flags give them."""
    from rn_gym.util.files import write_report

    given = {key: value for key, value in (("n_episodes", args.episodes), ("seed", args.seed)) if value is not None}
    if args.compare:
        from rn_gym.agents.scoring.model_error_comparison import compare_under_model_error, comparison_table

        rows = compare_under_model_error(args.model_error, **given)
        table, name = comparison_table(rows), "model_error_comparison"
    else:
        from rn_gym.agents.scoring.model_error_comparison import markdown_table, model_error_study

        rows = model_error_study(args.model_error, **given)
        table, name = markdown_table(rows), "model_error"
    print(table)
    json_path, table_path = write_report(args.out / name, rows, table)
    print(f"wrote {json_path} and {table_path}")


def add_model_error(sub: Subparsers) -> None:
    error = command(sub, "model-error", "analytic controllers on a perturbed robot (envs' model_error)", _model_error)
    error.add_argument("--model-error", type=flags.FRACTION, default=0.2, help="relative size of the perturbation")
    error.add_argument(
        "--compare",
        action="store_true",
        help="on random episodes: each controller feedforward and through the held null_space mode, and the "
        "shipped agents, with 95%% bootstrap intervals and paired differences (needs the train extra)",
    )
    add_count_and_seed(
        error,
        None,
        None,
        "perturbed robots per policy (None: 20 on the paper's case, 50 with --compare)",
        f"seed of the first perturbed robot (None: 0, {TEST_SEED} with --compare)",
    )
    add_out(error, "out/model_error")


def _planner_options(text: str | None) -> dict[str, Any]:
    """``--options``: optimized_ptp's options as a YAML mapping (none given: empty)."""
    from rn_gym.util.yaml_text import parse_yaml

    options = parse_yaml(text, "--options") if text else {}
    if not isinstance(options, dict):
        raise UsageError(f"--options must be a YAML mapping of planner options, got {text!r}")
    return options


PTP_STUDY_EPISODES = {"episodes": 50, "plans": 50, "generator": 100}
"""Each study's number of episodes unless ``--episodes`` gives it (the generator's: its pool)."""


def _ptp_study(args: argparse.Namespace) -> None:
    from rn_gym.evaluation.ptp_study import run_episodes_study, run_limits_study, run_plans

    out = args.out / args.study
    episodes = PTP_STUDY_EPISODES.get(args.study, 0) if args.episodes is None else args.episodes
    seed = (TRAINING_POOL_SEED if args.study == "generator" else TEST_SEED) if args.seed is None else args.seed
    options = _planner_options(args.options)
    if args.study == "episodes":
        learned = _learned_factories(args.policy or [])
        paths = run_episodes_study(episodes, seed, parse_env_kwargs(args.env_kwargs), args.jobs, out, learned)
    elif args.study == "plans":
        paths = run_plans(episodes, seed, parse_env_kwargs(args.env_kwargs), options, args.jobs, out)
    elif args.study == "generator":
        from rn_gym.agents.plan_generator.study import GENERATOR_EXPERT_OPTIONS, run_generator_study

        if seed < TRAINING_POOL_SEED:
            raise UsageError(
                f"--seed {seed} would fit the generator on test or validation episodes: give {TRAINING_POOL_SEED} on"
            )
        paths = run_generator_study(episodes, seed, options or GENERATOR_EXPERT_OPTIONS, args.jobs, out)
    else:
        paths = run_limits_study(args.jobs, out)
    for path in paths:
        print(f"wrote {path}")


def _learned_factories(specs: list[str]) -> dict[str, Any]:
    """Each ``--policy`` of the episodes study as a factory a worker process can receive; one
    that does not act in ``joint_velocity`` mode (the study's env) is refused."""
    import functools

    from rn_gym.agents.scoring.resolver import build_policy, resolve_policy
    from rn_gym.evaluation.ptp_study import PTP_ENV

    factories = {}
    for spec in specs:
        with refusing():
            resolved = resolve_policy(spec, PTP_ENV)
        if resolved.action_kwargs.get("action_mode", "joint_velocity") != "joint_velocity":
            mode = resolved.action_kwargs["action_mode"]
            raise UsageError(f"--policy {spec} acts in {mode} mode; this study's episodes are in joint_velocity mode")
        factories[spec] = functools.partial(build_policy, spec, PTP_ENV)
    return factories


def add_ptp_study(sub: Subparsers) -> None:
    study = command(
        sub,
        "ptp-study",
        "the optimised PTP planner measured: every PTP controller on the test episodes, or the paper's case "
        "planned at other clearance margins and durations (plans are cached, see RN_GYM_PLAN_CACHE)",
        _ptp_study,
    )
    study.add_argument(
        "study",
        choices=("episodes", "limits", "plans", "generator"),
        help="episodes: every PTP controller scored on the episodes; limits: the paper's case at other margins "
        "and durations; plans: plan the episodes into the cache only (an imitation run's episode_pool); "
        "generator: fit plan generators on a pool of plans and keep the best on the validation episodes",
    )
    add_count_and_seed(
        study,
        None,
        None,
        "number of episodes (episodes, plans: 50; generator: its pool's plans, 100)",
        f"seed of the first episode, then +1 each (episodes, plans: {TEST_SEED}; generator: the pool's, "
        f"{TRAINING_POOL_SEED}, the training pool)",
    )
    add_yaml(study, "--env-kwargs", "env arguments as a YAML mapping ('{model_error: 0.1}') (episodes, plans)")
    add_yaml(
        study, "--options", "optimized_ptp's options, as an expert is given them (plans; generator: the pool's plans)"
    )
    study.add_argument("--jobs", type=flags.PROCESSES, default=1, help="processes planning at once, one core each")
    add_policy(
        study,
        f"a policy scored beside the PTP controllers ({POLICY_SPECS}; episodes; may be given again)",
        action="append",
    )
    add_out(study, "out/ptp_study", "output folder (a subfolder per study)")
