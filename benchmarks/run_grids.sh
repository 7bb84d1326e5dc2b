#!/usr/bin/env bash
# Run grid files one after another, each with --jobs $JOBS (2) and its checkpoints outside the work tree
# in $SB3_FER_CHECKPOINTS (~/.cache/sb3-fer/checkpoints), so that a cut grid resumes from them even in a
# fresh clone. Rerun the same command to continue: finished runs are skipped, cut ones resume.
#   SB3_FER="python -m sb3_fer.cli.main" nohup benchmarks/run_grids.sh benchmarks/grids/a.yml b.yml > log 2>&1 &
#   benchmarks/run_grids.sh --queue benchmarks/grids/queue.txt
# With --queue FILE the grids are FILE's lines (blank lines and # comments skipped), and FILE is read
# again after each grid: a grid added, removed or moved while another runs takes effect when that one
# ends. A line may add bench flags after the grid (`long.yml --max-runs 2`: at most two of its runs per
# invocation, for a session or job that fits two), split at spaces (no quoting). Each grid runs once
# per invocation, whatever its flags. A signal stops the grid running now (it checkpoints) and
# the ones after it.
set -euo pipefail
ckpt="${SB3_FER_CHECKPOINTS:-$HOME/.cache/sb3-fer/checkpoints}"
read -r -a cli <<<"${SB3_FER:-sb3-fer}"
queue=""
if [ "${1:-}" = "--queue" ]; then
  queue="${2:?--queue needs a file}"
  [ -f "$queue" ] || { echo "run_grids.sh: --queue $queue: no such file" >&2; exit 2; }
  shift 2
fi
declare -A ran=()

next_grid() {  # the first grid (with its flags) of the arguments or of the queue file not run yet, or nothing
  local line
  if [ -n "$queue" ]; then
    while IFS= read -r line || [ -n "$line" ]; do
      line="${line%%#*}"
      line="${line#"${line%%[![:space:]]*}"}"  # trim both ends
      line="${line%"${line##*[![:space:]]}"}"
      if [ -n "$line" ] && [ -z "${ran[${line%%[[:space:]]*}]:-}" ]; then echo "$line"; return; fi
    done <"$queue"
  else
    for line in "${grids[@]}"; do
      if [ -z "${ran[$line]:-}" ]; then echo "$line"; return; fi
    done
  fi
}

grids=("$@")
while grid="$(next_grid)" && [ -n "$grid" ]; do
  words=("$grid")
  if [ -n "$queue" ]; then read -r -a words <<<"$grid"; fi  # the grid file, then its queue line's flags
  ran[${words[0]}]=1
  echo "== $(date -u +%FT%TZ) $grid (checkpoints in $ckpt)"
  "${cli[@]}" bench --grid "${words[0]}" --jobs "${JOBS:-2}" --checkpoint-dir "$ckpt" "${words[@]:1}"
done
