# Issue #37, item 1: does TD3-FER's failure on HalfCheetah-v5 (RESULTS 8: every FER seed below every
# uniform seed, 0 of 9 pairs) hold at 7 seeds? Seeds 3-6 of uniform and fer, the td3-100k protocol
# (the package's td3.yml entry, 100k steps, eval every 5000, 10 episodes), beside td3-100k's seeds 0-2.
# Reading rule (pre-registered, committed before any of these runs): `sb3-fer report` of
# benchmarks/results/td3-100k (HalfCheetah-v5, uniform and fer) and this directory, --finished-only,
# default settings (final return = mean of the last 3 evaluations, bootstrap seed 0). With 7 seeds
# against 7 (49 seed pairs): "uniform ahead, shown" (the failure holds) if FER wins at most 11 of 49
# pairs (exact one-sided Mann-Whitney p = 0.049); "FER ahead, shown" if FER wins at least 38; anything
# between is "not shown either way". Final return first, mean return over training (AUC) second.
# Run: sb3-fer bench --grid benchmarks/grids/halfcheetah-td3-100k-seeds3456.yml --jobs 2 --checkpoint-dir DIR
algo: td3
envs: [HalfCheetah-v5]
buffers: [uniform, fer]
seeds: [3, 4, 5, 6]
n_timesteps: 100000
eval_freq: 5000
eval_episodes: 10
conf: benchmarks/grids/conf/td3-window.yml  # td3.yml as registered: FER the window alone (RESULTS 8.10)
output: benchmarks/results/halfcheetah-td3-100k-seeds3456
