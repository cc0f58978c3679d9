"""What each step option costs: VecTask.step env steps/s for config variants of one task, in one process.

    python benchmarks/step_variants.py task=Humanoid num_envs=4096 [variants=default,randomize,deterministic]
        [steps=300] [device=cuda:0]

Variants: default (the shipped config), eager (no step graphs), whole (task.sim.whole_step_graph), compile
(task.sim.compile_step), compile_whole (both), randomize (the task YAML's randomization), deterministic
(task.sim.deterministic), deterministic_eager (the same without the step's torch graphs). Each row also says
whether two rollouts of the same seed and actions came out bit-identical (`repeatable`), which is what
`deterministic` buys on a GPU.
Writes JSON to benchmarks/results/<task>_<card>_variants.json.
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import torch  # noqa: E402

import throughput  # noqa: E402
from throughput import ROOT, card_name, commit, make_task, timed, write_result  # noqa: E402

VARIANTS = {
    "default": {},
    "eager": {"capture_step": False},
    "whole": {"whole_step_graph": True},
    "compile": {"compile_step": True},
    "compile_whole": {"compile_step": True, "whole_step_graph": True},
    "randomize": {"randomize": True},
    "deterministic": {"deterministic": True},
    # Without the step's torch CUDA graphs: tells whether a non-repeatable rollout comes from the physics or the graphs.
    "deterministic_eager": {"deterministic": True, "capture_step": False},
}


def parse_args(argv: list[str]) -> dict:
    args = throughput.parse_args(argv, {
        "task": "Humanoid", "num_envs": "4096", "variants": "default,randomize,deterministic", "steps": "300",
        "repeat_steps": "100", "device": "auto", "out": str(ROOT / "benchmarks" / "results")})
    unknown = [v for v in args["variants"].split(",") if v not in VARIANTS]
    if unknown:
        sys.exit(f"error: unknown variant(s) {unknown}; allowed: {', '.join(VARIANTS)}")
    return args


def rollout_state(task, steps: int) -> torch.Tensor:
    """qpos/qvel after `steps` steps from a fresh reset with seeded random actions."""
    task.generator.manual_seed(0)
    task.reset()
    gen = torch.Generator(device=task.device).manual_seed(1)
    for _ in range(steps):
        task.step(torch.rand(task.num_envs, task.num_actions, device=task.device, generator=gen) * 2 - 1)
    return torch.cat([task.sim.qpos, task.sim.qvel], -1).clone()


def measure(task_name: str, num_envs: int, device: str, variant: str, steps: int, repeat_steps: int) -> dict:
    options = dict(VARIANTS[variant])
    randomize = options.pop("randomize", False)
    start = time.perf_counter()
    task = make_task(task_name, num_envs, device, randomize=randomize, **options)
    task.reset()
    actions = torch.rand(num_envs, task.num_actions, device=device) * 2 - 1
    for _ in range(5):  # warm-up: eager steps, capture, compile
        task.step(actions)
    if device.startswith("cuda"):
        torch.cuda.synchronize()
    setup_s = time.perf_counter() - start
    rate = num_envs / timed(lambda: task.step(actions), steps, device)
    first, second = rollout_state(task, repeat_steps), rollout_state(task, repeat_steps)
    row = {"variant": variant, "options": VARIANTS[variant], "env_steps_per_s": rate, "setup_s": setup_s,
           "step_graph_mode": task.step_graph_mode, "repeatable": bool(torch.equal(first, second)),
           "repeat_max_abs_diff": float((first - second).abs().max()), "repeat_steps": repeat_steps}
    task.close()
    return row


def main() -> None:
    args = parse_args(sys.argv[1:])
    device = args["device"]
    num_envs, steps, repeat_steps = int(args["num_envs"]), int(args["steps"]), int(args["repeat_steps"])
    rows = []
    for variant in args["variants"].split(","):
        try:
            row = measure(args["task"], num_envs, device, variant, steps, repeat_steps)
        except Exception as error:  # one broken variant must not lose the others' numbers
            row = {"variant": variant, "options": VARIANTS[variant], "error": f"{type(error).__name__}: {error}"}
        rows.append(row)
        print(json.dumps(row), flush=True)
    base = next((r["env_steps_per_s"] for r in rows if "env_steps_per_s" in r), None)
    print(f"\n{args['task']} at {num_envs} envs on {card_name(device)} (commit {commit()}); VecTask.step env steps/s")
    print(f"{'variant':>14} {'steps/s':>12} {'vs first':>9} {'setup s':>8} {'repeatable':>10}  graph mode")
    for r in rows:
        if "error" in r:
            print(f"{r['variant']:>14}  error: {r['error'][:100]}")
            continue
        print(f"{r['variant']:>14} {r['env_steps_per_s']:>12,.0f} {r['env_steps_per_s'] / base:>8.1%} "
              f"{r['setup_s']:>8.1f} {str(r['repeatable']):>10}  {r['step_graph_mode']}")
    result = {"task": args["task"], "num_envs": num_envs, "device": device, "card": card_name(device),
              "commit": commit(), "steps": steps, "rows": rows}
    write_result(result, args["out"], "_variants")


if __name__ == "__main__":
    main()
