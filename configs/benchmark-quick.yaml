# The benchmark grid at a smoke-test budget: the methods of configs/benchmark.yaml, one seed each,
# a few thousand env steps, 5 test episodes (rn-gym benchmark benchmark-quick). Its figures say
# nothing about the methods; it shows that the whole grid runs, end to end, in minutes.
evaluation: {episodes: 5, seed: 1000000, scenario: random}
envs: [rn_gym/Inspect-v1, rn_gym/Deploy-v1, rn_gym/PTP-v1]
seeds: 1
methods:
  controllers: {policy: controllers}
  shipped: {policy: pretrained}  # the task's shipped agent (pretrained:<task>), in its own action mode
  zero: {policy: zero}
  random: {policy: random}
  ppo:
    algo: ppo
    params: {n_timesteps: 2048, n_envs: 2, n_steps: 512, eval_freq: 2048, n_eval_episodes: 1}
  sac:
    algo: sac
    params: {n_timesteps: 600, learning_starts: 300, eval_freq: 600, n_eval_episodes: 1}
  # on PTP the imitation methods learn from the planner, as in configs/benchmark.yaml (its first
  # training episodes planned once, then read from the plan cache)
  bc:
    algo: bc
    params: {n_demos: 2, epochs: 2, max_grad_steps: 100}
    action_mode: null_space
    envs:
      rn_gym/PTP-v1:
        action_mode: joint_velocity
        params: &planner_expert
          expert: optimized_ptp
          expert_options: {duration: 25.0, settle_gain: 8.0, margin: 0.05, warm_start: true, betas: [10.0, 30.0], pace: uniform}
          episode_pool: 2
  dagger:
    algo: dagger
    params: {n_demos: 1, n_rounds: 1, episodes_per_round: 1, epochs: 2, max_grad_steps: 100}
    action_mode: null_space
    envs: {rn_gym/PTP-v1: {action_mode: joint_velocity, params: *planner_expert}}
  ppo_finetune:
    algo: ppo
    config: ppo_finetune
    init: dagger
    params: {n_timesteps: 2048, n_envs: 2, n_steps: 512, critic_warmup_steps: 1024, eval_freq: 2048, n_eval_episodes: 1, curve_freq: 0}
  sac_from_clone:
    algo: sac
    init: dagger
    demos: dagger
    action_mode: null_space
    envs: {rn_gym/PTP-v1: {action_mode: joint_velocity}}
    params: {n_timesteps: 600, learning_starts: 0, critic_warmup_steps: 300, init_episodes: 1, eval_freq: 600, n_eval_episodes: 1}
  ppo_residual:
    algo: ppo
    config: ppo_residual
    params: {n_timesteps: 2048, n_envs: 2, n_steps: 512, eval_freq: 2048, n_eval_episodes: 1, curve_freq: 0}
