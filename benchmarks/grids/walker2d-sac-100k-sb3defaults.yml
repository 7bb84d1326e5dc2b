# Issue #23, item 5's open difference (RESULTS 9.2): the independent check that found the default FER
# below uniform on Walker2d-v5 (mean return over training 409 vs 554) used SB3's SAC defaults, which
# are the package's sac.yml entry except `learning_starts` (SB3's 100 against the entry's 10000).
# Same protocol as walker2d-sac-100k-seeds34 with that one change, seeds 0-4; read as pre-registered in
# RESULTS 9.2 before any of these runs.
# Run: sb3-fer bench --grid benchmarks/grids/walker2d-sac-100k-sb3defaults.yml --jobs 2
algo: sac
envs: [Walker2d-v5]
buffers: [uniform, fer-window]
seeds: 5
n_timesteps: 100000
eval_freq: 5000
eval_episodes: 10
params: ["learning_starts:100"]
output: benchmarks/results/walker2d-sac-100k-sb3defaults
