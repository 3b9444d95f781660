"""Learned agents: Stable-Baselines3 training and evaluation (installed as ``rn_gym.agents``).

Needs the ``train`` extra (stable-baselines3, torch).
"""
