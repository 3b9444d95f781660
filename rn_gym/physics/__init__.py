"""Physics: the robot's parameters, its URDF, the analytic momentum model and the pybullet simulator.

The bottom layer of rn-gym: it imports nothing of the layers above (control, baselines, envs,
policies, evaluation, agents, CLI).
"""
