# Issue #37 item 5: the repair candidates for TD3-FER on the development tasks, named and committed
# (RESULTS 8.5, pre-registered) before any of their runs. Both keep the default window (beta1 = 1/3)
# and draw a share of every batch uniformly over all rows (FERReplayBuffer's uniform_share), the repair
# that RESULTS 8.4's probe points at: FER's critic drifts on the rows its window leaves out.
#   fer-mix50: half of each batch uniform;  fer-mix25: a quarter.
# Same protocol as td3-100k (the package's td3.yml entries, 100k steps, eval every 5000, 10 episodes,
# seeds 0-2), whose uniform, per and fer runs are the baselines. The third candidate, fer-tuned (beta1
# from benchmarks/tune_td3_halfcheetah_beta1.sh's study), gets its own grid once the study is done.
# Read by RESULTS 8.5's rule. Run:
#   SB3_FER_CHECKPOINTS=DIR benchmarks/run_grids.sh benchmarks/grids/td3-candidates-100k.yml
algo: td3
envs: [HalfCheetah-v5, Hopper-v5]
buffers: [fer-mix50, fer-mix25]
seeds: 3
n_timesteps: 100000
eval_freq: 5000
eval_episodes: 10
output: benchmarks/results/td3-candidates-100k
