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
# per invocation, whatever its flags. A grid with fewer runs left than $JOBS (its last one, say) runs
# beside the next grid's first runs, so no process slot idles: the next grid gets the slots left
# over (as --jobs and --max-runs), and counts as run in this invocation too. SIGTERM or SIGINT, to this
# script alone (`kill PID`) or to its process group, stops the grids running now (the benches get
# SIGTERM, checkpoint and exit) and the ones after them; the script exits 143 or 130.
#   benchmarks/run_grids.sh --runs-left GRID [FLAGS]   prints how many runs `bench --grid GRID FLAGS` would start
set -euo pipefail
ckpt="${SB3_FER_CHECKPOINTS:-$HOME/.cache/sb3-fer/checkpoints}"
read -r -a cli <<<"${SB3_FER:-sb3-fer}"
jobs="${JOBS:-2}"
queue=""

runs_left() {  # GRID [FLAGS]: the runs a bench of this grid and flags would start (bench --status's count)
  local grid="$1" max="" status total finished
  shift
  local flags=()
  while [ $# -gt 0 ]; do  # --status refuses --max-runs: keep it out and apply it here
    if [ "$1" = "--max-runs" ] && [ $# -gt 1 ]; then max="$2"; shift 2; else flags+=("$1"); shift; fi
  done
  status="$("${cli[@]}" bench --grid "$grid" --status --checkpoint-dir "$ckpt" "${flags[@]}" 2>/dev/null | tail -n 2)" || return 1
  total="$(sed -n 's/^.*: \([0-9][0-9]*\) runs;.*$/\1/p' <<<"$status")"
  [ -n "$total" ] || return 1
  finished="$(sed -n 's/^.*runs;.* \([0-9][0-9]*\) finished.*$/\1/p' <<<"$status")"
  local left=$((total - ${finished:-0}))
  if [ -n "$max" ] && [ "$max" -lt "$left" ]; then left="$max"; fi
  echo "$left"
}

if [ "${1:-}" = "--runs-left" ]; then
  shift
  runs_left "${1:?--runs-left needs a grid}" "${@:2}" || { echo "run_grids.sh: no status for $1" >&2; exit 2; }
  exit 0
fi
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

split() {  # a grid argument is one path; a queue line is the grid file, then its flags
  words=("$1")
  if [ -n "$queue" ]; then read -r -a words <<<"$1"; fi
}

benches=()
stop() {  # SIGNAL: pass the stop on as SIGTERM (asynchronous commands of a script ignore SIGINT), then exit
  trap '' TERM INT
  kill -TERM "${benches[@]}" 2>/dev/null || true
  wait
  exit $((128 + $(kill -l "$1")))
}
trap 'stop TERM' TERM
trap 'stop INT' INT

bench() {  # ARGS: sb3-fer bench ARGS in the background, so that a signal reaches this script while it runs
  "${cli[@]}" bench "$@" &
  benches+=($!)
}

grids=("$@")
while grid="$(next_grid)" && [ -n "$grid" ]; do
  benches=()
  split "$grid"
  head=("${words[@]}")
  ran[${head[0]}]=1
  echo "== $(date -u +%FT%TZ) $grid (checkpoints in $ckpt)"
  left="$(runs_left "${head[@]}")" || left=""
  filler=""
  if [ -n "$left" ] && [ "$left" -gt 0 ] && [ "$left" -lt "$jobs" ]; then filler="$(next_grid)"; fi
  head_jobs="$jobs"
  if [ -n "$filler" ]; then
    split "$filler"
    ran[${words[0]}]=1
    spare=$((jobs - left))
    spare_left="$(runs_left "${words[@]}")" || spare_left="$spare"
    if [ "$spare_left" -lt "$spare" ]; then spare="$spare_left"; fi
    echo "== $(date -u +%FT%TZ) $filler beside it, on the $spare process slots it leaves (--max-runs $spare)"
    if [ "$spare" -gt 0 ]; then
      bench --grid "${words[0]}" --jobs "$spare" --checkpoint-dir "$ckpt" "${words[@]:1}" --max-runs "$spare"
    fi
    head_jobs="$left"
  fi
  bench --grid "${head[0]}" --jobs "$head_jobs" --checkpoint-dir "$ckpt" "${head[@]:1}"
  status=0
  for pid in "${benches[@]}"; do wait "$pid" || status=$?; done
  [ "$status" -eq 0 ] || exit "$status"
done
