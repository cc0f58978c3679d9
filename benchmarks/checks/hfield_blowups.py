"""How often do AnymalTerrain's worlds blow up on each engine? `python benchmarks/checks/hfield_blowups.py [steps=300]
[worlds=64] [extra overrides]`: random actions on IsaacGymEnvs' mixed map, on MuJoCo C and on MuJoCo Warp (Warp's
CPU device here, CUDA on a card), counting the world-steps with a joint faster than 100 and 1000 rad/s (or a base
faster than that in m/s) and, on Warp, the deepest contact. docs/legged.md ("Known problems on MuJoCo Warp") quotes
the figures; the health guard (tasks/base/health.py) resets worlds past `task.sim.max_qvel`.
"""

from __future__ import annotations

import sys

import numpy as np
import torch

from isaacgym_envs.api import build_task, compose, resolve_devices

SPEEDS = (100.0, 1000.0)


def count_blowups(physics: str, steps: int, worlds: int, extra: list[str]) -> dict[str, float]:
    config = compose(["task=AnymalTerrain", f"num_envs={worlds}", f"physics={physics}", "headless=True", *extra])
    task = build_task(config, *resolve_devices(config.top), seed=0)
    generator = torch.Generator(device=task.device).manual_seed(0)
    over = [0] * len(SPEEDS)
    deepest = 0.0
    task.reset()
    for _ in range(steps):
        actions = torch.randn(task.num_envs, task.num_actions, device=task.device, generator=generator)
        task.step(actions.clamp(-1.0, 1.0))
        fastest = task.sim.qvel.abs().amax(-1)
        over = [n + int((fastest > speed).sum()) for n, speed in zip(over, SPEEDS)]
        if physics == "warp":  # the last substep's contacts, all worlds
            data = task.sim.data
            count = int(data.nacon.numpy()[0])
            if count:
                deepest = min(deepest, float(np.min(data.contact.dist.numpy()[:count])))
    world_steps = steps * task.num_envs
    result = {f"share_faster_than_{speed:g}": n / world_steps for n, speed in zip(over, SPEEDS)}
    result.update(deepest_contact_m=deepest, reset_as_unstable=float(task.health.totals[0]))
    task.close()
    return result


def main(argv: list[str]) -> None:
    options = dict(arg.split("=", 1) for arg in argv if arg.split("=", 1)[0] in ("steps", "worlds"))
    extra = [arg for arg in argv if arg.split("=", 1)[0] not in ("steps", "worlds")]
    steps, worlds = int(options.get("steps", 300)), int(options.get("worlds", 64))
    for physics in ("mujoco", "warp"):
        figures = count_blowups(physics, steps, worlds, ["task.sim.max_qvel=1e30", *extra])  # count, do not reset
        print(f"{physics}: {steps} steps x {worlds} worlds: " + ", ".join(
            f"{name} {value:.4g}" for name, value in figures.items()), flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
