"""Control tools on the analytic model: the reaction null space (eqs. 4, 5, 7, 8), joint paths
and the optimised PTP planner (``planning``), the tasks' references, what a controller reads
(``ControlInput``) and the paper's scenarios.

Above physics, below the controllers of ``rn_gym.baselines``. The planning modules' old paths
(``rn_gym.control.ptp_planner`` and the like) still import, with a ``DeprecationWarning``, for
one version.
"""

from rn_gym.util.deprecated import moved_modules

moved_modules(
    __name__,
    {
        name: f"rn_gym.control.planning.{name}"
        for name in ("joint_paths", "path_optimization", "path_reaction", "plan_cache", "ptp_planner")
    },
)
