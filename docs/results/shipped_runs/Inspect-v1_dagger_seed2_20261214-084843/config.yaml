algo: dagger
env_id: rn_gym/Inspect-v1
env_kwargs:
  action_mode: null_space
  model_error: 0.2
expert: rns_inspection
expert_options: {}
dataset: /work/main/runs/Inspect-v1_dagger_seed1_20261214-081921/dataset.npz
policy_kwargs:
  net_arch:
  - 256
  - 256
log_std: -3.0
learning_rate: 0.001
final_learning_rate: 0.0001
batch_size: 256
epochs: 40
max_grad_steps: 8000
n_demos: 0
demo_noise: 0.1
normalize: false
torch_threads: 1
n_rounds: 16
episodes_per_round: 20
beta0: 0.5
decay: 0.5
seed: 2
versions:
  rn-gym: 0.1.0
  stable-baselines3: 2.9.2
  torch: 2.13.0+cpu
  gymnasium: 1.4.0
  pybullet: 3.2.7
