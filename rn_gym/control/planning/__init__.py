"""Planning joint paths on the analytic model: the quintic lines, the reactionless fold and the
paper's three-phase path (``joint_paths``); the base rotation a path leaves and its gradient
(``path_reaction``); the optimised PTP's cost (``path_optimization``), planner (``ptp_planner``)
and plans on disk (``plan_cache``)."""
