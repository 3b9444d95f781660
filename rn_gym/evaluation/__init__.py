"""Evaluation: scoring policies on the envs, running controllers on the paper's scenarios, the
reaction analysis and the model-error study, with their tables and figures.

Above the envs and policies, below the learned agents and the command line.
"""
