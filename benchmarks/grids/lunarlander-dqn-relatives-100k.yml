# Issue #23, item 5 ("if time allows"): sb3_fer.DQN x {lap, cuer} on LunarLander-v3 at 100k steps,
# seeds 0-2, the package's dqn.yml entry, next to the uniform, PER and FER runs of RESULTS section 6.2
# (benchmarks/results/lunarlander-dqn-100k/shard*), with the same protocol and report threshold (200).
# Run: sb3-fer bench --grid benchmarks/grids/lunarlander-dqn-relatives-100k.yml --jobs 2
algo: dqn
envs: [LunarLander-v3]
buffers: [lap, cuer]
seeds: 3
n_timesteps: 100000
eval_freq: 5000
eval_episodes: 10
output: benchmarks/results/lunarlander-dqn-relatives-100k
