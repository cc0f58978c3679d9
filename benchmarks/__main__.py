"""The one front door of the benchmarks: `python -m benchmarks COMMAND [ARGS]`; `help` lists the commands."""

from __future__ import annotations

import importlib
import sys

COMMANDS = {  # command -> (module in benchmarks/, what it does)
    "run": ("suite", "the GPU suite: run quick|full|ant|humanoid|shadowhand|cameras|libraries [out=DIR]"),
    "table": ("table", "write benchmarks/RESULTS.md from the committed JSON (check=1: fail if out of date)"),
    "throughput": ("throughput", "raw MuJoCo Warp vs VecTask.step vs PPO training vs MuJoCo C"),
    "steps": ("steps", "VecTask.step rate per step option, repeatability, and the match with eager stepping"),
    "engines": ("engines", "MuJoCo C's batch and rollout engines: VecTask.step and PPO, interleaved (CPU)"),
    "train": ("training", "PPO fps total per training option (one train.py run each)"),
    "profile": ("profiling", "where a PPO epoch's time goes: rollout/update, host syncs, top ops, a trace"),
    "ops": ("ops", "torch ops one control step dispatches around the physics (CPU count)"),
    "refresh": ("refresh", "cost of each refresh mode after the substeps"),
    "errors": ("errors", "process start to train.py's one-line error for the usual mistakes"),
    "memory": ("memory", "a CPU training run's RAM per world (peak RSS at two sizes), for train.py's memory check"),
    "cameras": ("cameras", "batched ray-traced camera frames/s next to physics; part=train: CartpoleCamera"),
    "libraries": ("libraries", "RL libraries side by side: reward after a training time budget"),
    "summarize": ("summarize", "a run's metrics.jsonl: when it met thresholds, health, memory"),
    "peer": ("peer", "a peer library side by side on the same machine: peer mjlab (Go1: step, training, curve)"),
    "viewer": ("viewer", "what viewer=web costs a training with the page open in a browser on other CPUs"),
    "parallel": ("parallel", "several train.py runs side by side on one GPU, each for a wall-time budget"),
}


def usage() -> str:
    width = max(map(len, COMMANDS))
    lines = [f"  {name:<{width}}  {text}" for name, (_, text) in COMMANDS.items()]
    return ("usage: python -m benchmarks COMMAND [key=value ...]   (COMMAND help: its own usage)\n"
            + "\n".join(lines))


def main(argv: list[str]) -> None:
    if not argv or argv[0] in ("help", "-h", "--help"):
        print(usage())
        return
    name, args = argv[0], argv[1:]
    if name not in COMMANDS:
        sys.exit(f"error: unknown command {name!r}; allowed: {', '.join(COMMANDS)}")
    module = importlib.import_module(f"benchmarks.{COMMANDS[name][0]}")
    if args[:1] in (["help"], ["-h"], ["--help"]):
        print(module.__doc__)
        return
    module.main(args)


if __name__ == "__main__":
    main(sys.argv[1:])
