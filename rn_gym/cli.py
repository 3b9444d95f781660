"""The `rn-gym` command: analyze, reproduce, model-error, ptp-study, train, evaluate, demos, enjoy, render,
curves, benchmark, bench.

A user's mistake ends the command with one line ``rn-gym <command>: error: <message>`` on stderr
and exit status 2, before anything is written: a bad flag value where argparse reads it (each
flag's kind is in :mod:`rn_gym.flags`), a misspelt name, a missing run folder, a model or a
controller of another env where the library refuses it, as a ``ValueError`` naming the problem.
A Ctrl-C, at any moment, exits with 130 and one line.
"""

from __future__ import annotations

import argparse
import shlex
import sys
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import Any, NoReturn

from rn_gym import ENV_IDS, __version__, flags, startup
from rn_gym.evaluation.episodes import EVALUATION_SEED
from rn_gym.files import whole_file, write_text_whole
from rn_gym.validation import UsageError

DESCRIPTION = """\
Free-floating space robots: the paper's analyses, Gymnasium envs, analytic controllers and
Stable-Baselines3 agents. A mistyped flag or name is refused in one line (exit status 2) before
anything is written; a Ctrl-C exits with status 130."""

EVALUATE_OUT = flags.OutputPath((".json",), or_folder=True)
"""``evaluate --out``: the summary's JSON file, or with ``--policy`` the output folder."""


def _analyze(args: argparse.Namespace) -> None:
    from rn_gym.evaluation.analysis import run

    run(args.out)


def _reproduce(args: argparse.Namespace) -> None:
    from rn_gym.evaluation.reproduce import run

    run(args.out)


def _ptp_study(args: argparse.Namespace) -> None:
    from rn_gym.evaluation.ptp_study import run_episodes_study, run_limits_study, run_plans

    if args.study in ("episodes", "plans"):
        from rn_gym.agents.training.config import parse_env_kwargs
        from rn_gym.yaml_text import parse_yaml

        env_kwargs = parse_env_kwargs(args.env_kwargs)
        out = args.out / args.study
        if args.study == "episodes":
            paths = run_episodes_study(args.episodes, args.seed, env_kwargs, args.jobs, out)
        else:
            options = parse_yaml(args.options, "--options") if args.options else {}
            if not isinstance(options, dict):
                raise ValueError(f"--options must be a YAML mapping of planner options, got {args.options!r}")
            paths = run_plans(args.episodes, args.seed, env_kwargs, options, args.jobs, out)
    else:
        paths = run_limits_study(args.jobs, args.out / args.study)
    for path in paths:
        print(f"wrote {path}")


def _model_error(args: argparse.Namespace) -> None:
    import json

    if args.compare:
        from rn_gym.agents.scoring.model_error_comparison import compare_under_model_error, comparison_table

        rows = compare_under_model_error(
            args.model_error,
            50 if args.episodes is None else args.episodes,
            EVALUATION_SEED if args.seed is None else args.seed,
        )
        table, name = comparison_table(rows), "model_error_comparison"
    else:
        from rn_gym.evaluation.model_error_study import markdown_table, model_error_study

        rows = model_error_study(args.model_error, 20 if args.episodes is None else args.episodes, args.seed or 0)
        table, name = markdown_table(rows), "model_error"
    print(table)
    write_text_whole(args.out / f"{name}.json", json.dumps(rows, indent=2))
    write_text_whole(args.out / f"{name}.md", table + "\n")
    print(f"wrote {args.out / f'{name}.json'} and {args.out / f'{name}.md'}")


