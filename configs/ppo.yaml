# PPO hyperparameters per env id (rl-baselines3-zoo style). `default` applies to every env;
# an env's own entries override it; `rn-gym train -params key:value` overrides both.
# Keys other than n_envs, n_timesteps, eval_freq, n_eval_episodes, checkpoint_freq, checkpoint_s
# (wall seconds between checkpoints at most), env_kwargs and torch_threads go to
# stable_baselines3.PPO(...); a key that is no argument of it is refused
# before the run starts, with the closest names suggested. env_kwargs go to gym.make and are
# recorded in the run's config.yaml: rn-gym evaluate scores the run on that same env.
default:
  n_timesteps: 300000
  n_envs: 4
  policy: MlpPolicy
  n_steps: 512
  batch_size: 128
  n_epochs: 10
  learning_rate: 3.0e-4
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs: {net_arch: [128, 128], log_std_init: -1.0}
  eval_freq: 20000
  n_eval_episodes: 5
  checkpoint_freq: 50000
  torch_threads: 1
rn_gym/Inspect-v1: {}
rn_gym/Deploy-v1: {}
rn_gym/PTP-v1:
  gamma: 0.995
