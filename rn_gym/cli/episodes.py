"""A policy's episodes: scored (``rn-gym evaluate``), recorded as a Minari dataset (``rn-gym
demos``) and filmed (``rn-gym enjoy``)."""

from __future__ import annotations

import argparse
from pathlib import Path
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

EVALUATE_OUT = flags.OutputPath((".json",), or_folder=True)
"""``evaluate --out``: the summary's JSON file, or with ``--policy`` the output folder."""


def _policy_and_env(args: argparse.Namespace, env_kwargs: dict[str, Any]) -> tuple[Any, str, str, dict[str, Any]]:
    """The policy, its name in the summary, the env id and the env arguments: a run's model is
    scored on the env of its run, ``--env`` and ``--env-kwargs`` replacing what they name."""
    if args.controller is not None:
        if args.env is None:
            raise UsageError("--controller needs --env, an env of the controller's task")
        return args.controller, args.controller, args.env, env_kwargs
    from rn_gym.agents.pretrained import PREFIX, resolve_model
    from rn_gym.agents.scoring.evaluate import load_agent

    with refusing():
        agent = load_agent(resolve_model(args.model))
    name = args.model if args.model.startswith(PREFIX) else str(agent.path)
    return agent.model, name, args.env or agent.env_id, {**agent.env_kwargs, **env_kwargs}


def _evaluate(args: argparse.Namespace) -> None:
    """Score the policy with the one evaluator; the summary names the env and arguments it ran on."""
    if args.out is not None and EVALUATE_OUT.is_file(args.out) == (args.policy is not None):
        needed = "an output folder with --policy" if args.policy is not None else "a .json file"
        raise UsageError(f"--out must be {needed}, got {args.out}")
    if args.policy is not None:
        _evaluate_side_by_side(args, parse_env_kwargs(args.env_kwargs))
    else:
        _evaluate_one(args, parse_env_kwargs(args.env_kwargs))


def _evaluate_one(args: argparse.Namespace, env_kwargs: dict[str, Any]) -> None:
    """``--model`` or ``--controller``: the summary printed, and written to ``--out`` if given."""
    import json

    from rn_gym.agents.scoring.evaluate import evaluate_policy_on
    from rn_gym.util.files import write_json_whole

    policy, name, env_id, env_kwargs = _policy_and_env(args, env_kwargs)
    with refusing():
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
        write_json_whole(args.out, summary)
        print(f"wrote {args.out}")


def _evaluate_side_by_side(args: argparse.Namespace, env_kwargs: dict[str, Any]) -> None:
    from rn_gym.agents.scoring.side_by_side import evaluate_side_by_side, table, write_side_by_side

    if args.env is None:
        raise UsageError("--policy needs --env: every policy is scored on the same episodes of that env")
    with refusing():
        results = evaluate_side_by_side(
            args.env, args.policy, args.episodes, args.seed, args.scenario, env_kwargs, progress=True
        )
    out = args.out or Path("out/evaluate")
    print(table(write_side_by_side(results, out, args.env)))
    print(f"wrote {out / 'metrics.json'}, {out / 'metrics.csv'} and the first episode's figure")


def add_evaluate(sub: Subparsers) -> None:
    evaluate = command(sub, "evaluate", "score a trained agent or an analytic controller on an env", _evaluate)
    policy = evaluate.add_mutually_exclusive_group(required=True)
    policy.add_argument(
        "--model",
        type=flags.NAME,
        help="a run folder (its best model, else its latest), a model .zip in one, or a shipped agent "
        "pretrained:<name> (inspect, deploy, ptp, ...)",
    )
    policy.add_argument("--controller", type=flags.NAME, help="an analytic controller of rn_gym.baselines.CONTROLLERS")
    add_policy(
        policy,
        "repeatable: policies scored side by side on the same episodes, with 95%% bootstrap intervals "
        f"({POLICY_SPECS}; needs --env)",
        action="append",
        metavar="SPEC",
    )
    add_env(evaluate, "the env (needed with --controller; with --model the run's env by default)")
    add_episodes(evaluate, 20, note="(with --model replacing the run's own of the same name)")
    evaluate.add_argument(
        "--scenario", choices=SCENARIOS, default=RANDOM_SCENARIO, help="random start states, or the paper's case"
    )
    add_out(
        evaluate,
        None,
        "also write the summary to this JSON file; with --policy, the output folder (None: out/evaluate)",
        EVALUATE_OUT,
    )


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
