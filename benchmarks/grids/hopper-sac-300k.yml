# Past 100k steps (RESULTS 4.7, pre-registered before any of these runs): does the default FER's
# Hopper-v5 lead over uniform (RESULTS 5.8, final 1925 against 762 at 100k) hold at 300k steps?
# Same protocol as the 100k runs (the package's sac.yml entry, eval every 5000, 10 episodes), three
# times the budget. About 2 h a run at ~45 env steps/s: start each pair first thing in a session, since
# checkpoints do not outlive the machine they were written on.
# Run: sb3-fer bench --grid benchmarks/grids/hopper-sac-300k.yml --jobs 2
algo: sac
envs: [Hopper-v5]
buffers: [uniform, fer-window]
seeds: 3
n_timesteps: 300000
eval_freq: 5000
eval_episodes: 10
output: benchmarks/results/hopper-sac-300k
