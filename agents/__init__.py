"""Learned agents: Stable-Baselines3 training and evaluation (installed as ``rn_gym.agents``).

One subpackage per job: ``training`` (RL runs), ``imitation`` (behaviour cloning and DAgger of
the analytic experts), ``datasets`` (expert-labelled episodes, Minari), ``benchmark`` (the grid
on Ray and its aggregates), ``scoring`` (policies evaluated, side by side, on video, under model
error) and ``pretrained`` (the shipped agents); ``algos`` (the maps of RL algorithms and of
imitation methods) and ``signals`` serve them all. The old flat modules (``rn_gym.agents.train``
and the like) still import, with a ``DeprecationWarning``, for one version (served by
:func:`rn_gym.util.deprecated.moved_modules`, no file left at the old path).
Needs the ``train`` extra (stable-baselines3, torch, tensorboard); datasets the ``demos`` extra.
"""

from rn_gym.util.deprecated import moved_modules

moved_modules(
    __name__,
    {
        "benchmark_grid": "rn_gym.agents.benchmark.grid",
        "benchmark_results": "rn_gym.agents.benchmark.results",
        "benchmark_run": "rn_gym.agents.benchmark.run",
        "config": "rn_gym.agents.training.config",
        "curve": "rn_gym.agents.training.learning_curve",
        "curves": "rn_gym.agents.training.curve_figure",
        "dataset": "rn_gym.agents.datasets.aggregate",
        "demos": "rn_gym.agents.datasets.minari_demos",
        "enjoy": "rn_gym.agents.scoring.enjoy",
        "evaluate": "rn_gym.agents.scoring.evaluate",
        "expert_start": "rn_gym.agents.training.expert_start",
        "model_error_comparison": "rn_gym.agents.scoring.model_error_comparison",
        "policy_spec": "rn_gym.agents.scoring.resolver",
        "ray_cluster": "rn_gym.agents.benchmark.ray_cluster",
        "run_folder": "rn_gym.agents.training.run_folder",
        "side_by_side": "rn_gym.agents.scoring.side_by_side",
        "train": "rn_gym.agents.training.train",
    },
)
