# Issue #23, item 5: did the path of the existing uniform, PER and default-FER SAC runs change since they
# ran? The first 5000 updates of seed 0 on Hopper-v5, to compare row by row with
# benchmarks/results/hopper-sac-100k (uniform, per) and hopper-sac-100k-variants (fer-window).
# RESULTS section 9.1 reads it, with the same grid run at commit aa45210 and under mujoco 4.0.1.
# Run: sb3-fer bench --grid benchmarks/grids/hopper-sac-15k-pathcheck.yml
algo: sac
envs: [Hopper-v5]
buffers: [uniform, per, fer-window]
seeds: [0]
n_timesteps: 15000
eval_freq: 5000
eval_episodes: 10
output: benchmarks/results/hopper-sac-15k-pathcheck/head
