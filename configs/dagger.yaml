# DAgger hyperparameters per env id (rl-baselines3-zoo style, as configs/ppo.yaml): `default`
# applies to every env, an env's own entries override it, `rn-gym train --algo dagger -params
# key:value` overrides both (--expert and --dataset set `expert` and `dataset`). Round 0 clones
# n_demos expert episodes (with Gaussian noise demo_noise on the executed actions, the expert's
# own recorded); each of the n_rounds rounds then runs episodes_per_round episodes of the mixture
# policy (the expert acts with probability beta0 * decay**i in round i = 0, 1, ...), labels every
# visited state with the expert's action and fits the actor again on the aggregate: epochs
# passes, at most max_grad_steps minibatches of batch_size, Adam at learning_rate. policy_kwargs
# go to PPO("MlpPolicy", ...); log_std_init is the saved policy's (low: a PPO fine-tune then starts
# with little exploration noise). env_kwargs go to gym.make and are recorded in the run's
# config.yaml: rn-gym evaluate scores the run on that same env.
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
  max_grad_steps: 2000
  n_demos: 10
  demo_noise: 0.1
  n_rounds: 8
  episodes_per_round: 10
  beta0: 0.5
  decay: 0.5
  normalize: false  # true: fit the actor on standardized observations (folded into its first layer)
  torch_threads: 1
# the held null-space mode makes the base reaction impossible: the clone only tracks the camera
rn_gym/Inspect-v1:
  env_kwargs: {action_mode: null_space}
# the base deviation and rate components reach tens (Deploy) to hundreds (PTP) of units of
# the 0.05 deg tolerance, the joint terms stay within 1: standardized, they no longer dominate
rn_gym/Deploy-v1:
  normalize: true
# three_phase planned over the whole 30 s arrives with 1.3 s to spare, and a clone that lags
# behind it is truncated short of the goal: the expert plans to arrive 5 s early instead (the
# same path, so the same base reaction). Once there, its feedback holds the goal 4x harder than
# along the path: a clone's regression error then leaves a quarter of the offset from the goal.
# The clone needs many rounds of its own states near the goal (45% of the validation episodes
# after 8 rounds, 85-90% after 20), and a fit precise enough there (more gradient steps, the rate
# decayed within each fit)
rn_gym/PTP-v1:
  normalize: true
  expert_options: {duration: 25.0, settle_gain: 8.0}
  n_rounds: 24
  epochs: 40
  max_grad_steps: 8000
  final_learning_rate: 1.0e-4
