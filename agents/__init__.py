"""Learned agents: Stable-Baselines3 training and evaluation (installed as ``rn_gym.agents``).

One subpackage per job: ``training`` (RL runs), ``imitation`` (behaviour cloning and DAgger of
the analytic experts), ``datasets`` (expert-labelled episodes, Minari), ``benchmark`` (the grid
on Ray and its aggregates), ``scoring`` (policies evaluated, side by side, on video, under model
error) and ``pretrained`` (the shipped agents); ``algos`` (the maps of RL algorithms and of
imitation methods) and ``signals`` serve them all. The old flat modules (``rn_gym.agents.train``
and the like) still import, with a ``DeprecationWarning``, for one version (``deprecated``).
Needs the ``train`` extra (stable-baselines3, torch, tensorboard); datasets the ``demos`` extra.
"""
