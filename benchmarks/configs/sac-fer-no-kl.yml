# Ablation of SAC-FER: the FER window with general sizing only (no eq. 17 local adjustment, no eq. 18
# KL term). Same values as hyperparams/sac.yml's Pendulum-v1 entry otherwise.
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
