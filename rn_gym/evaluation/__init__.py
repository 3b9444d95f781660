"""Evaluation: one rollout of a policy on an env and the observers that score and record it,
the paper's scenarios run on the simulator and its reaction analysis (:mod:`.paper`), with their
tables and figures.

Above the envs and policies, below the learned agents and the command line.
"""
