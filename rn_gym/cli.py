"""The `rn-gym` command: analyze, reproduce, model-error, train, evaluate, render, bench."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path


def _analyze(args: argparse.Namespace) -> None:
    from rn_gym.evaluation.analysis import run

    run(args.out)


def _reproduce(args: argparse.Namespace) -> None:
    from rn_gym.evaluation.reproduce import run

    run(args.out)


def _model_error(args: argparse.Namespace) -> None:
    import json

    from rn_gym.evaluation.model_error_study import markdown_table, model_error_study

    rows = model_error_study(args.model_error, args.episodes, args.seed)
    table = markdown_table(rows)
    print(table)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "model_error.json").write_text(json.dumps(rows, indent=2))
    (args.out / "model_error.md").write_text(table + "\n")
    print(f"wrote {args.out / 'model_error.json'} and {args.out / 'model_error.md'}")


def _train(args: argparse.Namespace) -> None:
    from rn_gym.agents.config import load_config, parse_overrides
    from rn_gym.agents.train import train

    overrides = parse_overrides(args.params)
    if args.timesteps is not None:
        overrides["n_timesteps"] = args.timesteps
    config = load_config(args.algo, args.env, overrides)
    run_dir = train(config, args.seed, args.runs, verbose=args.verbose)
    print(f"run saved in {run_dir}")


def _evaluate(args: argparse.Namespace) -> None:
    import json

    from rn_gym.agents.evaluate import evaluate_policy_on, load_agent

    if (args.model is None) == (args.controller is None):
        raise SystemExit("rn-gym evaluate: give exactly one of --model and --controller")
    policy = args.controller if args.model is None else load_agent(args.model)
    result = evaluate_policy_on(policy, args.env, args.episodes, args.seed, args.scenario)
    summary = {"env_id": args.env, "policy": args.controller or str(args.model), "episodes": args.episodes,
               "first_seed": args.seed, "scenario": args.scenario, **result.summary()}
    print(json.dumps(summary, indent=2))
    if args.out is not None:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(json.dumps(summary, indent=2))
        print(f"wrote {args.out}")


def _render(args: argparse.Namespace) -> None:
    import matplotlib.pyplot as plt
    import numpy as np

    from rn_gym.physics.simulator import FreeFloatingSimulator
    from rn_gym.validation import check_vector

    q = np.radians(check_vector(args.q_deg, 7, "--q-deg"))
    with FreeFloatingSimulator() as sim:
        sim.reset(q)
        image = sim.render(args.width, args.height, camera=args.camera)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    plt.imsave(args.out, image)
    print(f"wrote {args.out}")


def _bench(args: argparse.Namespace) -> None:
    from rn_gym import bench

    {"model": bench.bench_model, "env": bench.bench_env}[args.what](args)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="rn-gym", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    analyze = sub.add_parser("analyze", help="reaction analysis of the paper's Figs. 3 and 4")
    analyze.add_argument("--out", type=Path, default=Path("out/analysis"), help="output folder")
    analyze.set_defaults(func=_analyze)
    reproduce = sub.add_parser("reproduce", help="run the paper's three scenarios and redraw its figures")
    reproduce.add_argument("--out", type=Path, default=Path("out/reproduce"), help="output folder")
    reproduce.set_defaults(func=_reproduce)
    error = sub.add_parser("model-error", help="analytic controllers on a perturbed robot (envs' model_error)")
    error.add_argument("--model-error", type=float, default=0.2, help="relative size of the perturbation")
    error.add_argument("--episodes", type=int, default=20, help="perturbed robots per controller")
    error.add_argument("--seed", type=int, default=0, help="seed of the first perturbed robot")
    error.add_argument("--out", type=Path, default=Path("out/model_error"), help="output folder")
    error.set_defaults(func=_model_error)
    from rn_gym import ENV_IDS
    from rn_gym.evaluation.episodes import EVALUATION_SEED

    train = sub.add_parser("train", help="train a Stable-Baselines3 agent (needs the train extra)")
    train.add_argument("--algo", choices=["ppo", "sac", "td3"], default="ppo")
    train.add_argument("--env", choices=ENV_IDS, default="rn_gym/Deploy-v0")
    train.add_argument("--seed", type=int, default=0)
    train.add_argument("--timesteps", type=int, default=None, help="overrides n_timesteps of configs/<algo>.yaml")
    train.add_argument("-params", "--params", nargs="*", default=[], metavar="KEY:VALUE",
                       help="hyperparameter overrides, values in YAML (n_steps:256)")
    train.add_argument("--runs", type=Path, default=Path("runs"), help="folder that receives the run folder")
    train.add_argument("--verbose", type=int, default=0)
    train.set_defaults(func=_train)
    evaluate = sub.add_parser("evaluate", help="score a trained agent or an analytic controller on an env")
    evaluate.add_argument("--env", choices=ENV_IDS, required=True)
    evaluate.add_argument("--model", type=Path, help="a run folder or a model .zip from rn-gym train")
    evaluate.add_argument("--controller", help="an analytic controller of rn_gym.baselines.CONTROLLERS")
    evaluate.add_argument("--episodes", type=int, default=20)
    evaluate.add_argument("--seed", type=int, default=EVALUATION_SEED, help="seed of the first episode")
    evaluate.add_argument("--scenario", choices=["random", "paper"], default="random")
    evaluate.add_argument("--out", type=Path, default=None, help="also write the summary to this JSON file")
    evaluate.set_defaults(func=_evaluate)
    render = sub.add_parser("render", help="picture of the robot at a configuration (offscreen)")
    render.add_argument("--q-deg", type=float, nargs=7, default=[90, -20, 180, 110, 0, 20, 0],
                        help="joint angles in degrees (default: the paper's inspection start)")
    render.add_argument("--camera", choices=["external", "hand"], default="external")
    render.add_argument("--width", type=int, default=640)
    render.add_argument("--height", type=int, default=480)
    render.add_argument("--out", type=Path, default=Path("out/robot.png"))
    render.set_defaults(func=_render)
    bench = sub.add_parser("bench", help="micro-benchmarks (figures printed, nothing asserted)")
    bench.add_argument("what", choices=["model", "env"], help="model: per-call costs; env: env steps/s")
    bench.add_argument("--seconds", type=float, default=3.0, help="time spent on each measurement")
    bench.set_defaults(func=_bench)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        args.func(args)
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    return 0


if __name__ == "__main__":
    sys.exit(main())
