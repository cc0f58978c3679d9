#!/bin/bash
# The GPU proofs of the GPU issue in short, self-contained parts, each writing its results under $OUT the moment
# they exist (a machine taken back mid-call loses only the part in flight). From the project root on the card:
#     OUT=/some/dir bash benchmarks/gpu/proofs.sh ant humanoid memory quick
# Parts: ant (Ant 4096 to reward 3000/5000, 150 s), humanoid (Humanoid 4096 to walking, 200 s), memory (the GPU
# memory pre-flight, one line), quick (python -m benchmarks run quick), graphs (captured rough/visual steps vs eager),
# anymal (Anymal 4096 to tracking, 300 s), anymal_terrain (AnymalTerrain 4096 up the curriculum, TERRAIN_S, 300 s a
# call), go1 / g1 (Unitree Go1 / G1 4096 to tracking, 300 s a call; GO1_S / G1_S seconds, GO1_ARGS more overrides),
# warm (compile WARM_TASK's kernels in 2 untimed epochs, so the next part's clock measures training, not a fresh
# machine's kernel compile), franka_cabinet (FrankaCabinet 4096 to 80% of drawers open), franka_cube_stack
# (FrankaCubeStack 4096 to half the cubes stacked, 280 s a call), shadow_hand (ShadowHand 16384, 300 s a call).
# A fresh machine compiles each task's kernels inside its first timed run (~180 s for AnymalTerrain's heightfield).
# Training parts return one tar each,
# $OUT/<part>.tar (summary, log, metrics and the newest checkpoint); RESUME_<part>=<path of that .pth> resumes from
# one in a later call (the checkpoint also carries AnymalTerrain's terrain levels, so a resumed part goes on up the
# curriculum). GO1_ARGS adds overrides to Go1's run, e.g. GO1_ARGS='task.env.control.actionScale={.*_calf_joint:0.497,
# .*:0.7455}' (a regex-keyed map, unquoted); Go1 trains unclipped by default since 2026-12-24 (the H200 run that
# showed it used GO1_ARGS='+train.params.config.clip_actions=False train.params.config.bounds_loss_coef=0
# task.env.clipActions=100', what the defaults now are).
set -uo pipefail
OUT="${OUT:?set OUT to a folder for the results}"
mkdir -p "$OUT"
PY="${PYTHON:-python}"
nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv > "$OUT/card.txt" 2>&1
git rev-parse --short HEAD > "$OUT/commit.txt" 2>/dev/null || true

train_to() {  # name seconds thresholds... -- overrides...
  local name="$1" seconds="$2"; shift 2
  local thresholds=(); while [ "$1" != "--" ]; do thresholds+=("$1"); shift; done; shift
  local dir="$OUT/$name"
  local start; start=$(date +%s)
  timeout -s INT "$seconds" "$PY" train.py headless=True verbose=True "hydra.run.dir=$dir" "$@" > "$OUT/$name.log" 2>&1
  echo "rc=$? wall_s=$(( $(date +%s) - start ))" >> "$OUT/$name.log"
  "$PY" -m benchmarks summarize "$dir/metrics.jsonl" "${thresholds[@]}" --log "$OUT/$name.log" \
    --out "$OUT/$name.summary.json" > "$OUT/$name.summary.txt" 2>&1
  cp "$dir/metrics.jsonl" "$OUT/$name.metrics.jsonl" 2>/dev/null
  # The newest checkpoint comes back too, for CPU playback and for resuming the next call (RESUME_<name>=path).
  local last; last=$(ls -t "$dir"/nn/*.pth 2>/dev/null | head -1)
  [ -n "$last" ] && cp "$last" "$OUT/$name.pth"
  rm -rf "$dir"
  # The device tool returns only about 8 files a call: one tar per part (the summary, log, metrics, checkpoint).
  (cd "$OUT" && tar -cf "$name.tar" "$name".log "$name".summary.* "$name".metrics.jsonl "$name".pth 2>/dev/null;
     rm -f "$name".log "$name".summary.* "$name".metrics.jsonl "$name".pth)
}

for part in "$@"; do
  echo "== $(date -u +%T) part $part" | tee -a "$OUT/parts.log"
  case "$part" in
    ant) train_to ant 150 "episode/reward_mean>3000" "episode/reward_mean>5000" -- task=Ant num_envs=4096 \
           max_iterations=2000 ;;
    humanoid) train_to humanoid 200 "episode/length_mean>=900" "tracking/vx_abs_error<0.25" -- task=Humanoid \
           num_envs=4096 max_iterations=5000 ;;
    warm) timeout 420 "$PY" train.py headless=True "task=${WARM_TASK:?set WARM_TASK}" num_envs=4096 max_iterations=2 \
           "hydra.run.dir=$OUT/warm_run" > "$OUT/warm.log" 2>&1; echo "rc=$?" >> "$OUT/warm.log"; rm -rf "$OUT/warm_run" ;;
    memory) { /usr/bin/time -f "wall_s=%e" "$PY" train.py task=Ant num_envs=100000000 headless=True; echo "rc=$?"; } \
           > "$OUT/memory.log" 2>&1 ;;
    quick) timeout 420 "$PY" -m benchmarks run quick "out=$OUT/quick" timeout_s=200 > "$OUT/quick.log" 2>&1 ;;
    graphs) timeout 400 "$PY" -m benchmarks steps task=Humanoid num_envs=4096 variants=default,rough,randomize \
           steps=200 repeat_steps=10 check_steps=30 "out=$OUT/graphs" > "$OUT/graphs.log" 2>&1 ;;
    anymal) train_to anymal "${ANYMAL_S:-300}" "tracking/lin_vel_error<0.2" "tracking/yaw_rate_error<0.3" -- task=Anymal \
           num_envs=4096 max_iterations=1000 ;;
    anymal_terrain) train_to anymal_terrain "${TERRAIN_S:-300}" "terrain/level_mean>=5" "tracking/lin_vel_error<0.2" -- \
           task=AnymalTerrain num_envs=4096 max_iterations=1500 ${RESUME_anymal_terrain:+checkpoint=$RESUME_anymal_terrain} ;;
    go1) train_to go1 "${GO1_S:-300}" "tracking/lin_vel_error<0.2" "tracking/yaw_rate_error<0.3" -- task=Go1 num_envs=4096 \
           max_iterations=1000 ${RESUME_go1:+checkpoint=$RESUME_go1} ${GO1_ARGS:-} ;;
    g1) train_to g1 "${G1_S:-300}" "tracking/lin_vel_error<0.25" -- task=G1 num_envs=4096 max_iterations=3000 \
           ${RESUME_g1:+checkpoint=$RESUME_g1} ;;
    franka_cabinet) train_to franka_cabinet 240 "drawer/success_rate>=0.8" -- task=FrankaCabinet num_envs=4096 \
           max_iterations=1500 ;;
    franka_cube_stack) train_to franka_cube_stack 280 "stack/success_rate>=0.5" -- task=FrankaCubeStack num_envs=4096 \
           max_iterations=5000 ${RESUME_franka_cube_stack:+checkpoint=$RESUME_franka_cube_stack} ;;
    shadow_hand) train_to shadow_hand 300 "successes/consecutive_successes>=10" -- task=ShadowHand num_envs=16384 \
           max_iterations=5000 ${RESUME_shadow_hand:+checkpoint=$RESUME_shadow_hand} ;;
    *) echo "unknown part $part" | tee -a "$OUT/parts.log" ;;
  esac
  echo "== $(date -u +%T) part $part done" | tee -a "$OUT/parts.log"
done
