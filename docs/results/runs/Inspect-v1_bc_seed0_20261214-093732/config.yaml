algo: bc
env_id: rn_gym/Inspect-v1
env_kwargs:
  action_mode: null_space
expert: rns_inspection
expert_options: {}
dataset: null
policy_kwargs:
  net_arch:
  - 256
  - 256
log_std: -3.0
learning_rate: 0.001
final_learning_rate: null
batch_size: 256
epochs: 20
max_grad_steps: 4000
n_demos: 10
demo_noise: 0.1
normalize: false
torch_threads: 1
seed: 0
versions:
  rn-gym: 0.1.0
  stable-baselines3: 2.9.2
  torch: 2.13.0+cpu
  gymnasium: 1.4.0
  pybullet: 3.2.7
