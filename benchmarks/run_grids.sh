#!/usr/bin/env bash
# Run grid files one after another, each with --jobs $JOBS (2) and its checkpoints outside the work tree
# in $SB3_FER_CHECKPOINTS (~/.cache/sb3-fer/checkpoints), so that a cut grid resumes from them even in a
# fresh clone. Rerun the same command to continue: finished runs are skipped, cut ones resume.
#   SB3_FER="python -m sb3_fer.cli.main" nohup benchmarks/run_grids.sh benchmarks/grids/a.yml b.yml > log 2>&1 &
# A signal stops the grid running now (it checkpoints) and the ones after it.
set -euo pipefail
ckpt="${SB3_FER_CHECKPOINTS:-$HOME/.cache/sb3-fer/checkpoints}"
read -r -a cli <<<"${SB3_FER:-sb3-fer}"
for grid in "$@"; do
  echo "== $(date -u +%FT%TZ) $grid (checkpoints in $ckpt)"
  "${cli[@]}" bench --grid "$grid" --jobs "${JOBS:-2}" --checkpoint-dir "$ckpt"
done
