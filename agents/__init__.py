"""Learned agents: Stable-Baselines3 training and evaluation (installed as ``rn_gym.agents``).

``algos`` (the one map of algorithms), ``config`` (hyperparameters, checked whole before a run
starts), ``run_folder`` (the files of a run), ``train`` (train and resume) and ``evaluate``.
Needs the ``train`` extra (stable-baselines3, torch, tensorboard).
"""
