#!/bin/bash
# Several training runs at once on one GPU, each stopped by SIGINT after a wall-time budget (rl_games then writes
# its checkpoint and exits 0), each summarised by summarize_run.py. One Humanoid run at 4096 envs leaves most of an
# H100 idle, so a small weight search finishes in the wall time of one run. `train.py -m` runs jobs one after
# another; this is the same search side by side. THRESHOLDS (space-separated) go to summarize_run.py. A job stopped
# at its budget reports rc=124 (timeout's status; train.py itself exits 0 after its SIGINT checkpoint).
#
#     THRESHOLDS="episode/length_mean>=900 tracking/vx_abs_error<0.25" \
#     bash benchmarks/parallel_train.sh <out_dir> <seconds> "task=Humanoid a=1" "task=Humanoid a=2" ...
set -u
out=$1; seconds=$2; shift 2
mkdir -p "$out"
pids=()
for i in $(seq $#); do
  overrides=${!i}
  dir=$out/job$i
  mkdir -p "$dir"
  echo "$overrides" > "$dir/overrides.txt"
  # shellcheck disable=SC2086  # overrides are space-separated Hydra arguments
  timeout -s INT "$seconds" python train.py headless=True verbose=True max_iterations=1000000 hydra.run.dir="$dir/run" \
    $overrides > "$dir/train.log" 2>&1 &
  pids+=($!)
  sleep "${STAGGER_S:-2}"
done
for i in $(seq $#); do
  wait "${pids[$((i - 1))]}"; echo "job$i rc=$?" > "$out/job$i/rc"
done
for i in $(seq $#); do
  dir=$out/job$i
  metrics=$(find "$dir/run" -name metrics.jsonl | head -1)
  echo "== job$i: $(cat "$dir/overrides.txt") ($(cat "$dir/rc"))"
  if [ -n "$metrics" ]; then
    # shellcheck disable=SC2086
    python benchmarks/summarize_run.py "$metrics" ${THRESHOLDS:-} --log "$dir/train.log" --out "$dir/summary.json"
  else
    tail -5 "$dir/train.log"
  fi
done
