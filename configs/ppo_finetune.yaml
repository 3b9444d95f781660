# PPO started from an imitation run's policy (`rn-gym train --algo ppo --config ppo_finetune
# --init RUN`): the actor is the clone's (policy_kwargs must give the clone's net_arch), its
# log_std starts at init_log_std (little exploration noise), and for critic_warmup_steps env
# steps only the value function learns, so the first updates do not wreck the clone. A smaller
# learning rate and clip range than from scratch keep the fine-tune near it. The action mode is
# the clone's: the shipped clones act in the held null_space mode on Inspect and Deploy.
default:
  n_timesteps: 100000
  n_envs: 4
  policy: MlpPolicy
  n_steps: 512
  batch_size: 128
  n_epochs: 10
  learning_rate: 1.0e-4
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.1
  ent_coef: 0.0
  policy_kwargs: {net_arch: [256, 256]}
  init_log_std: -3.0
  critic_warmup_steps: 20000
  eval_freq: 10000
  n_eval_episodes: 5
  checkpoint_freq: 50000
  curve_freq: 10000
  torch_threads: 1
rn_gym/Inspect-v1:
  env_kwargs: {action_mode: null_space}
rn_gym/Deploy-v1:
  env_kwargs: {action_mode: null_space}
rn_gym/PTP-v1:
  gamma: 0.995
