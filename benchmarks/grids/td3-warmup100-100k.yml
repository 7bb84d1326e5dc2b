# Issue #37 item 3's follow-up (RESULTS 9.2 -> 8.6): does FER's edge over uniform depend on the 10k
# random warm-up steps of the package's entries? On Walker2d SAC it does (9.2: FER ahead with the
# entry's 10000, uniform ahead with SB3's 100). Here the same change on the TD3 development tasks of
# item 5: the td3-100k protocol (td3.yml entries, 100k steps, eval every 5000, 10 episodes, seeds 0-2)
# with `learning_starts` 100, uniform and the default `fer`, against td3-100k's runs of the same seeds
# (learning_starts 10000). Read as pre-registered in RESULTS 8.6, committed before any of these runs.
#   SB3_FER_CHECKPOINTS=DIR benchmarks/run_grids.sh benchmarks/grids/td3-warmup100-100k.yml
algo: td3
envs: [HalfCheetah-v5, Hopper-v5]
buffers: [uniform, fer]
seeds: 3
n_timesteps: 100000
eval_freq: 5000
eval_episodes: 10
params: ["learning_starts:100"]
conf: benchmarks/grids/conf/td3-window.yml  # td3.yml as registered: FER the window alone (RESULTS 8.10)
output: benchmarks/results/td3-warmup100-100k
