# Every committed report folder and figure, and the sb3-fer argv that writes it (run from the repository root).
# `python benchmarks/regenerate.py` reruns them (`--check`: compares, writes nothing); tests/test_regenerate.py
# checks that this holds every command RESULTS.md quotes, as bash expands it, and every committed report folder.
# Comments: the RESULTS.md section that quotes the command.

# RESULTS 3
benchmarks/figures/sampling_frequency.png:
- sampling-frequency
- -N
- '100000'
- -b
- '32'
- --samplers
- ere
- cer
- per
- lap
- cuer
- tgeom
- -o
- benchmarks/figures/sampling_frequency.png
# RESULTS 4.1
benchmarks/results/pendulum-sac-20k/report:
- report
- benchmarks/results/pendulum-sac-20k
- -o
- benchmarks/results/pendulum-sac-20k/report
# RESULTS 4.1
benchmarks/results/pendulum-sac-20k-fer-no-kl/report:
- report
- benchmarks/results/pendulum-sac-20k-fer-no-kl
- -o
- benchmarks/results/pendulum-sac-20k-fer-no-kl/report
- --threshold
- Pendulum-v1=-161.755
# RESULTS 4.2
benchmarks/results/hopper-sac-100k/report:
- report
- benchmarks/results/hopper-sac-100k
- -o
- benchmarks/results/hopper-sac-100k/report
# RESULTS 4.3
benchmarks/results/halfcheetah-sac-100k/report:
- report
- benchmarks/results/halfcheetah-sac-100k
- -o
- benchmarks/results/halfcheetah-sac-100k/report
# RESULTS 4.4
benchmarks/results/mujoco-sac-100k-report:
- report
- benchmarks/results/hopper-sac-100k
- benchmarks/results/halfcheetah-sac-100k
- -o
- benchmarks/results/mujoco-sac-100k-report
# RESULTS 4.5
benchmarks/results/racetrack-sac-25k/report:
- report
- benchmarks/results/racetrack-sac-25k/shard0
- benchmarks/results/racetrack-sac-25k/shard1
- -o
- benchmarks/results/racetrack-sac-25k/report
# RESULTS 5.1
benchmarks/results/pendulum-sac-20k-variants/report:
- report
- benchmarks/results/pendulum-sac-20k
- benchmarks/results/pendulum-sac-20k-variants
- benchmarks/results/pendulum-sac-20k-repair
- benchmarks/results/pendulum-sac-20k-repair-weak
- --buffers
- uniform
- fer-paper
- fer-window
- fer-eq17
- fer-eq18
- fer-window-narrow
- fer-robust
- fer-weak-kl
- --threshold
- Pendulum-v1=-161.755
- -o
- benchmarks/results/pendulum-sac-20k-variants/report
# RESULTS 5.2
benchmarks/results/racetrack-sac-25k-variants/report:
- report
- benchmarks/results/racetrack-sac-25k/shard0
- benchmarks/results/racetrack-sac-25k/shard1
- benchmarks/results/racetrack-sac-25k-variants/shard0
- benchmarks/results/racetrack-sac-25k-variants/shard1
- benchmarks/results/racetrack-sac-25k-repair
- benchmarks/results/racetrack-sac-25k-repair/seed2
- --buffers
- uniform
- fer
- fer-window
- fer-window-narrow
- fer-eq17
- fer-eq18
- fer-weak-kl
- --finished-only
- -o
- benchmarks/results/racetrack-sac-25k-variants/report
# RESULTS 5.8
benchmarks/results/hopper-sac-100k-variants/report:
- report
- benchmarks/results/hopper-sac-100k
- benchmarks/results/hopper-sac-100k-variants/fer-window-seed0
- benchmarks/results/hopper-sac-100k-variants/fer-window-seed1
- benchmarks/results/hopper-sac-100k-variants/fer-window-seed2
- benchmarks/results/hopper-sac-100k-variants/fer-weak-kl-seed0
- benchmarks/results/hopper-sac-100k-variants/fer-weak-kl-seed1
- benchmarks/results/hopper-sac-100k-variants/fer-weak-kl-seed2
- --buffers
- uniform
- fer
- fer-window
- fer-weak-kl
- --finished-only
- -o
- benchmarks/results/hopper-sac-100k-variants/report
# RESULTS 5.10
benchmarks/results/walker2d-sac-100k-heldout/report:
- report
- benchmarks/results/walker2d-sac-100k-heldout/uniform-seed0
- benchmarks/results/walker2d-sac-100k-heldout/uniform-seed1
- benchmarks/results/walker2d-sac-100k-heldout/uniform-seed2
- benchmarks/results/walker2d-sac-100k-heldout/fer-paper-seed0
- benchmarks/results/walker2d-sac-100k-heldout/fer-paper-seed1
- benchmarks/results/walker2d-sac-100k-heldout/fer-paper-seed2
- benchmarks/results/walker2d-sac-100k-heldout/fer-window-seed0
- benchmarks/results/walker2d-sac-100k-heldout/fer-window-seed1
- benchmarks/results/walker2d-sac-100k-heldout/fer-window-seed2
- --finished-only
- -o
- benchmarks/results/walker2d-sac-100k-heldout/report
# RESULTS 5.10
benchmarks/results/ant-sac-100k-heldout/report:
- report
- benchmarks/results/ant-sac-100k-heldout/uniform-seed0
- benchmarks/results/ant-sac-100k-heldout/uniform-seed1
- benchmarks/results/ant-sac-100k-heldout/uniform-seed2
- benchmarks/results/ant-sac-100k-heldout/fer-paper-seed0
- benchmarks/results/ant-sac-100k-heldout/fer-paper-seed1
- benchmarks/results/ant-sac-100k-heldout/fer-paper-seed2
- benchmarks/results/ant-sac-100k-heldout/fer-window-seed0
- benchmarks/results/ant-sac-100k-heldout/fer-window-seed1
- benchmarks/results/ant-sac-100k-heldout/fer-window-seed2
- --finished-only
- -o
- benchmarks/results/ant-sac-100k-heldout/report
# RESULTS 5.10
benchmarks/results/heldout-sac-100k-report:
- report
- benchmarks/results/walker2d-sac-100k-heldout/uniform-seed0
- benchmarks/results/walker2d-sac-100k-heldout/uniform-seed1
- benchmarks/results/walker2d-sac-100k-heldout/uniform-seed2
- benchmarks/results/walker2d-sac-100k-heldout/fer-paper-seed0
- benchmarks/results/walker2d-sac-100k-heldout/fer-paper-seed1
- benchmarks/results/walker2d-sac-100k-heldout/fer-paper-seed2
- benchmarks/results/walker2d-sac-100k-heldout/fer-window-seed0
- benchmarks/results/walker2d-sac-100k-heldout/fer-window-seed1
- benchmarks/results/walker2d-sac-100k-heldout/fer-window-seed2
- benchmarks/results/ant-sac-100k-heldout/uniform-seed0
- benchmarks/results/ant-sac-100k-heldout/uniform-seed1
- benchmarks/results/ant-sac-100k-heldout/uniform-seed2
- benchmarks/results/ant-sac-100k-heldout/fer-paper-seed0
- benchmarks/results/ant-sac-100k-heldout/fer-paper-seed1
- benchmarks/results/ant-sac-100k-heldout/fer-paper-seed2
- benchmarks/results/ant-sac-100k-heldout/fer-window-seed0
- benchmarks/results/ant-sac-100k-heldout/fer-window-seed1
- benchmarks/results/ant-sac-100k-heldout/fer-window-seed2
- --finished-only
- -o
- benchmarks/results/heldout-sac-100k-report
# RESULTS 5.11
benchmarks/results/hopper-sac-100k-variants/report-narrow:
- report
- benchmarks/results/hopper-sac-100k
- benchmarks/results/hopper-sac-100k-variants/fer-window-seed0
- benchmarks/results/hopper-sac-100k-variants/fer-window-seed1
- benchmarks/results/hopper-sac-100k-variants/fer-window-seed2
- benchmarks/results/hopper-sac-100k-variants/fer-weak-kl-seed0
- benchmarks/results/hopper-sac-100k-variants/fer-weak-kl-seed1
- benchmarks/results/hopper-sac-100k-variants/fer-weak-kl-seed2
- benchmarks/results/hopper-sac-100k-variants/fer-window-narrow-seed0
- benchmarks/results/hopper-sac-100k-variants/fer-window-narrow-seed1
- benchmarks/results/hopper-sac-100k-variants/fer-window-narrow-seed2
- --buffers
- uniform
- fer
- fer-window
- fer-weak-kl
- fer-window-narrow
- --finished-only
- -o
- benchmarks/results/hopper-sac-100k-variants/report-narrow
# RESULTS 5.11
benchmarks/results/hopper-sac-100k-variants/report-all:
- report
- benchmarks/results/hopper-sac-100k
- benchmarks/results/hopper-sac-100k-variants/fer-paper-seed0
- benchmarks/results/hopper-sac-100k-variants/fer-paper-seed1
- benchmarks/results/hopper-sac-100k-variants/fer-paper-seed2
- benchmarks/results/hopper-sac-100k-variants/fer-window-seed0
- benchmarks/results/hopper-sac-100k-variants/fer-window-seed1
- benchmarks/results/hopper-sac-100k-variants/fer-window-seed2
- benchmarks/results/hopper-sac-100k-variants/fer-weak-kl-seed0
- benchmarks/results/hopper-sac-100k-variants/fer-weak-kl-seed1
- benchmarks/results/hopper-sac-100k-variants/fer-weak-kl-seed2
- benchmarks/results/hopper-sac-100k-variants/fer-window-narrow-seed0
- benchmarks/results/hopper-sac-100k-variants/fer-window-narrow-seed1
- benchmarks/results/hopper-sac-100k-variants/fer-window-narrow-seed2
- --buffers
- uniform
- fer-paper
- fer-window
- fer-weak-kl
- fer-window-narrow
- --finished-only
- -o
- benchmarks/results/hopper-sac-100k-variants/report-all
# RESULTS 5.12
benchmarks/results/halfcheetah-sac-100k-variants/report:
- report
- benchmarks/results/halfcheetah-sac-100k
- benchmarks/results/halfcheetah-sac-100k-variants/fer-paper-seed0
- benchmarks/results/halfcheetah-sac-100k-variants/fer-paper-seed1
- benchmarks/results/halfcheetah-sac-100k-variants/fer-paper-seed2
- benchmarks/results/halfcheetah-sac-100k-variants/fer-window-seed0
- benchmarks/results/halfcheetah-sac-100k-variants/fer-window-seed1
- benchmarks/results/halfcheetah-sac-100k-variants/fer-window-seed2
- benchmarks/results/halfcheetah-sac-100k-variants/fer-window-narrow-seed0
- benchmarks/results/halfcheetah-sac-100k-variants/fer-window-narrow-seed1
- benchmarks/results/halfcheetah-sac-100k-variants/fer-window-narrow-seed2
- --buffers
- uniform
- per
- fer-paper
- fer-window
- fer-window-narrow
- --finished-only
- -o
- benchmarks/results/halfcheetah-sac-100k-variants/report
# RESULTS 5.13
benchmarks/results/hopper-sac-100k-variants/report-entropy:
- report
- benchmarks/results/hopper-sac-100k
- benchmarks/results/hopper-sac-100k-variants/fer-window-narrow-entropy-seed0
- benchmarks/results/hopper-sac-100k-variants/fer-window-narrow-entropy-seed1
- benchmarks/results/hopper-sac-100k-variants/fer-window-narrow-entropy-seed2
- --buffers
- uniform
- fer-window-narrow
- --threshold
- Hopper-v5=1540
- --finished-only
- -o
- benchmarks/results/hopper-sac-100k-variants/report-entropy
# RESULTS 6.1
benchmarks/results/cartpole-dqn-50k/report:
- report
- benchmarks/results/cartpole-dqn-50k/shard0
- benchmarks/results/cartpole-dqn-50k/shard1
- benchmarks/results/cartpole-dqn-50k/shard2
- --threshold
- CartPole-v1=475
- -o
- benchmarks/results/cartpole-dqn-50k/report
# RESULTS 6.2
benchmarks/results/lunarlander-dqn-100k/report:
- report
- benchmarks/results/lunarlander-dqn-100k/shard0
- benchmarks/results/lunarlander-dqn-100k/shard1
- benchmarks/results/lunarlander-dqn-100k/shard2
- benchmarks/results/lunarlander-dqn-100k/shard2-seed2
- --finished-only
- --threshold
- LunarLander-v3=200
- -o
- benchmarks/results/lunarlander-dqn-100k/report
# RESULTS 6.2 (follow-up at learning rate / 4; RESULTS does not quote this command)
benchmarks/results/lunarlander-dqn-100k-per-lr4/report:
- report
- benchmarks/results/lunarlander-dqn-100k-per-lr4/seed0
- benchmarks/results/lunarlander-dqn-100k-per-lr4/seed1
- --threshold
- LunarLander-v3=200
- -o
- benchmarks/results/lunarlander-dqn-100k-per-lr4/report
# RESULTS 8
benchmarks/results/td3-100k/report:
- report
- benchmarks/results/td3-100k
- --finished-only
- -o
- benchmarks/results/td3-100k/report
# RESULTS 8.3
benchmarks/results/halfcheetah-td3-100k-seeds3456/report:
- report
- benchmarks/results/td3-100k
- benchmarks/results/halfcheetah-td3-100k-seeds3456
- --finished-only
- --buffers
- uniform
- fer
- -o
- benchmarks/results/halfcheetah-td3-100k-seeds3456/report
# RESULTS 8.4
benchmarks/results/halfcheetah-td3-100k-probe/report:
- report
- benchmarks/results/halfcheetah-td3-100k-probe
- --finished-only
- -o
- benchmarks/results/halfcheetah-td3-100k-probe/report
# RESULTS 8.1
benchmarks/results/ddpg-100k/report:
- report
- benchmarks/results/ddpg-100k
- --finished-only
- -o
- benchmarks/results/ddpg-100k/report
# RESULTS 9.2
benchmarks/results/walker2d-sac-100k-seeds34/report-5seeds:
- report
- benchmarks/results/walker2d-sac-100k-heldout/uniform-seed0
- benchmarks/results/walker2d-sac-100k-heldout/uniform-seed1
- benchmarks/results/walker2d-sac-100k-heldout/uniform-seed2
- benchmarks/results/walker2d-sac-100k-heldout/fer-window-seed0
- benchmarks/results/walker2d-sac-100k-heldout/fer-window-seed1
- benchmarks/results/walker2d-sac-100k-heldout/fer-window-seed2
- benchmarks/results/walker2d-sac-100k-seeds34
- --finished-only
- -o
- benchmarks/results/walker2d-sac-100k-seeds34/report-5seeds
# RESULTS 9.2 (follow-up)
benchmarks/results/walker2d-sac-100k-sb3defaults/report:
- report
- benchmarks/results/walker2d-sac-100k-sb3defaults
- --finished-only
- -o
- benchmarks/results/walker2d-sac-100k-sb3defaults/report
# RESULTS 9.4
benchmarks/results/lunarlander-dqn-relatives-100k/report:
- report
- benchmarks/results/lunarlander-dqn-relatives-100k
- benchmarks/results/lunarlander-dqn-100k/shard0
- benchmarks/results/lunarlander-dqn-100k/shard1
- benchmarks/results/lunarlander-dqn-100k/shard2
- benchmarks/results/lunarlander-dqn-100k/shard2-seed2
- --finished-only
- --threshold
- LunarLander-v3=200
- -o
- benchmarks/results/lunarlander-dqn-relatives-100k/report
# RESULTS 9.5
benchmarks/results/sac-relatives-100k/report:
- report
- benchmarks/results/hopper-sac-100k
- benchmarks/results/halfcheetah-sac-100k
- benchmarks/results/hopper-sac-100k-variants/fer-window-seed0
- benchmarks/results/hopper-sac-100k-variants/fer-window-seed1
- benchmarks/results/hopper-sac-100k-variants/fer-window-seed2
- benchmarks/results/halfcheetah-sac-100k-variants/fer-window-seed0
- benchmarks/results/halfcheetah-sac-100k-variants/fer-window-seed1
- benchmarks/results/halfcheetah-sac-100k-variants/fer-window-seed2
- benchmarks/results/walker2d-sac-100k-heldout/uniform-seed0
- benchmarks/results/walker2d-sac-100k-heldout/uniform-seed1
- benchmarks/results/walker2d-sac-100k-heldout/uniform-seed2
- benchmarks/results/walker2d-sac-100k-heldout/fer-window-seed0
- benchmarks/results/walker2d-sac-100k-heldout/fer-window-seed1
- benchmarks/results/walker2d-sac-100k-heldout/fer-window-seed2
- benchmarks/results/sac-relatives-100k
- --finished-only
- --buffers
- uniform
- per
- fer-window
- lap
- cuer
- tgeom
- -o
- benchmarks/results/sac-relatives-100k/report
# RESULTS 9.5
benchmarks/results/sac-relatives-100k/report-vs-fer:
- report
- benchmarks/results/hopper-sac-100k
- benchmarks/results/halfcheetah-sac-100k
- benchmarks/results/hopper-sac-100k-variants/fer-window-seed0
- benchmarks/results/hopper-sac-100k-variants/fer-window-seed1
- benchmarks/results/hopper-sac-100k-variants/fer-window-seed2
- benchmarks/results/halfcheetah-sac-100k-variants/fer-window-seed0
- benchmarks/results/halfcheetah-sac-100k-variants/fer-window-seed1
- benchmarks/results/halfcheetah-sac-100k-variants/fer-window-seed2
- benchmarks/results/walker2d-sac-100k-heldout/uniform-seed0
- benchmarks/results/walker2d-sac-100k-heldout/uniform-seed1
- benchmarks/results/walker2d-sac-100k-heldout/uniform-seed2
- benchmarks/results/walker2d-sac-100k-heldout/fer-window-seed0
- benchmarks/results/walker2d-sac-100k-heldout/fer-window-seed1
- benchmarks/results/walker2d-sac-100k-heldout/fer-window-seed2
- benchmarks/results/sac-relatives-100k
- --finished-only
- --buffers
- uniform
- per
- fer-window
- lap
- cuer
- tgeom
- --baseline
- fer-window
- -o
- benchmarks/results/sac-relatives-100k/report-vs-fer
# RESULTS 9.5
benchmarks/results/sac-relatives-100k/report-vs-per:
- report
- benchmarks/results/hopper-sac-100k
- benchmarks/results/halfcheetah-sac-100k
- benchmarks/results/hopper-sac-100k-variants/fer-window-seed0
- benchmarks/results/hopper-sac-100k-variants/fer-window-seed1
- benchmarks/results/hopper-sac-100k-variants/fer-window-seed2
- benchmarks/results/halfcheetah-sac-100k-variants/fer-window-seed0
- benchmarks/results/halfcheetah-sac-100k-variants/fer-window-seed1
- benchmarks/results/halfcheetah-sac-100k-variants/fer-window-seed2
- benchmarks/results/walker2d-sac-100k-heldout/uniform-seed0
- benchmarks/results/walker2d-sac-100k-heldout/uniform-seed1
- benchmarks/results/walker2d-sac-100k-heldout/uniform-seed2
- benchmarks/results/walker2d-sac-100k-heldout/fer-window-seed0
- benchmarks/results/walker2d-sac-100k-heldout/fer-window-seed1
- benchmarks/results/walker2d-sac-100k-heldout/fer-window-seed2
- benchmarks/results/sac-relatives-100k
- --finished-only
- --buffers
- uniform
- per
- fer-window
- lap
- cuer
- tgeom
- --baseline
- per
- -o
- benchmarks/results/sac-relatives-100k/report-vs-per
# RESULTS 9.5
benchmarks/results/sac-relatives-100k/report-aggregate:
- report
- benchmarks/results/hopper-sac-100k
- benchmarks/results/halfcheetah-sac-100k
- benchmarks/results/hopper-sac-100k-variants/fer-window-seed0
- benchmarks/results/hopper-sac-100k-variants/fer-window-seed1
- benchmarks/results/hopper-sac-100k-variants/fer-window-seed2
- benchmarks/results/halfcheetah-sac-100k-variants/fer-window-seed0
- benchmarks/results/halfcheetah-sac-100k-variants/fer-window-seed1
- benchmarks/results/halfcheetah-sac-100k-variants/fer-window-seed2
- benchmarks/results/walker2d-sac-100k-heldout/uniform-seed0
- benchmarks/results/walker2d-sac-100k-heldout/uniform-seed1
- benchmarks/results/walker2d-sac-100k-heldout/uniform-seed2
- benchmarks/results/walker2d-sac-100k-heldout/fer-window-seed0
- benchmarks/results/walker2d-sac-100k-heldout/fer-window-seed1
- benchmarks/results/walker2d-sac-100k-heldout/fer-window-seed2
- benchmarks/results/sac-relatives-100k
- --finished-only
- --buffers
- uniform
- fer-window
- lap
- cuer
- tgeom
- -o
- benchmarks/results/sac-relatives-100k/report-aggregate
# RESULTS 9.5
benchmarks/results/sac-relatives-100k/report-aggregate-vs-fer:
- report
- benchmarks/results/hopper-sac-100k
- benchmarks/results/halfcheetah-sac-100k
- benchmarks/results/hopper-sac-100k-variants/fer-window-seed0
- benchmarks/results/hopper-sac-100k-variants/fer-window-seed1
- benchmarks/results/hopper-sac-100k-variants/fer-window-seed2
- benchmarks/results/halfcheetah-sac-100k-variants/fer-window-seed0
- benchmarks/results/halfcheetah-sac-100k-variants/fer-window-seed1
- benchmarks/results/halfcheetah-sac-100k-variants/fer-window-seed2
- benchmarks/results/walker2d-sac-100k-heldout/uniform-seed0
- benchmarks/results/walker2d-sac-100k-heldout/uniform-seed1
- benchmarks/results/walker2d-sac-100k-heldout/uniform-seed2
- benchmarks/results/walker2d-sac-100k-heldout/fer-window-seed0
- benchmarks/results/walker2d-sac-100k-heldout/fer-window-seed1
- benchmarks/results/walker2d-sac-100k-heldout/fer-window-seed2
- benchmarks/results/sac-relatives-100k
- --finished-only
- --buffers
- uniform
- fer-window
- lap
- cuer
- tgeom
- --baseline
- fer-window
- -o
- benchmarks/results/sac-relatives-100k/report-aggregate-vs-fer
# RESULTS 8.8
benchmarks/results/td3-candidates-100k/report:
- report
- benchmarks/results/td3-100k
- benchmarks/results/td3-candidates-100k
- benchmarks/results/td3-candidates-tuned-100k
- --buffers
- uniform
- per
- fer
- fer-mix50
- fer-mix25
- fer-tuned
- --finished-only
- -o
- benchmarks/results/td3-candidates-100k/report
# RESULTS 8.9
benchmarks/results/td3-walker2d-100k/report:
- report
- benchmarks/results/td3-walker2d-100k
- --finished-only
- -o
- benchmarks/results/td3-walker2d-100k/report
# RESULTS 8.10
benchmarks/results/td3-walker2d-heldout-100k/report:
- report
- benchmarks/results/td3-walker2d-100k
- benchmarks/results/td3-walker2d-heldout-100k
- --buffers
- uniform
- fer
- fer-mix50
- --finished-only
- -o
- benchmarks/results/td3-walker2d-heldout-100k/report
# RESULTS 8.10
benchmarks/results/sac-heldout-100k/report:
- report
- benchmarks/results/halfcheetah-sac-100k
- benchmarks/results/hopper-sac-100k
- benchmarks/results/halfcheetah-sac-100k-variants/fer-window-seed0
- benchmarks/results/halfcheetah-sac-100k-variants/fer-window-seed1
- benchmarks/results/halfcheetah-sac-100k-variants/fer-window-seed2
- benchmarks/results/hopper-sac-100k-variants/fer-window-seed0
- benchmarks/results/hopper-sac-100k-variants/fer-window-seed1
- benchmarks/results/hopper-sac-100k-variants/fer-window-seed2
- benchmarks/results/sac-heldout-100k
- --buffers
- uniform
- fer-window
- fer-mix50
- --finished-only
- -o
- benchmarks/results/sac-heldout-100k/report
# RESULTS 8.10
benchmarks/results/sac-heldout-100k/report-vs-window:
- report
- benchmarks/results/halfcheetah-sac-100k
- benchmarks/results/hopper-sac-100k
- benchmarks/results/halfcheetah-sac-100k-variants/fer-window-seed0
- benchmarks/results/halfcheetah-sac-100k-variants/fer-window-seed1
- benchmarks/results/halfcheetah-sac-100k-variants/fer-window-seed2
- benchmarks/results/hopper-sac-100k-variants/fer-window-seed0
- benchmarks/results/hopper-sac-100k-variants/fer-window-seed1
- benchmarks/results/hopper-sac-100k-variants/fer-window-seed2
- benchmarks/results/sac-heldout-100k
- --buffers
- fer-window
- fer-mix50
- --baseline
- fer-window
- --finished-only
- -o
- benchmarks/results/sac-heldout-100k/report-vs-window
# RESULTS 8.6
benchmarks/results/td3-warmup100-100k/report:
- report
- benchmarks/results/td3-warmup100-100k
- --finished-only
- -o
- benchmarks/results/td3-warmup100-100k/report
# RESULTS 8.11
benchmarks/results/td3-walker2d-per-100k/report:
- report
- benchmarks/results/td3-walker2d-100k
- benchmarks/results/td3-walker2d-heldout-100k
- benchmarks/results/td3-walker2d-per-100k
- --buffers
- uniform
- per
- fer
- fer-mix50
- --finished-only
- -o
- benchmarks/results/td3-walker2d-per-100k/report
# RESULTS 8.11
benchmarks/results/td3-walker2d-per-100k/report-vs-per:
- report
- benchmarks/results/td3-walker2d-100k
- benchmarks/results/td3-walker2d-heldout-100k
- benchmarks/results/td3-walker2d-per-100k
- --buffers
- per
- fer
- fer-mix50
- --baseline
- per
- --finished-only
- -o
- benchmarks/results/td3-walker2d-per-100k/report-vs-per
# RESULTS 4.7
benchmarks/results/hopper-sac-300k/report:
- report
- benchmarks/results/hopper-sac-300k
- --finished-only
- -o
- benchmarks/results/hopper-sac-300k/report
# RESULTS 4.7
benchmarks/results/hopper-sac-300k/report-100k:
- report
- benchmarks/results/hopper-sac-300k
- --finished-only
- --max-step
- '100000'
- -o
- benchmarks/results/hopper-sac-300k/report-100k
# RESULTS 8.2
benchmarks/results/ant-td3-300k/report:
- report
- benchmarks/results/ant-td3-300k
- --finished-only
- -o
- benchmarks/results/ant-td3-300k/report
# RESULTS 8.2
benchmarks/results/ant-td3-300k/report-vs-per:
- report
- benchmarks/results/ant-td3-300k
- --finished-only
- --baseline
- per
- -o
- benchmarks/results/ant-td3-300k/report-vs-per
# RESULTS 8.2
benchmarks/results/ant-td3-300k/report-t1:
- report
- benchmarks/results/ant-td3-300k
- --finished-only
- --threshold
- Ant-v5=1472.4
- -o
- benchmarks/results/ant-td3-300k/report-t1
# RESULTS 8.2
benchmarks/results/ant-td3-300k/report-t1-vs-per:
- report
- benchmarks/results/ant-td3-300k
- --finished-only
- --threshold
- Ant-v5=1472.4
- --baseline
- per
- -o
- benchmarks/results/ant-td3-300k/report-t1-vs-per
# RESULTS 8.2
benchmarks/results/ant-td3-300k/report-100k:
- report
- benchmarks/results/ant-td3-300k
- --finished-only
- --max-step
- '100000'
- -o
- benchmarks/results/ant-td3-300k/report-100k
# RESULTS 8.2
benchmarks/results/ant-td3-300k/report-100k-vs-per:
- report
- benchmarks/results/ant-td3-300k
- --finished-only
- --max-step
- '100000'
- --baseline
- per
- -o
- benchmarks/results/ant-td3-300k/report-100k-vs-per
# RESULTS 8.2
benchmarks/results/ant-td3-300k/report-t1-100k:
- report
- benchmarks/results/ant-td3-300k
- --finished-only
- --max-step
- '100000'
- --threshold
- Ant-v5=1472.4
- -o
- benchmarks/results/ant-td3-300k/report-t1-100k
# RESULTS 8.2
benchmarks/results/ant-td3-300k/report-t1-100k-vs-per:
- report
- benchmarks/results/ant-td3-300k
- --finished-only
- --max-step
- '100000'
- --threshold
- Ant-v5=1472.4
- --baseline
- per
- -o
- benchmarks/results/ant-td3-300k/report-t1-100k-vs-per
