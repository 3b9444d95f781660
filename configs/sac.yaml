# SAC hyperparameters per env id (see ppo.yaml for the layout).
# n_timesteps must exceed learning_starts (the random-action warm-up); checkpoints, final and
# interrupted models are saved with their replay buffer, so a run resumes where it stopped.
default:
  n_timesteps: 50000
  n_envs: 1
  policy: MlpPolicy
  learning_rate: 3.0e-4
  buffer_size: 300000
  batch_size: 256
  learning_starts: 2000
  gamma: 0.99
  tau: 0.005
  train_freq: 1
  gradient_steps: 1
  policy_kwargs: {net_arch: [256, 256]}
  eval_freq: 10000
  n_eval_episodes: 5
  checkpoint_freq: 25000
  torch_threads: 1
rn_gym/Inspect-v1: {}
rn_gym/Deploy-v1: {}
rn_gym/PTP-v1:
  gamma: 0.995
