# Issue #37 item 6, RESULTS 8.5's held-out check of the chosen repair (fer-mix50, chosen in RESULTS 8.8
# by 8.5's rule and committed before this grid): TD3 on Walker2d-v5, beside td3-walker2d-100k.yml's
# uniform and fer. Same protocol as td3-100k. Read by benchmarks/heldout_reading.py.
#   SB3_FER_CHECKPOINTS=DIR benchmarks/run_grids.sh benchmarks/grids/td3-walker2d-heldout-100k.yml
algo: td3
envs: [Walker2d-v5]
buffers: [fer-mix50]
seeds: 3
n_timesteps: 100000
eval_freq: 5000
eval_episodes: 10
output: benchmarks/results/td3-walker2d-heldout-100k
