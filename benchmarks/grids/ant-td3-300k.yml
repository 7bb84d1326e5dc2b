# Past 100k steps (RESULTS 8.2, pre-registered before any of these runs): the paper's TD3 headline,
# "learning speed up to 2.5x" on Ant, which 100k steps could not test (RESULTS 8: no run had learned
# past the untrained policy's ~980). sb3_fer.TD3 x {uniform, per, fer}, the package's td3.yml entry
# (the td3-100k protocol: eval every 5000, 10 episodes), seeds 0-2, three times the budget.
# Run: benchmarks/run_grids.sh benchmarks/grids/ant-td3-300k.yml   (checkpoints outside the work tree)
algo: td3
envs: [Ant-v5]
buffers: [uniform, per, fer]
seeds: 3
n_timesteps: 300000
eval_freq: 5000
eval_episodes: 10
conf: benchmarks/grids/conf/td3-window.yml  # td3.yml as registered: FER the window alone (RESULTS 8.10)
output: benchmarks/results/ant-td3-300k
