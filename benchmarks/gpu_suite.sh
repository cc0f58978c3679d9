#!/bin/bash
# The GPU measurements still open, in one go, those that decide defaults first (run it where `python` has the
# project's requirements). Results land in $1 (default benchmarks/results), logs in $1/suite.log.
#
#     bash benchmarks/gpu_suite.sh [out_dir] [quick|ant|humanoid|shadowhand ...]
#
# `quick` is the shortest useful run, for a short lease: the Ant PPO rate with and without the sync-free rollout,
# fused Adam and mixed precision,
# the Ant step variants that could become defaults, and Ant's raw-vs-VecTask and start-up figures.
set -u
out=${1:-benchmarks/results}
shift || true
parts=${*:-ant humanoid shadowhand}
mkdir -p "$out"
log=$out/suite.log
start=$(date +%s)
step() { echo "== $(( $(date +%s) - start )) s: $*" | tee -a "$log"; timeout 300 "$@" >> "$log" 2>&1 || echo "   failed: $*" | tee -a "$log"; }
for part in $parts; do
  case $part in
    quick)
      step python benchmarks/train_variants.py task=Ant num_envs=4096 epochs=5 \
        variants=default,rl_games_rollout,fused_adam,mixed_precision out="$out"
      step python benchmarks/step_variants.py task=Ant num_envs=4096 variants=default,whole,compile steps=200 \
        repeat_steps=10 out="$out"
      step python benchmarks/throughput.py task=Ant num_envs=4096 epochs=0 cpu_steps=20 out="$out" ;;
    ant)
      step python benchmarks/step_variants.py task=Ant num_envs=4096 variants=default,eager,whole,compile,compile_whole out="$out"
      step python benchmarks/train_variants.py task=Ant num_envs=4096 epochs=6 \
        variants=default,rl_games_rollout,torch_compile,torch_compile_graphs,mixed_precision,compile_step,whole_step \
        out="$out"
      step python benchmarks/throughput.py task=Ant num_envs=4096,16384 epochs=6 out="$out"
      step python benchmarks/check_step_graph.py task=Ant num_envs=1024 steps=30 whole=1
      step python benchmarks/check_step_graph.py task=Ant num_envs=1024 steps=30 compile=1
      step python benchmarks/profile_training.py task=Ant num_envs=4096 out="$out"
      step python benchmarks/profile_training.py task=Ant num_envs=4096 out="$out/rl_games_rollout" \
        overrides="train.params.config.sync_free_rollout=false" ;;
    humanoid)
      step python benchmarks/step_variants.py task=Humanoid num_envs=4096 variants=default,whole,compile out="$out"
      step python benchmarks/train_variants.py task=Humanoid num_envs=4096 epochs=6 variants=default,rl_games_rollout out="$out"
      step python benchmarks/throughput.py task=Humanoid num_envs=4096 epochs=6 out="$out" ;;
    shadowhand)
      step python benchmarks/throughput.py task=ShadowHand num_envs=16384 epochs=6 out="$out"
      step python benchmarks/step_variants.py task=ShadowHand num_envs=16384 variants=default,compile out="$out" ;;
    *) echo "unknown part '$part'; allowed: quick ant humanoid shadowhand" >&2; exit 2 ;;
  esac
done
echo "== $(( $(date +%s) - start )) s: done" | tee -a "$log"
grep -E "^ *[0-9]+ +[0-9.]+ +[0-9.]+ +[0-9.]+ +[0-9n]|host syncs by|^ *(step [0-9]|[A-Za-z]+: step graph mode|default|eager|whole|compile|randomize|deterministic|torch_compile|mixed|rl_games_rollout)| 4096 | 16384 |MuJoCo C|first env" "$log"
