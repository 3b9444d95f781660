algo: plan_generator
env_id: rn_gym/PTP-v1
env_kwargs: {action_mode: joint_velocity}  # the default, stated: the generated path is tracked in it
expert: optimized_ptp
kind: linear
pool: 100 planned episodes seeded 3,000,000 on, refitted on the planner's cost at 2.5 cm clearance
guard_m: 0.02
