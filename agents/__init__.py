"""Learned agents: Stable-Baselines3 training and evaluation (installed as ``rn_gym.agents``).

``algos`` (the maps of RL algorithms and of imitation methods), ``config`` (hyperparameters,
checked whole before a run starts), ``run_folder`` (the files of a run), ``train`` (train and
resume), ``imitation`` (behaviour cloning and DAgger of the analytic experts), ``curve`` and
``curves`` (learning curves on fixed validation episodes), ``evaluate`` and ``pretrained`` (the
shipped agents).
Needs the ``train`` extra (stable-baselines3, torch, tensorboard).
"""
