"""What the refresh after the substeps costs: `Simulation.step` time per control step for each REFRESH_MODES mode.

    python -m benchmarks refresh [task=ShadowHand] [num_envs=16] [steps=20] [device=auto]
"""

from __future__ import annotations

from benchmarks.common import make_task, parse_args, timed
from isaacgym_envs.sim import REFRESH_MODES
from isaacgym_envs.sim.warp import WarpSimulation

DEFAULTS = {"task": "ShadowHand", "num_envs": "16", "steps": "20", "device": "auto"}


def main(argv: list[str]) -> None:
    args = parse_args(argv, DEFAULTS)
    device, num_envs = args["device"], int(args["num_envs"])
    task = make_task(args["task"], num_envs, device)
    for mode in REFRESH_MODES:
        sim = WarpSimulation(task.mj_model, num_envs, device, substeps=task.sim.substeps,
                         buffer_sizes=task.sim.buffer_sizes, use_graph=True, refresh=mode)
        sim.step()  # capture
        seconds = timed(sim.step, int(args["steps"]), device)
        print(f"{args['task']} refresh={mode}: {seconds * 1e3:.1f} ms per control step ({num_envs} worlds, {device})")
        sim.close()
    task.close()

