# Residual RL (`rn-gym train --algo ppo --config ppo_residual`): in the residual action mode the
# env executes the task's expert controller plus residual_scale times the action, so a policy
# whose actions are zero is the expert. PPO's action head starts near zero (SB3's orthogonal
# initialisation with gain 0.01) and its exploration noise small (log_std_init), so learning
# starts from the expert's behaviour and the residual learns what the expert leaves: the base
# deviation its nominal model misses, the goal it reaches late.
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
  policy_kwargs: {net_arch: [128, 128], log_std_init: -3.0}
  env_kwargs: {action_mode: residual}
  eval_freq: 10000
  n_eval_episodes: 5
  checkpoint_freq: 50000
  curve_freq: 10000
  torch_threads: 1
rn_gym/Inspect-v1: {}
rn_gym/Deploy-v1: {}
rn_gym/PTP-v1:
  gamma: 0.995