def _train(args: argparse.Namespace) -> None:
    """A new run from ``configs/<algo>.yaml`` and the flags, or ``--resume`` of a run with its own
    configuration: the flags that would set another are refused, not silently ignored."""
    from rn_gym.agents.algos import IMITATION
    from rn_gym.agents.training.config import load_config, parse_overrides
    from rn_gym.agents.training.train import resume, train

    if args.resume is not None:
        if args.config_flags:
            raise ValueError(
                f"--resume goes on with the configuration in {args.resume}: drop "
                f"{' '.join(args.config_flags)} (only --timesteps may go with it, to raise the total)"
            )
        run_dir = resume(args.resume, args.timesteps, args.verbose, args.command_line)
    elif args.algo in IMITATION:
        run_dir = _train_imitation(args, parse_overrides(args.params))
    else:
        if args.expert is not None or args.dataset is not None:
            raise ValueError(f"--expert and --dataset go with an imitation method: --algo {' or '.join(IMITATION)}")
        overrides = parse_overrides(args.params)
        if args.timesteps is not None:
            overrides["n_timesteps"] = args.timesteps
        if args.init is not None:
            from rn_gym.agents.training.expert_start import check_init_source

            overrides["init"] = check_init_source(args.init)
        if args.demos is not None:
            overrides["demos"] = args.demos
        config = load_config(args.algo, args.env, overrides, args.config)
        run_dir = train(config, args.seed, args.runs, args.verbose, args.command_line)
    print(f"run saved in {run_dir}")


def _train_imitation(args: argparse.Namespace, overrides: dict[str, Any]) -> Path:
    """A new imitation run from ``configs/<algo>.yaml``, ``-params``, ``--expert`` and ``--dataset``."""
    from rn_gym.agents.imitation.config import load_imitation_config
    from rn_gym.agents.imitation.rounds import train_imitation

    if args.init is not None or args.demos is not None or args.config is not None:
        raise ValueError(f"--init, --demos and --config go with an RL run (ppo, sac, td3), not {args.algo}")
    if args.timesteps is not None:
        raise ValueError(
            f"--timesteps does not apply to {args.algo}: its length is set by n_demos (and n_rounds, "
            f"episodes_per_round) episodes, e.g. -params n_demos:20"
        )
    for key in ("expert", "dataset"):
        if getattr(args, key) is not None:
            overrides[key] = str(getattr(args, key))
    config = load_imitation_config(args.algo, args.env, overrides)
    return train_imitation(config, args.seed, args.runs, args.verbose, args.command_line)


def _policy_and_env(args: argparse.Namespace, env_kwargs: dict[str, Any]) -> tuple[Any, str, str, dict[str, Any]]:
    """The policy, its name in the summary, the env id and the env arguments: a run's model is
    scored on the env of its run, ``--env`` and ``--env-kwargs`` replacing what they name."""
    if args.controller is not None:
        if args.env is None:
            raise ValueError("--controller needs --env, an env of the controller's task")
        return args.controller, args.controller, args.env, env_kwargs
    from rn_gym.agents.pretrained import PREFIX, resolve_model
    from rn_gym.agents.scoring.evaluate import load_agent

    agent = load_agent(resolve_model(args.model))
    name = args.model if args.model.startswith(PREFIX) else str(agent.path)
    return agent.model, name, args.env or agent.env_id, {**agent.env_kwargs, **env_kwargs}


def _evaluate(args: argparse.Namespace) -> None:
    """Score the policy with the one evaluator; the summary names the env and arguments it ran on."""
    import json

    from rn_gym.agents.scoring.evaluate import evaluate_policy_on
    from rn_gym.agents.training.config import parse_env_kwargs

    if args.out is not None and EVALUATE_OUT.is_file(args.out) == (args.policy is not None):
        needed = "an output folder with --policy" if args.policy is not None else "a .json file"
        raise UsageError(f"--out must be {needed}, got {args.out}")
    if args.policy is not None:
        _evaluate_side_by_side(args, parse_env_kwargs(args.env_kwargs))
        return

    policy, name, env_id, env_kwargs = _policy_and_env(args, parse_env_kwargs(args.env_kwargs))
    result = evaluate_policy_on(policy, env_id, args.episodes, args.seed, args.scenario, env_kwargs, progress=True)
    summary = {
        "env_id": env_id,
        "env_kwargs": env_kwargs,
        "policy": name,
        "episodes": args.episodes,
        "first_seed": args.seed,
        "scenario": args.scenario,
        **result.summary(),
    }
    print(json.dumps(summary, indent=2))
    if args.out is not None:
        write_text_whole(args.out, json.dumps(summary, indent=2))
        print(f"wrote {args.out}")


