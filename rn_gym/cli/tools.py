"""Tools around the robot and the code: ``rn-gym render`` (a picture of the robot) and ``rn-gym
speed`` (micro-benchmarks; ``rn-gym bench``, its old name, for one version)."""

from __future__ import annotations

import argparse

from rn_gym.cli.options import Subparsers, add_out, command
from rn_gym.envs.choices import CAMERAS
from rn_gym.util import flags


def _render(args: argparse.Namespace) -> None:
    from rn_gym.evaluation.figures import save_robot_picture

    print(f"wrote {save_robot_picture(args.q_deg, args.out, (args.width, args.height), args.camera)}")


def add_render(sub: Subparsers) -> None:
    render = command(sub, "render", "picture of the robot at a configuration (offscreen)", _render)
    render.add_argument(
        "--q-deg",
        type=flags.DEGREES,
        nargs=7,
        default=[90, -20, 180, 110, 0, 20, 0],
        help="joint angles in degrees (the default: the paper's inspection start)",
    )
    render.add_argument("--camera", choices=CAMERAS, default=CAMERAS[0], help="the camera")
    render.add_argument("--width", type=flags.PIXELS, default=640, help="image width (pixels)")
    render.add_argument("--height", type=flags.PIXELS, default=480, help="image height (pixels)")
    add_out(render, "out/robot.png", "output image (.png, .jpg, .pdf, .svg)", flags.IMAGE_FILE)


def _speed(args: argparse.Namespace) -> None:
    from rn_gym.cli import speed

    benches = {
        "model": speed.bench_model,
        "env": speed.bench_env,
        "train": speed.bench_train,
        "evaluate": speed.bench_evaluate,
    }
    benches[args.what](args)


def add_speed(sub: Subparsers) -> None:
    speed = command(sub, "speed", "micro-benchmarks (figures printed, nothing asserted)", _speed)
    speed.add_argument(
        "what",
        choices=["model", "env", "train", "evaluate"],
        help="model: per-call costs; env: env steps/s, the held mode, the physics floor; train: PPO steps/s; "
        "evaluate: rn-gym evaluate's wall time at its default torch threads, one thread and torch's default",
    )
    speed.add_argument("--seconds", type=flags.SECONDS, default=3.0, help="time spent on each measurement")
