# The benchmark grid behind the results table of docs/site/benchmark.md (rn-gym benchmark benchmark): every
# method on the three tasks, scored on the same 50 test episodes per run (seeds 1,000,000 on).
# Budgets are each method's own configuration (configs/<algo>.yaml or the config named), cut
# where noted so that the grid fits about 4 hours of wall on 2 cores (about 8 CPU-hours).
# Five seeds for from-scratch PPO and for the best expert-started method of each task (DAgger on
# Inspect and Deploy, residual PPO on PTP, as planned; residual PPO on Inspect too, which came out
# best there), three for the others; a deterministic policy is one run.
evaluation: {episodes: 50, seed: 1000000, scenario: random}
envs: [rn_gym/Inspect-v1, rn_gym/Deploy-v1, rn_gym/PTP-v1]
seeds: 3
methods:
  controllers: {policy: controllers}
  shipped: {policy: pretrained}  # the task's shipped agent (pretrained:<task>), in its own action mode
  zero: {policy: zero}
  random: {policy: random}
  ppo: {algo: ppo, seeds: 5}  # configs/ppo.yaml: 300,000 env steps
  sac:
    algo: sac
    params: {n_timesteps: 30000}
  # the imitation methods act in the held null-space mode on Inspect and Deploy, as the shipped
  # agents do; on PTP that mode blocks every method (0% success), so they act in joint_velocity.
  # On PTP they learn from the planner, optimized_ptp, with the options of its plan pool, on the
  # pool's training episodes (seeds 3,000,000 on): with RN_GYM_PLAN_CACHE on
  # docs/results/optimized_ptp/pool/plans every plan is read, not made
  bc:
    algo: bc
    action_mode: null_space
    envs:
      rn_gym/PTP-v1:
        action_mode: joint_velocity
        params: &planner_expert
          expert: optimized_ptp
          expert_options: {duration: 25.0, settle_gain: 8.0, margin: 0.05, warm_start: true, betas: [10.0, 30.0], pace: uniform}
          episode_pool: 100
  dagger:
    algo: dagger
    action_mode: null_space
    envs:
      rn_gym/Inspect-v1: {seeds: 5}
      rn_gym/Deploy-v1: {seeds: 5}
      rn_gym/PTP-v1: {action_mode: joint_velocity, params: *planner_expert}
  # PPO fine-tuned from the DAgger clone of the same seed (configs/ppo_finetune.yaml, its
  # 100,000 steps halved)
  ppo_finetune:
    algo: ppo
    config: ppo_finetune
    init: dagger
    params: {n_timesteps: 50000}
  # SAC whose actor starts as the DAgger clone, its replay buffer holding that run's episodes
  sac_from_clone:
    algo: sac
    init: dagger
    demos: dagger
    action_mode: null_space
    envs: {rn_gym/PTP-v1: {action_mode: joint_velocity}}
    params: {n_timesteps: 15000, learning_starts: 0, critic_warmup_steps: 5000}
  # PPO learning a residual on top of the task's expert (configs/ppo_residual.yaml, halved)
  ppo_residual:
    algo: ppo
    config: ppo_residual
    params: {n_timesteps: 50000}
    envs: {rn_gym/Inspect-v1: {seeds: 5}, rn_gym/PTP-v1: {seeds: 5}}
