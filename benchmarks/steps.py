"""What each step option costs: VecTask.step env steps/s for config variants of one task, in one process.

    python -m benchmarks steps task=Humanoid num_envs=4096 [variants=default,randomize,deterministic]
        [steps=300] [repeat_steps=100] [check_steps=0] [device=auto] [out=benchmarks/results]

Variants: default (the shipped config), eager (no step graphs), whole (task.sim.whole_step_graph), compile
(task.sim.compile_step), compile_whole (both), randomize (the task YAML's randomization), rough
(task.terrain.type=rough: the heightfield ground of docs/terrain.md), slopes and restitution (randomize with
ground slopes of 0-15 degrees, or a restitution of 0.1-0.3, added: compare with randomize), deterministic
(task.sim.deterministic), deterministic_eager (the same without the step's torch graphs). Each row also says
whether two rollouts of the same seed and actions came out bit-identical (`repeatable`), which is what
`deterministic` buys on a GPU. With check_steps=N each row also gives the largest |eager - variant| of the
observations, rewards and dones over N seeded steps against an eager (no step graph) rollout (`vs_eager`, at steps
1, 5, 10 and N): whether a captured or compiled step computes what the eager step computes.
`throughput` times its VecTask rate with `step_rate` here. Writes <out>/<task>_<card>_variants.json.
"""

from __future__ import annotations

import json
import time

import torch

from benchmarks.common import RESULTS, check_choices, make_task, parse_args, stamp, synchronize, timed, write_result

VARIANTS = {
    "default": {},
    "eager": {"capture_step": False},
    "whole": {"whole_step_graph": True},
    "compile": {"compile_step": True},
    "compile_whole": {"compile_step": True, "whole_step_graph": True},
    "randomize": {"randomize": True},
    "rough": {"terrain": "rough"},  # task.terrain.type=rough: the tiled heightfield ground (Ant, Humanoid)
    # The task YAML's randomization plus one entry of docs/randomization.md: compare with the randomize row.
    "slopes": {"randomize": True, "extra": ("task.randomization.terrain.slope_deg=[0,15]",)},
    "restitution": {"randomize": True, "extra": ("task.randomization.physics.restitution.enabled=true",
                                                 "task.randomization.physics.restitution.range=[0.1,0.3]")},
    "deterministic": {"deterministic": True},
    # Without the step's torch CUDA graphs: tells whether a non-repeatable rollout comes from the physics or the graphs.
    "deterministic_eager": {"deterministic": True, "capture_step": False},
}
DEFAULTS = {"task": "Humanoid", "num_envs": "4096", "variants": "default,randomize,deterministic", "steps": "300",
            "repeat_steps": "100", "check_steps": "0", "device": "auto", "out": str(RESULTS)}
WARMUP_STEPS = 5  # eager steps, capture, compile


def build(task_name: str, num_envs: int, device: str, variant: str):
    options = dict(VARIANTS[variant])
    randomize = options.pop("randomize", False)
    terrain = options.pop("terrain", "flat")
    return make_task(task_name, num_envs, device, randomize=randomize, terrain=terrain, **options)


def step_rate(task, steps: int, warmup: int = WARMUP_STEPS) -> float:
    """VecTask.step env steps/s with fixed random actions, after `warmup` steps from a reset."""
    task.reset()
    actions = torch.rand(task.num_envs, task.num_actions, device=task.device) * 2 - 1
    for _ in range(warmup):
        task.step(actions)
    return task.num_envs / timed(lambda: task.step(actions), steps, str(task.device))


def rollout_state(task, steps: int) -> torch.Tensor:
    """qpos/qvel after `steps` steps from a fresh reset with seeded random actions."""
    task.generator.manual_seed(0)
    task.reset()
    gen = torch.Generator(device=task.device).manual_seed(1)
    for _ in range(steps):
        task.step(torch.rand(task.num_envs, task.num_actions, device=task.device, generator=gen) * 2 - 1)
    return torch.cat([task.sim.qpos, task.sim.qvel], -1).clone()


