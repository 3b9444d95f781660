"""Control tools on the analytic model: the reaction null space (eqs. 4, 5, 7, 8), joint paths
and the optimised PTP planner (``planning``), the tasks' references, what a controller reads
(``ControlInput``) and the paper's scenarios.

Above physics, below the controllers of ``rn_gym.baselines``.
"""