def _demos(args: argparse.Namespace) -> None:
    from rn_gym.agents.datasets.minari_demos import record_demos
    from rn_gym.agents.training.config import parse_env_kwargs

    dataset = record_demos(
        args.env,
        args.controller,
        args.episodes,
        args.dataset_id,
        args.seed,
        parse_env_kwargs(args.env_kwargs),
        args.noise,
        progress=True,
    )
    metadata = dataset.storage.metadata
    print(
        f"wrote Minari dataset {metadata['dataset_id']}: {dataset.total_episodes} episodes, {dataset.total_steps} "
        f"steps, ref_min_score {metadata['ref_min_score']:.1f}, ref_max_score {metadata['ref_max_score']:.1f}"
    )


def _evaluate_side_by_side(args: argparse.Namespace, env_kwargs: dict[str, Any]) -> None:
    from rn_gym.agents.scoring.side_by_side import evaluate_side_by_side, table, write_side_by_side

    if args.env is None:
        raise ValueError("--policy needs --env: every policy is scored on the same episodes of that env")
    results = evaluate_side_by_side(
        args.env, args.policy, args.episodes, args.seed, args.scenario, env_kwargs, progress=True
    )
    out = args.out or Path("out/evaluate")
    print(table(write_side_by_side(results, out, args.env)))
    print(f"wrote {out / 'metrics.json'}, {out / 'metrics.csv'} and the first episode's figure")


def _enjoy(args: argparse.Namespace) -> None:
    from rn_gym.agents.scoring.enjoy import record_video
    from rn_gym.agents.training.config import parse_env_kwargs

    frames = record_video(
        args.env,
        args.policy,
        args.video,
        args.episodes,
        args.seed,
        args.camera,
        parse_env_kwargs(args.env_kwargs),
        args.frame_skip,
        (args.width, args.height),
        progress=True,
    )
    print(f"wrote {args.video}: {frames} frames rendered, every {args.frame_skip} kept")


def _render(args: argparse.Namespace) -> None:
    import matplotlib.pyplot as plt
    import numpy as np

    from rn_gym.physics.simulator import FreeFloatingSimulator
    from rn_gym.validation import check_vector

    q = np.radians(check_vector(args.q_deg, 7, "--q-deg"))
    with FreeFloatingSimulator() as sim:
        sim.reset(q)
        image = sim.render(args.width, args.height, camera=args.camera)
    with whole_file(args.out) as partial:
        plt.imsave(partial, image)
    print(f"wrote {args.out}")


def _curves(args: argparse.Namespace) -> None:
    from rn_gym.agents.training.curve_figure import seeds_phrase, write_curves

    curves = write_curves(args.runs, args.out)
    for env_id, methods in curves.items():
        for method, curve in methods.items():
            reached = curve["env_steps_to_reach"]
            reach = "never reached" if reached is None else f"reached at {reached:.0f} env steps"
            print(
                f"{env_id} {method}: {seeds_phrase(len(curve['seeds']))}, 80% success {reach}, final success "
                f"{curve['success_rate']['mean'][-1]:.0%} at {curve['env_steps'][-1]:.0f} env steps"
            )
    print(f"wrote {args.out / 'curves.json'} and the figures beside it")


def _benchmark(args: argparse.Namespace) -> int:
    """Run a grid (unless ``--aggregate-only``), then write its aggregates; exit 1 when a run failed."""
    if args.address is not None and not (args.list or args.aggregate_only):
        from rn_gym.agents.benchmark.ray_cluster import check_address, connect

        check_address(args.address)  # in seconds, before the grid's imports (torch) take theirs
        connect(args.address, 1)
    from rn_gym.agents.benchmark.driver import benchmark, list_runs

    if args.list:
        print(list_runs(args.config, args.out, args.runs))
        return 0
    outcome, paths = benchmark(args.config, args.out, args.runs, args.address, args.max_concurrent, args.aggregate_only)
    print(
        f"{len(outcome.finished)} runs finished, {outcome.skipped} already done, {len(outcome.failed)} failed, "
        f"{len(outcome.blocked)} not run"
    )
    for run_id, error in {**outcome.failed, **outcome.blocked}.items():
        print(f"  {run_id}: {error}")
    print(f"wrote {', '.join(str(path) for path in paths)}")
    return 1 if outcome.failed or outcome.blocked else 0


