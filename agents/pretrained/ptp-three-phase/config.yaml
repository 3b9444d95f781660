algo: dagger
env_id: rn_gym/PTP-v1
env_kwargs: {action_mode: joint_velocity}  # the default, stated
expert: three_phase
expert_options:
  duration: 25.0
  settle_gain: 8.0
dataset: null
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
n_demos: 10
demo_noise: 0.1
normalize: true
torch_threads: 1
n_rounds: 24
episodes_per_round: 10
beta0: 0.5
decay: 0.5
seed: 2
versions:
  rn-gym: 0.1.0
  stable-baselines3: 2.9.2
  torch: 2.13.0+cpu
  gymnasium: 1.4.0
  pybullet: 3.2.7
