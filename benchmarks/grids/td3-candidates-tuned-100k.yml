# Issue #37 item 5, the third repair candidate for TD3-FER (RESULTS 8.5, pre-registered): fer-tuned,
# the window alone with beta1 0.19, the best complete trial (0.187) of the tuning study of RESULTS 8.7
# (benchmarks/tune_td3_halfcheetah_beta1.sh) rounded to 2 significant digits. Defined, and this grid
# committed, once the study held its 16 finished trials (it ended with 17) and before any run here.
# Same protocol as td3-candidates-100k.yml and td3-100k; read with them by RESULTS 8.5's rule.
#   SB3_FER_CHECKPOINTS=DIR benchmarks/run_grids.sh benchmarks/grids/td3-candidates-tuned-100k.yml
algo: td3
envs: [HalfCheetah-v5, Hopper-v5]
buffers: [fer-tuned]
seeds: 3
n_timesteps: 100000
eval_freq: 5000
eval_episodes: 10
output: benchmarks/results/td3-candidates-tuned-100k