def _bench(args: argparse.Namespace) -> None:
    from rn_gym import bench

    {"model": bench.bench_model, "env": bench.bench_env, "train": bench.bench_train}[args.what](args)


class _AlgoNames:
    """The names of :data:`rn_gym.agents.algos.ALGOS` and :data:`~rn_gym.agents.algos.IMITATION`
    as ``--algo`` choices, imported only when argparse checks or lists them: importing SB3 and
    torch takes seconds, which every other command (and an install without the ``train`` extra)
    should not pay."""

    def __contains__(self, name: object) -> bool:
        return name in self._names()

    def __iter__(self) -> Iterator[str]:
        return iter(self._names())

    @staticmethod
    def _names() -> list[str]:
        try:
            from rn_gym.agents.algos import ALGOS, IMITATION
        except ImportError as exc:
            raise argparse.ArgumentError(
                None, f"training needs the train extra (pip install 'rn-gym[train]'): {exc}"
            ) from exc
        return [*ALGOS, *IMITATION]


class _ConfigFlag(argparse.Action):
    """Stores a value like argparse's ``store`` and notes the flag in ``config_flags``: these
    flags set a run's configuration, which ``train --resume`` takes from the run instead."""

    def __call__(
        self,
        parser: argparse.ArgumentParser,
        namespace: argparse.Namespace,
        values: str | Sequence[Any] | None,
        option_string: str | None = None,
    ) -> None:
        setattr(namespace, self.dest, values)
        namespace.config_flags = [*namespace.config_flags, option_string]


class _Parser(argparse.ArgumentParser):
    """argparse's parser with its refusals in one line, ``rn-gym <command>: error: ...`` (its own
    print the usage first); every subcommand's parser is one too."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {' '.join(message.split())} (see {self.prog} --help)\n")


_Subparsers = Any  # argparse's _SubParsersAction, private in the standard library


def _command(
    sub: _Subparsers, name: str, summary: str, func: Callable[[argparse.Namespace], int | None]
) -> argparse.ArgumentParser:
    """A subcommand whose ``--help`` shows every flag's default."""
    parser: argparse.ArgumentParser = sub.add_parser(
        name, help=summary, description=summary, formatter_class=argparse.ArgumentDefaultsHelpFormatter
    )
    parser.set_defaults(func=func)
    return parser


def _add_episodes(parser: argparse.ArgumentParser, episodes: int, seed: int, note: str = "") -> None:
    """The flags of a command that runs episodes: how many, the seed of the first (the next ones
    +1 each), the env's arguments; ``note`` says where they apply."""
    parser.add_argument("--episodes", type=flags.EPISODES, default=episodes, help=f"number of episodes {note}")
    parser.add_argument("--seed", type=flags.SEED, default=seed, help=f"seed of the first episode, then +1 each {note}")
    parser.add_argument(
        "--env-kwargs",
        type=flags.NAME,
        default=None,
        metavar="YAML",
        help=f"env arguments as a YAML mapping ('{{model_error: 0.1}}') {note}",
    )


