# Issue #22: sb3_fer.TD3 x {uniform, per, fer} on MuJoCo at 100k steps, seeds 0-2, with the package's
# td3.yml entries (the paper's settings), as RESULTS sections 4-5 ran SAC.
# Run: sb3-fer bench --grid benchmarks/grids/td3-100k.yml --jobs 2
algo: td3
envs: [Hopper-v5, HalfCheetah-v5, Ant-v5]
buffers: [uniform, per, fer]
seeds: 3
n_timesteps: 100000
eval_freq: 5000
eval_episodes: 10
conf: benchmarks/grids/conf/td3-window.yml  # td3.yml as registered: FER the window alone (RESULTS 8.10)
output: benchmarks/results/td3-100k
