# racetrack-v1 at a 2-core budget: the package's hyperparams/sac.yml entry with two changes, the same
# for every sampler. Episodes are cut at 200 steps (40 s of driving) instead of highway-env's 1500, so
# that 5-episode evaluations of a policy that stays on the road cost ~1000 env steps rather than 7500;
# and learning starts after 1000 uniform warm-up steps instead of 5000, so that a 25k-step run has
# 24k gradient steps. `bench` swaps the buffer per run; kl_coef/d_kl_max apply only with `fer`.
racetrack-v1:
  n_timesteps: 25000
  policy: 'MlpPolicy'
  env_wrapper:
    - gymnasium.wrappers.TimeLimit:
        max_episode_steps: 200
  learning_rate: !!float 3e-4
  buffer_size: 1000000
  learning_starts: 1000
  batch_size: 256
  tau: 0.005
  gamma: 0.99
  train_freq: 1
  gradient_steps: 1
  replay_buffer_class: fer
  replay_buffer_kwargs: "dict(beta1=1/3, d_kl_mid=1.0)"
  kl_coef: 1.0
  d_kl_max: 5.0
  policy_kwargs: "dict(net_arch=[256, 256])"