def _add_studies(sub: _Subparsers) -> None:
    analyze = _command(sub, "analyze", "reaction analysis of the paper's Figs. 3 and 4", _analyze)
    analyze.add_argument("--out", type=flags.FOLDER, default="out/analysis", help="output folder")
    reproduce = _command(sub, "reproduce", "run the paper's three scenarios and redraw its figures", _reproduce)
    reproduce.add_argument("--out", type=flags.FOLDER, default="out/reproduce", help="output folder")
    error = _command(sub, "model-error", "analytic controllers on a perturbed robot (envs' model_error)", _model_error)
    error.add_argument("--model-error", type=flags.FRACTION, default=0.2, help="relative size of the perturbation")
    error.add_argument(
        "--compare",
        action="store_true",
        help="on random episodes: each controller feedforward and through the held null_space mode, and the "
        "shipped agents, with 95%% bootstrap intervals and paired differences (needs the train extra)",
    )
    error.add_argument(
        "--episodes",
        type=flags.EPISODES,
        default=None,
        help="perturbed robots per policy (None: 20 on the paper's case, 50 with --compare)",
    )
    error.add_argument(
        "--seed",
        type=flags.SEED,
        default=None,
        help=f"seed of the first perturbed robot (None: 0, {EVALUATION_SEED} with --compare)",
    )
    error.add_argument("--out", type=flags.FOLDER, default="out/model_error", help="output folder")
    study = _command(
        sub,
        "ptp-study",
        "the optimised PTP planner measured: every PTP controller on the test episodes, or the paper's case "
        "planned at other clearance margins and durations (plans are cached, see RN_GYM_PLAN_CACHE)",
        _ptp_study,
    )
    study.add_argument(
        "study",
        choices=("episodes", "limits", "plans"),
        help="episodes: every PTP controller scored on the episodes; limits: the paper's case at other margins "
        "and durations; plans: plan the episodes into the cache only (an imitation run's episode_pool)",
    )
    _add_episodes(study, 50, EVALUATION_SEED, "(episodes, plans)")
    study.add_argument(
        "--options",
        type=flags.NAME,
        default=None,
        metavar="YAML",
        help="optimized_ptp's options, as an expert is given them (plans)",
    )
    study.add_argument("--jobs", type=flags.PROCESSES, default=1, help="processes planning at once, one core each")
    study.add_argument(
        "--out", type=flags.FOLDER, default="out/ptp_study", help="output folder (a subfolder per study)"
    )


def _add_train(sub: _Subparsers) -> None:
    train = _command(
        sub,
        "train",
        "train a Stable-Baselines3 agent, by RL or by imitation of an analytic expert, or go on with an RL "
        "run (needs the train extra)",
        _train,
    )
    train.set_defaults(config_flags=[])
    train.add_argument(
        "--algo",
        choices=_AlgoNames(),
        metavar="ALGO",
        default="ppo",
        action=_ConfigFlag,
        help="one of %(choices)s",
    )
    train.add_argument(
        "--env", choices=ENV_IDS, default="rn_gym/Deploy-v1", action=_ConfigFlag, help="the env to train on"
    )
    train.add_argument("--seed", type=flags.SEED, default=0, action=_ConfigFlag, help="seed of the run")
    train.add_argument(
        "--timesteps",
        type=flags.TIMESTEPS,
        default=None,
        help="total timesteps, overriding n_timesteps of configs/<algo>.yaml; with --resume, "
        "a raise of the run's total",
    )
    train.add_argument(
        "-params",
        "--params",
        nargs="*",
        type=flags.NAME,
        default=[],
        metavar="KEY:VALUE",
        action=_ConfigFlag,
        help="hyperparameter overrides, values in YAML (n_steps:256 'env_kwargs:{model_error: 0.1}')",
    )
    train.add_argument(
        "--resume",
        type=flags.RUN_FOLDER,
        default=None,
        metavar="RUN",
        help="go on with this run folder from its latest model, with its own configuration",
    )
    train.add_argument(
        "--expert",
        type=flags.NAME,
        default=None,
        action=_ConfigFlag,
        help="with an imitation method: the analytic controller to imitate; None: the env task's expert",
    )
    train.add_argument(
        "--dataset",
        type=flags.NAME,
        default=None,
        action=_ConfigFlag,
        help="with an imitation method: expert-labelled episodes to start from (a Minari dataset id "
        "rn_gym/<task>/<name>-v<N> from rn-gym demos, a dataset.npz, or an imitation run folder holding one)",
    )
    train.add_argument(
        "--config",
        type=flags.NAME,
        default=None,
        metavar="NAME",
        action=_ConfigFlag,
        help="with ppo, sac or td3: hyperparameters from configs/NAME.yaml (e.g. ppo_finetune, ppo_residual); "
        "None: configs/<algo>.yaml",
    )
    train.add_argument(
        "--init",
        type=flags.NAME,
        default=None,
        metavar="RUN",
        action=_ConfigFlag,
        help="with ppo, sac or td3: start from this run's policy (a BC or DAgger run folder, a model zip, or "
        "pretrained:<name>), its critic warmed up first (configs' init_log_std, critic_warmup_steps)",
    )
    train.add_argument(
        "--demos",
        type=flags.NAME,
        default=None,
        metavar="DATASET_ID",
        action=_ConfigFlag,
        help="with sac or td3: preload the replay buffer with this Minari dataset of rn-gym demos",
    )
    train.add_argument("--runs", type=flags.FOLDER, default="runs", help="folder that receives new run folders")
    train.add_argument("--verbose", type=flags.VERBOSITY, default=0, help="Stable-Baselines3 verbosity: 0, 1 or 2")


