# Issue #37 item 6 and Table 1's missing TD3 cell: TD3 on Walker2d-v5, uniform and the default FER, the
# baselines of RESULTS 8.5's held-out check. They do not depend on which candidate is chosen (the choice
# reads the development tasks only, by a committed rule), so they run before it; the chosen candidate's
# runs go into benchmarks/results/td3-walker2d-heldout-100k once the choice is committed.
# Same protocol as td3-100k (the package's td3.yml entries, 100k steps, eval every 5000, 10 episodes).
#   SB3_FER_CHECKPOINTS=DIR benchmarks/run_grids.sh benchmarks/grids/td3-walker2d-100k.yml
algo: td3
envs: [Walker2d-v5]
buffers: [uniform, fer]
seeds: 3
n_timesteps: 100000
eval_freq: 5000
eval_episodes: 10
conf: benchmarks/grids/conf/td3-window.yml  # td3.yml as registered: FER the window alone (RESULTS 8.10)
output: benchmarks/results/td3-walker2d-100k
