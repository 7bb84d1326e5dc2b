# Issue #37, item 2: why TD3-FER loses to uniform on HalfCheetah-v5 (RESULTS 8.3: uniform ahead, shown,
# 10 of 49 seed pairs). Seeds 0-2 of uniform and fer, the td3-100k protocol (the package's td3.yml
# entry, 100k steps, eval every 5000, 10 episodes), with `--critic-probe`: at every evaluation the
# run also writes probe/q_bias_relative, probe/critic_loss_recent, probe/critic_loss_old, probe/age and
# probe/saturation to diagnostics.csv (sb3_fer/diagnostics/critic_probe.py). The probe changes nothing
# the run learns (tests/test_critic_probe.py), so the results rows are those of an unprobed run of the
# same code on the same machine.
#
# Reading rule (pre-registered, committed before any of these runs). Per run, a measure's value is its
# mean over the evaluations at steps 20000-100000 (the first 10000 of training left out). Over the
# 9 cross-seed pairs (FER seed i against uniform seed j), a hypothesis is
#   "supported"  if FER's value lies on its side in all 9 pairs (exact one-sided Mann-Whitney p = 0.05),
#   "ruled out"  if FER's value lies on its side in at most 4 of the 9 pairs,
#   "not shown either way" between (5-8 of 9).
# The hypotheses and their sides:
#   H1 over-estimation: FER's critic over-estimates more, probe/q_bias_relative higher for FER;
#   H2 forgetting: FER's critic fits the newest rows and drifts on the old ones,
#      probe/critic_loss_old / probe/critic_loss_recent higher for FER;
#   H3 saturation: FER's policy saturates its actions more, probe/saturation higher for FER.
# probe/age is the precondition, not a hypothesis: FER's batches must be younger than uniform's in all
# 9 pairs, or the probe does not measure what the window does (then nothing else is read).
# A supported hypothesis is called an explanation only if it also orders the runs within the FER arm:
# Spearman's rho between the measure and the final return (mean of the last 3 evaluations) over the
# 3 FER runs is -1 (the seed with the most over-estimation, drift or saturation ends lowest); with 3
# runs that is descriptive, said as such. If none is supported, the result says so and names the ones
# ruled out. Whatever is read, it is reported beside the finals of these 6 runs and of td3-100k's.
# Run: SB3_FER_CHECKPOINTS=DIR benchmarks/run_grids.sh benchmarks/grids/halfcheetah-td3-100k-probe.yml
algo: td3
envs: [HalfCheetah-v5]
buffers: [uniform, fer]
seeds: 3
n_timesteps: 100000
eval_freq: 5000
eval_episodes: 10
critic_probe: true
conf: benchmarks/grids/conf/td3-window.yml  # td3.yml as registered: FER the window alone (RESULTS 8.10)
output: benchmarks/results/halfcheetah-td3-100k-probe
