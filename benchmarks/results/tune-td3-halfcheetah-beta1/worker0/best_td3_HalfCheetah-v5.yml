# sb3-fer tune: best of 7 completed trials of study 'td3-HalfCheetah-v5-beta1' (trial 5, mean reward 2825.33 after 50000 steps)
HalfCheetah-v5:
  n_timesteps: 1000000
  policy: MlpPolicy
  n_envs: 1
  noise_type: normal
  noise_std: 0.1
  replay_buffer_class: fer
  replay_buffer_kwargs: dict(beta1=0.1869510057683362)
  learning_rate: 0.0003
  buffer_size: 1000000
  learning_starts: 10000
  batch_size: 256
  tau: 0.005
  gamma: 0.99
  train_freq: 1
  gradient_steps: 1
  policy_kwargs: dict(net_arch=[256, 256])
