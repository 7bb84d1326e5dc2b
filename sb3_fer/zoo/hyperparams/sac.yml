# SAC hyperparameters in rl-baselines3-zoo's format, keyed by env id.
# Values for MuJoCo follow the paper's Tables 2-4 (256-256, lr 3e-4, batch 256, tau 5e-3, gamma 0.99,
# buffer 1e6) with the zoo's 10k random warm-up steps. `replay_buffer_class` is a registry name
# (uniform, fer, per, ere, cer, tgeom, lap, cuer); its `replay_buffer_kwargs` apply only to that buffer.
# The `fer` entries are the package's default SAC-FER, FER's window alone (`d_kl_mid=None`, `kl_coef: 0.0`;
# benchmarks/RESULTS.md section 5). The paper's method (eq. 17 and eq. 18 on) is `--buffer fer-paper`;
# `kl_coef`, `d_kl_max`, `window_kl`, `kl_form`, `kl_scale` and `kl_diagnostics` are sb3_fer.SAC's (FER
# buffer only; `kl_diagnostics: true` logs the fer/kl_* diagnostics with the window alone, docs/algorithm.md).
# For rl_zoo3 itself use the Python modules: `-conf sb3_fer.zoo.sac` (same content, real classes).
# rl_zoo3 builds stock SB3 SAC, so that module drops kl_coef and d_kl_max: FER sampling, no KL term.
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
  learning_rate: !!float 1e-3
  learning_starts: 1000
  batch_size: 256
  replay_buffer_class: fer
  replay_buffer_kwargs: "dict(beta1=1/3, d_kl_mid=None)"
  kl_coef: 0.0
  policy_kwargs: "dict(net_arch=[64, 64])"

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
  ent_coef: 'auto'
  replay_buffer_class: fer
  replay_buffer_kwargs: "dict(beta1=1/3, d_kl_mid=None)"
  kl_coef: 0.0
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

# highway-env's racetrack: the driving stand-in for the paper's CARLA lane keeping. Continuous
# steering, occupancy-grid observation (flattened by MlpPolicy). Episodes are long (up to 1500 steps).
racetrack-v1:
  n_timesteps: !!float 1e5
  policy: 'MlpPolicy'
  learning_rate: !!float 3e-4
  buffer_size: 1000000
  learning_starts: 5000
  batch_size: 256
  tau: 0.005
  gamma: 0.99
  train_freq: 1
  gradient_steps: 1
  replay_buffer_class: fer
  replay_buffer_kwargs: "dict(beta1=1/3, d_kl_mid=None)"
  kl_coef: 0.0
  policy_kwargs: "dict(net_arch=[256, 256])"
