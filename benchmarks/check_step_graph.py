"""Check on a GPU that the graph-captured step computes what the eager step computes (same seed, same actions).

    python benchmarks/check_step_graph.py task=Ant num_envs=1024 steps=30 [whole=1] [compile=1]

whole=1 checks the experimental single graph for the whole step (task.sim.whole_step_graph) instead; compile=1
also torch-compiles the torch work of the graphed step (task.sim.compile_step).
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import torch  # noqa: E402

from throughput import make_task  # noqa: E402


def rollout(task_name: str, num_envs: int, steps: int, capture: bool, whole: bool = False,
            compile_step: bool = False) -> tuple[list[torch.Tensor], str]:
    task = make_task(task_name, num_envs, "cuda:0", capture_step=capture, whole_step_graph=whole,
                     compile_step=compile_step)
    gen = torch.Generator(device="cuda:0").manual_seed(0)
    task.reset()
    out = []
    for _ in range(steps):
        actions = torch.rand(num_envs, task.num_actions, device="cuda:0", generator=gen) * 2 - 1
        obs, rew, done, _ = task.step(actions)
        out.append(torch.cat([obs["obs"], rew[:, None], done[:, None].float()], -1).clone())
    mode = task.step_graph_mode
    task.close()
    return out, mode


def main() -> None:
    args = dict(a.split("=", 1) for a in sys.argv[1:])
    name, n, steps = args.get("task", "Ant"), int(args.get("num_envs", 1024)), int(args.get("steps", 30))
    eager, _ = rollout(name, n, steps, capture=False)
    graphed, mode = rollout(name, n, steps, capture=True, whole=args.get("whole") == "1",
                            compile_step=args.get("compile") == "1")
    for i in (0, 4, 9, steps - 1):
        diff = (eager[i] - graphed[i]).abs().max().item()
        print(f"step {i + 1}: max |eager - graph| = {diff:.2e}")
    print(f"{name}: step graph mode = {mode}" + (" (torch-compiled)" if args.get("compile") == "1" else ""))


if __name__ == "__main__":
    main()
