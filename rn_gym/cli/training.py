"""Training and its results: ``rn-gym train`` (a new RL or imitation run, or the resume of one)
and ``rn-gym curves`` (learning curves of run folders)."""

from __future__ import annotations

import argparse
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any

from rn_gym.cli.options import TRAINING_SEED, Subparsers, add_env, add_out, command
from rn_gym.util import flags
from rn_gym.validation import UsageError, refusing


def _train(args: argparse.Namespace) -> None:
    """A new run from ``configs/<algo>.yaml`` and the flags, or ``--resume`` of a run with its own
    configuration: the flags that would set another are refused, not silently ignored."""
    from rn_gym.agents.algos import IMITATION
    from rn_gym.agents.training.train import resume

    if args.resume is not None:
        if args.config_flags:
            raise UsageError(
                f"--resume goes on with the configuration in {args.resume}: drop "
                f"{' '.join(args.config_flags)} (only --timesteps may go with it, to raise the total)"
            )
        run_dir = resume(args.resume, args.timesteps, args.verbose, args.command_line)  # its checks refuse
    elif args.algo in IMITATION:
        run_dir = _train_imitation(args)
    else:
        run_dir = _train_rl(args)
    print(f"run saved in {run_dir}")


def _train_rl(args: argparse.Namespace) -> Path:
    """A new RL run from ``configs/<algo>.yaml`` (or ``--config``) and the flags."""
    from rn_gym.agents.algos import IMITATION
    from rn_gym.agents.training.config import load_config, parse_overrides
    from rn_gym.agents.training.train import train

    if args.expert is not None or args.dataset is not None:
        raise UsageError(f"--expert and --dataset go with an imitation method: --algo {' or '.join(IMITATION)}")
    with refusing():
        overrides = parse_overrides(args.params)
        if args.timesteps is not None:
            overrides["n_timesteps"] = args.timesteps
        if args.init is not None:
            from rn_gym.agents.training.expert_start import check_init_source

            overrides["init"] = check_init_source(args.init)
        if args.demos is not None:
            overrides["demos"] = args.demos
        config = load_config(args.algo, args.env, overrides, args.config)
    return train(config, args.seed, args.runs, args.verbose, args.command_line)


def _train_imitation(args: argparse.Namespace) -> Path:
    """A new imitation run from ``configs/<algo>.yaml``, ``-params``, ``--expert`` and ``--dataset``."""
    from rn_gym.agents.imitation.config import load_imitation_config
    from rn_gym.agents.training.config import parse_overrides
    from rn_gym.agents.training.train import train

    if args.init is not None or args.demos is not None or args.config is not None:
        raise UsageError(f"--init, --demos and --config go with an RL run (ppo, sac, td3), not {args.algo}")
    if args.timesteps is not None:
        raise UsageError(
            f"--timesteps does not apply to {args.algo}: its length is set by n_demos (and n_rounds, "
            f"episodes_per_round) episodes, e.g. -params n_demos:20"
        )
    with refusing():
        overrides = parse_overrides(args.params)
        for key in ("expert", "dataset"):
            if getattr(args, key) is not None:
                overrides[key] = str(getattr(args, key))
        config = load_imitation_config(args.algo, args.env, overrides)
    return train(config, args.seed, args.runs, args.verbose, args.command_line)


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


def _config_flag(train: argparse.ArgumentParser, flag: str, help: str, **how: Any) -> None:
    """A flag that sets a new run's configuration, a name or a YAML text (None: configs' own)."""
    train.add_argument(flag, type=flags.NAME, default=None, action=_ConfigFlag, help=help, **how)


def add_train(sub: Subparsers) -> None:
    train = command(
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
    add_env(train, "the env to train on", default="rn_gym/Deploy-v1", action=_ConfigFlag)
    train.add_argument("--seed", type=flags.SEED, default=TRAINING_SEED, action=_ConfigFlag, help="seed of the run")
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
    _add_method_flags(train)
    train.add_argument("--runs", type=flags.FOLDER, default="runs", help="folder that receives new run folders")
    train.add_argument("--verbose", type=flags.VERBOSITY, default=0, help="Stable-Baselines3 verbosity: 0, 1 or 2")


def _add_method_flags(train: argparse.ArgumentParser) -> None:
    """The flags that go with one kind of method: imitation's expert and dataset, RL's starts."""
    _config_flag(
        train, "--expert", "with an imitation method: the analytic controller to imitate; None: the env task's expert"
    )
    _config_flag(
        train,
        "--dataset",
        "with an imitation method: expert-labelled episodes to start from (a Minari dataset id "
        "rn_gym/<task>/<name>-v<N> from rn-gym demos, a dataset.npz, or an imitation run folder holding one)",
    )
    _config_flag(
        train,
        "--config",
        "with ppo, sac or td3: hyperparameters from configs/NAME.yaml (e.g. ppo_finetune, ppo_residual); "
        "None: configs/<algo>.yaml",
        metavar="NAME",
    )
    _config_flag(
        train,
        "--init",
        "with ppo, sac or td3: start from this run's policy (a BC or DAgger run folder, a model zip, or "
        "pretrained:<name>), its critic warmed up first (configs' init_log_std, critic_warmup_steps)",
        metavar="RUN",
    )
    _config_flag(
        train,
        "--demos",
        "with sac or td3: preload the replay buffer with this Minari dataset of rn-gym demos",
        metavar="DATASET_ID",
    )


def _curves(args: argparse.Namespace) -> None:
    from rn_gym.agents.training.curve_figure import load_runs, seeds_phrase, write_curves

    with refusing():
        load_runs(args.runs)  # the run folders checked; the figures drawn after, outside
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


def add_curves(sub: Subparsers) -> None:
    curves = command(sub, "curves", "learning curves of run folders, by method, over seeds", _curves)
    curves.add_argument(
        "runs", type=flags.RUN_FOLDER, nargs="+", help="run folders trained with -params curve_freq:<steps>"
    )
    add_out(curves, "out/curves")
