"""Learned agents: Stable-Baselines3 training and evaluation (installed as ``rn_gym.agents``).

``algos`` (the maps of RL algorithms and of imitation methods), ``config`` (hyperparameters,
checked whole before a run starts), ``run_folder`` (the files of a run), ``train`` (train and
resume), ``dataset`` (expert-labelled episodes), ``demos`` (Minari datasets of the controllers),
``imitation`` (behaviour cloning and DAgger of the analytic experts), ``expert_start`` (RL
started from a clone, replay buffers preloaded with demonstrations), ``curve`` and ``curves``
(learning curves on fixed validation episodes), ``evaluate`` and ``pretrained`` (the shipped
agents), ``model_error_comparison`` (where a gain under model error comes from).
Needs the ``train`` extra (stable-baselines3, torch, tensorboard); datasets the ``demos`` extra.
"""