def _add_evaluate(sub: _Subparsers) -> None:
    evaluate = _command(sub, "evaluate", "score a trained agent or an analytic controller on an env", _evaluate)
    policy = evaluate.add_mutually_exclusive_group(required=True)
    policy.add_argument(
        "--model",
        type=flags.NAME,
        help="a run folder (its best model, else its latest), a model .zip in one, or a shipped agent "
        "pretrained:<name> (inspect, deploy, ptp, ...)",
    )
    policy.add_argument("--controller", type=flags.NAME, help="an analytic controller of rn_gym.baselines.CONTROLLERS")
    policy.add_argument(
        "--policy",
        type=flags.NAME,
        action="append",
        metavar="SPEC",
        help="repeatable: policies scored side by side on the same episodes, with 95%% bootstrap intervals "
        "(controller:<name>, zero, random, pretrained:<name>, a run folder or a model zip; needs --env)",
    )
    evaluate.add_argument(
        "--env",
        choices=ENV_IDS,
        default=None,
        help="the env (needed with --controller; with --model the run's env by default)",
    )
    _add_episodes(evaluate, 20, EVALUATION_SEED, "(with --model replacing the run's own of the same name)")
    evaluate.add_argument(
        "--scenario", choices=["random", "paper"], default="random", help="random start states, or the paper's case"
    )
    evaluate.add_argument(
        "--out",
        type=EVALUATE_OUT,
        default=None,
        help="also write the summary to this JSON file; with --policy, the output folder (None: out/evaluate)",
    )


def _add_demos(sub: _Subparsers) -> None:
    demos = _command(
        sub, "demos", "write a Minari dataset of an analytic controller's episodes (needs the demos extra)", _demos
    )
    demos.add_argument("--env", choices=ENV_IDS, required=True, help="the env")
    demos.add_argument(
        "--controller", type=flags.NAME, default=None, help="the analytic controller; None: the env task's expert"
    )
    _add_episodes(demos, 50, 0)
    demos.add_argument(
        "--noise", type=flags.FRACTION, default=0.0, help="standard deviation of Gaussian noise on the executed actions"
    )
    demos.add_argument(
        "--dataset-id",
        type=flags.NAME,
        default=None,
        help="rn_gym/<task>/<name>-v<N>; None: rn_gym/<task>/<controller>[-noise<sigma>]-v0",
    )


def _add_enjoy(sub: _Subparsers) -> None:
    enjoy = _command(sub, "enjoy", "render a policy's episodes to a GIF or MP4, base deviation drawn beside", _enjoy)
    enjoy.add_argument("--env", choices=ENV_IDS, required=True, help="the env")
    enjoy.add_argument(
        "--policy",
        type=flags.NAME,
        required=True,
        help="controller:<name>, zero, random, pretrained:<name>, a run folder or a model zip",
    )
    enjoy.add_argument(
        "--video", type=flags.VIDEO_FILE, required=True, help="output file, .gif or .mp4 (MP4 needs the video extra)"
    )
    _add_episodes(enjoy, 1, EVALUATION_SEED)
    enjoy.add_argument("--camera", choices=["external", "hand", "both"], default="external", help="the camera")
    enjoy.add_argument("--frame-skip", type=flags.FRAME_SKIP, default=2, help="keep every k-th frame (the last always)")
    enjoy.add_argument("--width", type=flags.PIXELS, default=320, help="picture width (pixels)")
    enjoy.add_argument("--height", type=flags.PIXELS, default=240, help="picture height (pixels)")


