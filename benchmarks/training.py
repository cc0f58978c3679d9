"""What each training option costs: rl_games PPO env steps/s ('fps total') for option variants of one task.

    python -m benchmarks train task=Ant num_envs=4096 [epochs=10] [device=auto] [out=benchmarks/results]
        [variants=default,torch_compile,torch_compile_graphs,mixed_precision,compile_step,whole_step,compile_whole,
                  rl_games_rollout,fused_adam]

Each variant is one `train.py` run (a fresh process) with the overrides in VARIANTS; the rate is the median over
the epochs after the first (which includes graph capture and compilation). `throughput`'s PPO column is the
`default` variant through `training_rate`. Writes <out>/<task>_<card>_train_variants.json.
"""

from __future__ import annotations

import json
import resource
import subprocess
import sys
import tempfile
import time

from benchmarks.common import RESULTS, ROOT, check_choices, parse_args, stamp, write_result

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
    "fused_adam": ("+train.params.config.fused_adam=true",),  # one-kernel Adam step (CUDA default since the H200 run)
    "foreach_adam": ("+train.params.config.fused_adam=false",),  # rl_games' own for-each Adam
    # One torch intra-op thread (rl_games' own key; its default is min(4, cores)): on a CPU the physics may want them.
    "torch_threads_1": ("+train.params.torch_threads=1",),
    "warp_physics": ("physics=warp",),  # on a CPU: MuJoCo Warp on Warp's CPU device instead of MuJoCo C
}
DEFAULTS = {"task": "Ant", "num_envs": "4096", "epochs": "10", "device": "auto",
            "variants": "default,torch_compile,mixed_precision,compile_step", "out": str(RESULTS)}


def median(values: list[float]) -> float:
    """The median; nan for no values (a run of one epoch has none after the first)."""
    if not values:
        return float("nan")
    values = sorted(values)
    mid = len(values) // 2
    return values[mid] if len(values) % 2 else (values[mid - 1] + values[mid]) / 2


def training_rate(task_name: str, num_envs: int, epochs: int, device: str, overrides: tuple[str, ...] = ()) -> dict:
    """Env steps/s of rl_games PPO training (rl_games' own 'fps total'), over `epochs` epochs after the first, and
    the run's CPU seconds (start-up included: on a CPU that other work shares, a proxy that waiting does not
    inflate). The run dir is a temporary one (nothing is saved)."""
    with tempfile.TemporaryDirectory(prefix="bench_train_") as run_dir:
        cmd = [sys.executable, str(ROOT / "train.py"), f"task={task_name}", f"num_envs={num_envs}",
               f"max_iterations={epochs}", "headless=True", f"sim_device={device}", f"rl_device={device}",
               f"hydra.run.dir={run_dir}", "verbose=True", "train.params.config.save_best_after=100000",
               "train.params.config.save_frequency=0", *overrides]
        children = resource.getrusage(resource.RUSAGE_CHILDREN)
        proc = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu_s = after.ru_utime + after.ru_stime - children.ru_utime - children.ru_stime  # the run's CPU time, all of it
    if proc.returncode != 0:
        return {"error": proc.stderr[-2000:]}
    lines = [line for line in proc.stdout.splitlines() if line.startswith("fps step:")]
    totals = [float(line.split("fps total:")[1].split()[0]) for line in lines[1:]]  # epoch 1 includes capture
    steps = [float(line.split("fps step:")[1].split()[0]) for line in lines[1:]]
    # Rollout share: env steps / wall time of play_steps (env + policy; rl_games syncs every step there).
    play = [float(line.split("fps step and policy inference:")[1].split()[0]) for line in lines[1:]]
    return {"fps_total": median(totals), "fps_step": median(steps), "fps_step_and_inference": median(play),
            "epochs": epochs, "cpu_s": cpu_s}


def main(argv: list[str]) -> None:
    args = parse_args(argv, DEFAULTS)
    variants = args["variants"].split(",")
    check_choices("variant(s)", variants, VARIANTS)
    device = args["device"]
    num_envs, epochs = int(args["num_envs"]), int(args["epochs"])
    rows = []
    for variant in variants:
        start = time.perf_counter()
        row = {"variant": variant, "overrides": list(VARIANTS[variant]),
               **training_rate(args["task"], num_envs, epochs, device, VARIANTS[variant])}
        row["wall_s"] = time.perf_counter() - start
        rows.append(row)
        print(json.dumps(row), flush=True)
    result = {"task": args["task"], "num_envs": num_envs, **stamp(device), "epochs": epochs, "rows": rows}
    print(f"\n{args['task']} PPO at {num_envs} envs on {result['card']} (commit {result['commit']}); "
          "env steps/s (fps total)")
    base = next((r["fps_total"] for r in rows if "fps_total" in r), None)
    for r in rows:
        if "error" in r:
            print(f"{r['variant']:>20}  error: {r['error'][-300:]}")
            continue
        print(f"{r['variant']:>20} {r['fps_total']:>12,.0f} {r['fps_total'] / base:>8.1%}  (run {r['wall_s']:.0f} s)")
    write_result(result, args["out"], "_train_variants")
