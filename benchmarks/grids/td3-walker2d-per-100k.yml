# Table 1's TD3-PER cell on Walker2d-v5 (RESULTS 8.11, read by the rule committed there before any run of
# this grid): TD3 with PER, beside td3-walker2d-100k.yml's uniform and fer (the window alone) and
# td3-walker2d-heldout-100k.yml's fer-mix50. Same protocol as td3-100k (the package's td3.yml entries,
# 100k steps, eval every 5000, 10 episodes). 3 runs, about 20-25 min each.
#   SB3_FER_CHECKPOINTS=DIR benchmarks/run_grids.sh benchmarks/grids/td3-walker2d-per-100k.yml
algo: td3
envs: [Walker2d-v5]
buffers: [per]
seeds: 3
n_timesteps: 100000
eval_freq: 5000
eval_episodes: 10
output: benchmarks/results/td3-walker2d-per-100k
