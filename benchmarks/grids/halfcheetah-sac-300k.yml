# Past 100k steps (RESULTS 4.7, pre-registered before any of these runs; issue #34 item 4): at 100k one
# seed in three of every SAC-FER arm on HalfCheetah-v5 stalls near 1400 (RESULTS 5.12). Does the stall
# persist or recover by 300k? Uniform against the default FER (the window alone), the package's sac.yml
# entry, eval every 5000, 10 episodes, three times 5.12's budget. About 1.5-2 h a run: one pair a session,
# started first (grids README).
# Run: benchmarks/run_grids.sh benchmarks/grids/halfcheetah-sac-300k.yml   (checkpoints outside the work tree)
algo: sac
envs: [HalfCheetah-v5]
buffers: [uniform, fer-window]
seeds: 3
n_timesteps: 300000
eval_freq: 5000
eval_episodes: 10
output: benchmarks/results/halfcheetah-sac-300k
