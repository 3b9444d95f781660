"""A policy's episodes: scored (``rn-gym evaluate``), recorded as a Minari dataset (``rn-gym
demos``) and filmed (``rn-gym enjoy``)."""

from __future__ import annotations

import argparse
from typing import Any

from rn_gym.cli.options import (
    POLICY_SPECS,
    TRAINING_SEED,
    Subparsers,
    add_env,
    add_episodes,
    add_out,
    add_policy,
    command,
    parse_env_kwargs,
)
from rn_gym.envs.choices import CAMERAS, RANDOM_SCENARIO, SCENARIOS, VIEWS
from rn_gym.util import flags
from rn_gym.validation import UsageError, refusing


def _specs_and_env(
    args: argparse.Namespace, env_kwargs: dict[str, Any]
) -> tuple[list[str], str | None, dict[str, Any]]:
    """The ``--policy`` specs, the env id and the env arguments: ``--controller NAME`` is
    ``--policy controller:NAME``, and ``--model RUN`` is ``--policy RUN`` on the env of its run
    and the episode arguments of its run, ``--env-kwargs`` replacing those it names."""
    from rn_gym.agents.scoring.spellings import CONTROLLER

    if args.policy is not None:
        return args.policy, args.env, env_kwargs
    if args.controller is not None:
        return [f"{CONTROLLER}{args.controller}"], args.env, env_kwargs
    from rn_gym.agents.scoring.resolver import ACTION_KEYS, load_learned

    with refusing():
        agent = load_learned(args.model)
    print(f"--model {args.model}: {agent.path}, trained on {agent.env_id}")
    episode = {key: value for key, value in agent.env_kwargs.items() if key not in ACTION_KEYS}
    return [args.model], args.env or agent.env_id, {**episode, **env_kwargs}


def _evaluate(args: argparse.Namespace) -> None:
    """Score the policies side by side on the same episodes, each metric with its 95% bootstrap
    interval, written to the ``--out`` folder (``--model`` and ``--controller`` are spellings of
    ``--policy``)."""
    from rn_gym.agents.scoring.side_by_side import evaluate_side_by_side, table, write_side_by_side

    specs, env_id, env_kwargs = _specs_and_env(args, parse_env_kwargs(args.env_kwargs))
    if env_id is None:
        flag = "--policy" if args.policy is not None else "--controller"
        raise UsageError(f"{flag} needs --env: every policy is scored on the same episodes of that env")
    with refusing():
        results = evaluate_side_by_side(
            env_id, specs, args.episodes, args.seed, args.scenario, env_kwargs, progress=True
        )
    print(table(write_side_by_side(results, args.out, env_id)))
    print(f"wrote {args.out / 'metrics.json'}, {args.out / 'metrics.csv'} and the first episode's figure")


def add_evaluate(sub: Subparsers) -> None:
    evaluate = command(
        sub,
        "evaluate",
        "score policies (runs, shipped agents, controllers) on the same episodes, with bootstrap intervals",
        _evaluate,
    )
    policy = evaluate.add_mutually_exclusive_group(required=True)
    policy.add_argument(
        "--model",
        type=flags.NAME,
        help="a run folder (its best model, else its latest), a model .zip in one, or a shipped agent "
        "pretrained:<name> (inspect, deploy, ptp, ...): --policy RUN on the env and episode kwargs of its run",
    )
    policy.add_argument(
        "--controller",
        type=flags.NAME,
        help="an analytic controller of rn_gym.baselines.CONTROLLERS: --policy controller:NAME (needs --env)",
    )
    add_policy(
        policy,
        "repeatable: policies scored side by side on the same episodes, with 95%% bootstrap intervals "
        f"({POLICY_SPECS}; needs --env)",
        action="append",
        metavar="SPEC",
    )
    add_env(evaluate, "the env the policies are scored on (needed but with --model: the run's env)")
    add_episodes(evaluate, 20, note="(with --model replacing the run's own of the same name)")
    evaluate.add_argument(
        "--scenario", choices=SCENARIOS, default=RANDOM_SCENARIO, help="random start states, or the paper's case"
    )
    add_out(evaluate, "out/evaluate", "output folder: metrics.json, metrics.csv, the first episode's figure")


def _demos(args: argparse.Namespace) -> None:
    from rn_gym.agents.datasets.minari_demos import record_demos

    env_kwargs = parse_env_kwargs(args.env_kwargs)
    with refusing():
        dataset = record_demos(
            args.env, args.controller, args.episodes, args.dataset_id, args.seed, env_kwargs, args.noise, progress=True
        )
    metadata = dataset.storage.metadata
    print(
        f"wrote Minari dataset {metadata['dataset_id']}: {dataset.total_episodes} episodes, {dataset.total_steps} "
        f"steps, ref_min_score {metadata['ref_min_score']:.1f}, ref_max_score {metadata['ref_max_score']:.1f}"
    )


def add_demos(sub: Subparsers) -> None:
    demos = command(
        sub, "demos", "write a Minari dataset of an analytic controller's episodes (needs the demos extra)", _demos
    )
    add_env(demos, required=True)
    demos.add_argument(
        "--controller", type=flags.NAME, default=None, help="the analytic controller; None: the env task's expert"
    )
    add_episodes(demos, 50, TRAINING_SEED)
    demos.add_argument(
        "--noise", type=flags.FRACTION, default=0.0, help="standard deviation of Gaussian noise on the executed actions"
    )
    demos.add_argument(
        "--dataset-id",
        type=flags.NAME,
        default=None,
        help="rn_gym/<task>/<name>-v<N>; None: rn_gym/<task>/<controller>[-noise<sigma>]-v0",
    )


def _enjoy(args: argparse.Namespace) -> None:
    from rn_gym.agents.scoring.enjoy import record_video

    env_kwargs = parse_env_kwargs(args.env_kwargs)
    size = (args.width, args.height)
    with refusing():
        frames = record_video(
            args.env,
            args.policy,
            args.video,
            args.episodes,
            args.seed,
            args.camera,
            env_kwargs,
            args.frame_skip,
            size,
            progress=True,
        )
    print(f"wrote {args.video}: {frames} frames rendered, every {args.frame_skip} kept")


def add_enjoy(sub: Subparsers) -> None:
    enjoy = command(sub, "enjoy", "render a policy's episodes to a GIF or MP4, base deviation drawn beside", _enjoy)
    add_env(enjoy, required=True)
    add_policy(enjoy, required=True)
    enjoy.add_argument(
        "--video", type=flags.VIDEO_FILE, required=True, help="output file, .gif or .mp4 (MP4 needs the video extra)"
    )
    add_episodes(enjoy, 1)
    enjoy.add_argument("--camera", choices=VIEWS, default=CAMERAS[0], help="the camera, or both side by side")
    enjoy.add_argument("--frame-skip", type=flags.FRAME_SKIP, default=2, help="keep every k-th frame (the last always)")
    enjoy.add_argument("--width", type=flags.PIXELS, default=320, help="picture width (pixels)")
    enjoy.add_argument("--height", type=flags.PIXELS, default=240, help="picture height (pixels)")
