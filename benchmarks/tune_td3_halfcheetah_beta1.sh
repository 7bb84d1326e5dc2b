#!/usr/bin/env bash
# Issue #37 item 4: FER's beta1 for TD3 on HalfCheetah-v5, tuned with the package's own `sb3-fer tune`:
# log-uniform over [0.1, 3] (3 is a near-uniform window), 50k steps per trial, 5 evaluations of 5
# episodes, the median pruner on, two workers (seeds 0 and 1) on one SQLite study, 16 finished trials in
# all. Rerun the same command after a cut: --study-trials finishes the study and no more (a killed
# worker's trial is marked failed by its heartbeat). Then: python benchmarks/plot_tuning.py DIR.
#   SB3_FER="python -m sb3_fer.cli.main" nohup benchmarks/tune_td3_halfcheetah_beta1.sh > log 2>&1 &
# WORKERS="0" (or "1") starts one worker only, e.g. while another run still holds a core; the other joins
# the same study later with WORKERS="1".
set -euo pipefail
out="${OUT:-benchmarks/results/tune-td3-halfcheetah-beta1}"
mkdir -p "$out"
read -r -a cli <<<"${SB3_FER:-sb3-fer}"
common=(tune --algo td3 --env HalfCheetah-v5 -n 50000 --beta1-range 0.1 3 --n-trials 16 --study-trials 16
  --n-evaluations 5 --eval-episodes 5 --storage "sqlite:///$(realpath "$out")/optuna.db"
  --study-name td3-HalfCheetah-v5-beta1)
for seed in ${WORKERS:-0 1}; do
  "${cli[@]}" "${common[@]}" --seed "$seed" -f "$out/worker$seed" >> "$out/worker$seed.log" 2>&1 &
done
wait