def _add_tools(sub: _Subparsers) -> None:
    render = _command(sub, "render", "picture of the robot at a configuration (offscreen)", _render)
    render.add_argument(
        "--q-deg",
        type=flags.DEGREES,
        nargs=7,
        default=[90, -20, 180, 110, 0, 20, 0],
        help="joint angles in degrees (the default: the paper's inspection start)",
    )
    render.add_argument("--camera", choices=["external", "hand"], default="external", help="the camera")
    render.add_argument("--width", type=flags.PIXELS, default=640, help="image width (pixels)")
    render.add_argument("--height", type=flags.PIXELS, default=480, help="image height (pixels)")
    render.add_argument(
        "--out", type=flags.IMAGE_FILE, default="out/robot.png", help="output image (.png, .jpg, .pdf, .svg)"
    )
    curves = _command(sub, "curves", "learning curves of run folders, by method, over seeds", _curves)
    curves.add_argument(
        "runs", type=flags.RUN_FOLDER, nargs="+", help="run folders trained with -params curve_freq:<steps>"
    )
    curves.add_argument("--out", type=flags.FOLDER, default="out/curves", help="output folder")
    _add_benchmark(sub)
    bench = _command(sub, "bench", "micro-benchmarks (figures printed, nothing asserted)", _bench)
    bench.add_argument(
        "what",
        choices=["model", "env", "train"],
        help="model: per-call costs; env: env steps/s, the held mode, the physics floor; train: PPO steps/s",
    )
    bench.add_argument("--seconds", type=flags.SECONDS, default=3.0, help="time spent on each measurement")


def _add_benchmark(sub: _Subparsers) -> None:
    benchmark = _command(
        sub, "benchmark", "a grid of envs x methods x seeds on Ray, trained, evaluated and aggregated", _benchmark
    )
    benchmark.add_argument(
        "config", type=flags.NAME, help="the grid: a YAML file, or benchmark / benchmark-quick of configs/"
    )
    benchmark.add_argument(
        "--out", type=flags.FOLDER, default=None, help="summaries and results; None: runs/benchmark/<grid name>"
    )
    benchmark.add_argument("--runs", type=flags.FOLDER, default=None, help="run folders; None: <out>/runs")
    benchmark.add_argument(
        "--address",
        type=flags.NAME,
        default=None,
        help="a Ray cluster (auto, host:6379 or ray://host:10001); None: a local Ray",
    )
    benchmark.add_argument(
        "--max-concurrent",
        type=flags.PROCESSES,
        default=None,
        help="runs at a time, one CPU each; None: this machine's CPUs",
    )
    benchmark.add_argument(
        "--aggregate-only", action="store_true", help="run nothing: aggregate the summaries already in --out"
    )
    benchmark.add_argument("--list", action="store_true", help="run nothing: list each run of the grid, done or to do")


def build_parser() -> argparse.ArgumentParser:
    """The parser of every subcommand."""
    parser = _Parser(prog="rn-gym", description=DESCRIPTION, formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    parser.add_argument("--version", action="version", version=f"rn-gym {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    _add_studies(sub)
    _add_train(sub)
    _add_evaluate(sub)
    _add_demos(sub)
    _add_enjoy(sub)
    _add_tools(sub)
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
        args.command_line = shlex.join(sys.argv if argv is None else ["rn-gym", *argv])
        return args.func(args) or 0
    except KeyboardInterrupt as exc:
        sys.unraisablehook = _ignore  # the finalizers of objects the Ctrl-C cut short in their making
        print(f"{prog}: interrupted{f': {exc}' if str(exc) else ''}", file=sys.stderr)
        return 130
    except ValueError as exc:
        print(f"{prog}: error: {' '.join(str(exc).split())}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
