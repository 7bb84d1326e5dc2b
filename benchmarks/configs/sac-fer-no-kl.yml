# Ablation of SAC-FER: the FER window with general sizing only (no eq. 17 local adjustment, no eq. 18
# KL term). Same values as the matching hyperparams/sac.yml entry otherwise.
Pendulum-v1:
  n_timesteps: 20000
  policy: 'MlpPolicy'
  learning_rate: !!float 1e-3
  learning_starts: 1000
  batch_size: 256
  replay_buffer_class: fer
  replay_buffer_kwargs: "dict(beta1=1/3, d_kl_mid=None)"
  kl_coef: 0.0
  d_kl_max: 5.0
  policy_kwargs: "dict(net_arch=[64, 64])"

Hopper-v5: &mujoco
  n_timesteps: !!float 1e6
  policy: 'MlpPolicy'
  learning_rate: !!float 3e-4
  buffer_size: 1000000
  learning_starts: 10000
  batch_size: 256
  tau: 0.005
  gamma: 0.99
  train_freq: 1
  gradient_steps: 1
  ent_coef: 'auto'
  replay_buffer_class: fer
  replay_buffer_kwargs: "dict(beta1=1/3, d_kl_mid=None)"
  kl_coef: 0.0
  d_kl_max: 5.0
  policy_kwargs: "dict(net_arch=[256, 256])"

HalfCheetah-v5:
  <<: *mujoco
