algo: sac
env_id: rn_gym/Deploy-v1
n_timesteps: 15000
n_envs: 1
eval_freq: 5000
n_eval_episodes: 5
checkpoint_freq: 25000
torch_threads: 1
curve_freq: 5000
init: pretrained:deploy
init_log_std: -3.0
init_episodes: 20
critic_warmup_steps: 5000
demos: null
env_kwargs:
  action_mode: null_space
algo_kwargs:
  policy: MlpPolicy
  learning_rate: 0.0003
  buffer_size: 300000
  batch_size: 256
  learning_starts: 0
  gamma: 0.99
  tau: 0.005
  train_freq: 1
  gradient_steps: 1
  policy_kwargs:
    net_arch:
    - 256
    - 256
    use_sde: false
init_env_steps: 3682
seed: 0
versions:
  rn-gym: 0.1.0
  stable-baselines3: 2.9.2
  torch: 2.13.0+cpu
  gymnasium: 1.4.0
  pybullet: 3.2.7
