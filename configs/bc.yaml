# Behaviour-cloning hyperparameters per env id (rl-baselines3-zoo style, as configs/ppo.yaml):
# `default` applies to every env, an env's own entries override it, `rn-gym train --algo bc
# -params key:value` overrides both (--expert and --dataset set `expert` and `dataset`). The actor
# of PPO("MlpPolicy", policy_kwargs=...) is fitted on n_demos expert episodes collected on the fly
# (with Gaussian noise demo_noise on the executed actions, the expert's own recorded; a --dataset
# adds its episodes): epochs passes, at most max_grad_steps minibatches of batch_size, Adam at
# learning_rate. log_std_init is the saved policy's (low: a PPO fine-tune then starts with little
# exploration noise). env_kwargs go to gym.make and are recorded in the run's config.yaml.
default:
  env_kwargs: {}
  expert: null  # null: the env task's expert (rn_gym.baselines.expert_for)
  expert_options: {}  # the expert's constructor options
  policy_kwargs: {net_arch: [256, 256]}
  log_std_init: -3.0
  learning_rate: 1.0e-3
  final_learning_rate: null  # a number: each fit's rate falls on a cosine from learning_rate to it
  batch_size: 256
  epochs: 20
  max_grad_steps: 4000
  n_demos: 10
  demo_noise: 0.1
  normalize: false  # true: fit the actor on standardized observations (folded into its first layer)
  torch_threads: 1
rn_gym/Inspect-v1:
  env_kwargs: {action_mode: null_space}
# the base deviation and rate components reach tens (Deploy) to hundreds (PTP) of units of
# the 0.05 deg tolerance, the joint terms stay within 1: standardized, they no longer dominate
rn_gym/Deploy-v1:
  normalize: true
rn_gym/PTP-v1:
  normalize: true
