algo: ppo
env_id: rn_gym/PTP-v1
n_timesteps: 100000
n_envs: 4
eval_freq: 10000
n_eval_episodes: 5
checkpoint_freq: 50000
torch_threads: 1
curve_freq: 10000
init: null
init_log_std: -3.0
init_episodes: 20
critic_warmup_steps: 0
demos: null
env_kwargs:
  action_mode: residual
algo_kwargs:
  policy: MlpPolicy
  n_steps: 512
  batch_size: 128
  n_epochs: 10
  learning_rate: 0.0001
  gamma: 0.995
  gae_lambda: 0.95
  clip_range: 0.1
  ent_coef: 0.0
  policy_kwargs:
    net_arch:
    - 128
    - 128
    log_std_init: -3.0
seed: 0
versions:
  rn-gym: 0.1.0
  stable-baselines3: 2.9.2
  torch: 2.13.0+cpu
  gymnasium: 1.4.0
  pybullet: 3.2.7
