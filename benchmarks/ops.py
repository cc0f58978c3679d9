"""Torch ops one control step dispatches around the physics, per task: a CPU proxy for launch overhead on a GPU.

    python -m benchmarks ops [tasks=Ant,Humanoid,ShadowHand] [randomize=0|1] [num_envs=64]

Each op that is not a view is about one kernel launch on CUDA (~2 us each inside a graph on an H100). Counts the
aten ops of `_pre_body` and `_post_body` after three warm-up steps, on the CPU device.
"""

from __future__ import annotations

import collections

import torch
from torch.utils._python_dispatch import TorchDispatchMode

from benchmarks.common import make_task, parse_args

VIEW_OPS = ("view", "slice", "select", "unsqueeze", "expand", "alias", "detach", "unbind", "split", "as_strided")


class OpCounter(TorchDispatchMode):
    def __init__(self) -> None:
        super().__init__()
        self.counts: collections.Counter[str] = collections.Counter()

    def __torch_dispatch__(self, func, types, args=(), kwargs=None):
        self.counts[str(func)] += 1
        return func(*args, **(kwargs or {}))

    def kernels(self) -> int:
        return sum(n for op, n in self.counts.items() if not any(v in op for v in VIEW_OPS))


DEFAULTS = {"tasks": "Ant,Humanoid,ShadowHand", "randomize": "0", "num_envs": "64", "device": "cpu"}


def main(argv: list[str]) -> None:
    args = parse_args(argv, DEFAULTS)
    n = int(args["num_envs"])
    for name in args["tasks"].split(","):
        task = make_task(name, n, args["device"], randomize=args["randomize"] == "1")
        task.reset()
        actions = torch.zeros(n, task.num_actions, device=args["device"])
        for _ in range(3):
            task.step(actions)
        counts = []
        for part in (task._pre_body, task._post_body):
            counter = OpCounter()
            with counter:
                part()
            counts.append(counter.kernels())
        print(f"{name} (randomize={args['randomize']}): {counts[0]} ops before the physics, {counts[1]} after "
              f"({sum(counts)} per step, views not counted)")
        task.close()

