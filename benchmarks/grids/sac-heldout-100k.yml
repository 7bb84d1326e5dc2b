# Issue #37 item 6, RESULTS 8.5's held-out check of the chosen repair (fer-mix50, chosen in RESULTS 8.8):
# SAC on HalfCheetah-v5 and Hopper-v5, against RESULTS 5's uniform and fer-window runs (the package's
# sac.yml entries, 100k steps, eval every 5000, 10 episodes). Read by benchmarks/heldout_reading.py.
#   SB3_FER_CHECKPOINTS=DIR benchmarks/run_grids.sh benchmarks/grids/sac-heldout-100k.yml
algo: sac
envs: [HalfCheetah-v5, Hopper-v5]
buffers: [fer-mix50]
seeds: 3
n_timesteps: 100000
eval_freq: 5000
eval_episodes: 10
output: benchmarks/results/sac-heldout-100k