def rollout_outputs(task, steps: int) -> list[torch.Tensor]:
    """(obs, reward, done) per step from a reset with seeded random actions, for the eager comparison."""
    gen = torch.Generator(device=task.device).manual_seed(0)
    task.generator.manual_seed(0)
    task.reset()
    out = []
    for _ in range(steps):
        actions = torch.rand(task.num_envs, task.num_actions, device=task.device, generator=gen) * 2 - 1
        obs, rew, done, _ = task.step(actions)
        out.append(torch.cat([obs["obs"], rew[:, None], done[:, None].float()], -1).clone())
    return out


def vs_eager(eager: list[torch.Tensor], other: list[torch.Tensor]) -> dict[str, float]:
    """Largest |eager - other| at steps 1, 5, 10 and the last."""
    picks = sorted({i for i in (0, 4, 9, len(eager) - 1) if i < len(eager)})
    return {str(i + 1): float((eager[i] - other[i]).abs().max()) for i in picks}


def measure(task_name: str, num_envs: int, device: str, variant: str, steps: int, repeat_steps: int,
            eager: list[torch.Tensor] | None = None) -> dict:
    start = time.perf_counter()
    task = build(task_name, num_envs, device, variant)
    task.reset()
    actions = torch.rand(num_envs, task.num_actions, device=device) * 2 - 1
    for _ in range(WARMUP_STEPS):
        task.step(actions)
    synchronize(device)
    setup_s = time.perf_counter() - start
    rate = step_rate(task, steps)
    first, second = rollout_state(task, repeat_steps), rollout_state(task, repeat_steps)
    row = {"variant": variant, "options": VARIANTS[variant], "env_steps_per_s": rate, "setup_s": setup_s,
           "step_graph_mode": task.step_graph_mode, "repeatable": bool(torch.equal(first, second)),
           "repeat_max_abs_diff": float((first - second).abs().max()), "repeat_steps": repeat_steps}
    if eager is not None:
        row["vs_eager"] = vs_eager(eager, rollout_outputs(task, len(eager)))
    task.close()
    return row


def main(argv: list[str]) -> None:
    args = parse_args(argv, DEFAULTS)
    variants = args["variants"].split(",")
    check_choices("variant(s)", variants, VARIANTS)
    device = args["device"]
    num_envs, steps, repeat_steps = int(args["num_envs"]), int(args["steps"]), int(args["repeat_steps"])
    check_steps = int(args["check_steps"])
    eager = None
    if check_steps > 0:
        task = build(args["task"], num_envs, device, "eager")
        eager = rollout_outputs(task, check_steps)
        task.close()
    rows = []
    for variant in variants:
        try:
            row = measure(args["task"], num_envs, device, variant, steps, repeat_steps, eager)
        except Exception as error:  # one broken variant must not lose the others' numbers
            row = {"variant": variant, "options": VARIANTS[variant], "error": f"{type(error).__name__}: {error}"}
        rows.append(row)
        print(json.dumps(row), flush=True)
    result = {"task": args["task"], "num_envs": num_envs, **stamp(device), "steps": steps, "rows": rows}
    base = next((r["env_steps_per_s"] for r in rows if "env_steps_per_s" in r), None)
    print(f"\n{args['task']} at {num_envs} envs on {result['card']} (commit {result['commit']}); "
          "VecTask.step env steps/s")
    print(f"{'variant':>19} {'steps/s':>12} {'vs first':>9} {'setup s':>8} {'repeatable':>10}  graph mode"
          + ("  (max |eager - variant| by step)" if eager else ""))
    for r in rows:
        if "error" in r:
            print(f"{r['variant']:>19}  error: {r['error'][:100]}")
            continue
        check = "  " + ", ".join(f"{k}: {v:.1e}" for k, v in r["vs_eager"].items()) if eager else ""
        print(f"{r['variant']:>19} {r['env_steps_per_s']:>12,.0f} {r['env_steps_per_s'] / base:>8.1%} "
              f"{r['setup_s']:>8.1f} {str(r['repeatable']):>10}  {r['step_graph_mode']}{check}")
    write_result(result, args["out"], "_variants")
