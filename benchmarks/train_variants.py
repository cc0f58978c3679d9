"""What each training option costs: rl_games PPO env steps/s ('fps total') for option variants of one task.

    python benchmarks/train_variants.py task=Ant num_envs=4096 [epochs=10]
        [variants=default,torch_compile,torch_compile_graphs,mixed_precision,compile_step,whole_step,compile_whole,
                  rl_games_rollout,fused_adam]

Each variant is one `train.py` run (a fresh process) with the overrides in VARIANTS; the rate is the median over
the epochs after the first (which includes graph capture and compilation). Writes JSON to
benchmarks/results/<task>_<card>_train_variants.json.
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))


from throughput import ROOT, card_name, commit, parse_args, training_rate, write_result  # noqa: E402

VARIANTS = {
    "default": (),
    "torch_compile": ("train.params.config.torch_compile=true",),  # rl_games compiles the policy/value model
    # ... and replays it as CUDA graphs (torch.compile's mode="reduce-overhead"): fewer launches per policy call.
    "torch_compile_graphs": ("train.params.config.torch_compile=reduce-overhead",),
    "mixed_precision": ("train.params.config.mixed_precision=true",),
    "compile_step": ("task.sim.compile_step=true",),  # torch.compile the task's torch work around the physics
    "whole_step": ("task.sim.whole_step_graph=true",),
    "compile_whole": ("task.sim.compile_step=true", "task.sim.whole_step_graph=true"),
    # rl_games' own rollout, with its host sync per step (dones.nonzero()): what our sync-free rollout buys.
    "rl_games_rollout": ("train.params.config.sync_free_rollout=false",),
    "fused_adam": ("+train.params.config.fused_adam=true",),  # one-kernel Adam step instead of rl_games' for-each
}


def main() -> None:
    args = parse_args(sys.argv[1:], {"task": "Ant", "num_envs": "4096", "epochs": "10", "device": "auto",
                                     "variants": "default,torch_compile,mixed_precision,compile_step",
                                     "out": str(ROOT / "benchmarks" / "results")})
    unknown = [v for v in args["variants"].split(",") if v not in VARIANTS]
    if unknown:
        sys.exit(f"error: unknown variant(s) {unknown}; allowed: {', '.join(VARIANTS)}")
    device = args["device"]
    num_envs, epochs = int(args["num_envs"]), int(args["epochs"])
    rows = []
    for variant in args["variants"].split(","):
        start = time.perf_counter()
        row = {"variant": variant, "overrides": list(VARIANTS[variant]),
               **training_rate(args["task"], num_envs, epochs, device, VARIANTS[variant])}
        row["wall_s"] = time.perf_counter() - start
        rows.append(row)
        print(json.dumps(row), flush=True)
    print(f"\n{args['task']} PPO at {num_envs} envs on {card_name(device)} (commit {commit()}); "
          "env steps/s (fps total)")
    base = next((r["fps_total"] for r in rows if "fps_total" in r), None)
    for r in rows:
        if "error" in r:
            print(f"{r['variant']:>16}  error: {r['error'][-300:]}")
            continue
        print(f"{r['variant']:>16} {r['fps_total']:>12,.0f} {r['fps_total'] / base:>8.1%}  (run {r['wall_s']:.0f} s)")
    result = {"task": args["task"], "num_envs": num_envs, "device": device, "card": card_name(device),
              "commit": commit(), "epochs": epochs, "rows": rows}
    write_result(result, args["out"], "_train_variants")


if __name__ == "__main__":
    main()
