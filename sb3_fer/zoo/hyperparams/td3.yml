# TD3 hyperparameters in rl-baselines3-zoo's format, keyed by env id. MuJoCo values follow the paper's
# tables (256-256, lr 3e-4 as in its SAC table, batch 256, buffer 1e6) and the TD3 defaults
# (exploration noise N(0, 0.1), policy delay 2). FER without KL for TD3 (paper Section IV-D), with half
# of each batch drawn uniformly over all rows (`uniform_share=0.5`, the `fer-mix50` variant): the window
# alone lost to uniform on HalfCheetah-v5 (benchmarks/RESULTS.md 8.3); the mix was chosen on HalfCheetah
# and Hopper (8.8) and held out on Walker2d (8.10). `--buffer fer-window` is the window alone.
# For rl_zoo3 itself use `-conf sb3_fer.zoo.td3`.
#
# The other samplers take the same place in an entry (their defaults shown; `--buffer NAME` on the
# command line switches an entry to them with these defaults):
#   replay_buffer_class: per   replay_buffer_kwargs: "dict(alpha=0.6, beta0=0.4, eps=1e-6)"
#   replay_buffer_class: ere   replay_buffer_kwargs: "dict(eta0=0.994, c_min=5000, updates_per_cycle=1000)"
#                              (anneal_timesteps defaults to the run's n_timesteps)
#   replay_buffer_class: cer   (no arguments)
#   replay_buffer_class: tgeom replay_buffer_kwargs: "dict(alpha=4.0)"
#   replay_buffer_class: lap   replay_buffer_kwargs: "dict(alpha=0.4, min_priority=1.0)"
#   replay_buffer_class: cuer  replay_buffer_kwargs: "dict(psi=None)"  (psi None: the batch size)

Pendulum-v1:
  n_timesteps: 20000
  policy: 'MlpPolicy'
  gamma: 0.98
  buffer_size: 200000
  learning_starts: 1000
  noise_type: 'normal'
  noise_std: 0.1
  gradient_steps: 1
  train_freq: 1
  learning_rate: !!float 1e-3
  replay_buffer_class: fer
  replay_buffer_kwargs: "dict(beta1=1/3, d_kl_mid=None, uniform_share=0.5)"
  policy_kwargs: "dict(net_arch=[400, 300])"

InvertedDoublePendulum-v5: &mujoco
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
  noise_type: 'normal'
  noise_std: 0.1
  replay_buffer_class: fer
  replay_buffer_kwargs: "dict(beta1=1/3, d_kl_mid=None, uniform_share=0.5)"
  policy_kwargs: "dict(net_arch=[256, 256])"

Hopper-v5:
  <<: *mujoco

Walker2d-v5:
  <<: *mujoco

HalfCheetah-v5:
  <<: *mujoco

Ant-v5:
  <<: *mujoco

Humanoid-v5:
  <<: *mujoco
  n_timesteps: !!float 2e6

racetrack-v1:
  <<: *mujoco
  n_timesteps: !!float 1e5
  learning_starts: 5000
