"""What the mixed map costs: `python benchmarks/checks/terrain_cost.py [num_envs] [device] [torch_threads]`.

- building IsaacGymEnvs' default mixed map (10 x 20 tiles of 8 m, 20 m border: a 1200 x 2000 heightfield) and
  compiling Ant with it;
- `Terrain.height_scan` at `num_envs` worlds over IsaacGymEnvs' 140 points, each sampling, per call;
- Ant's env steps/s on MuJoCo C (`physics=mujoco`) on flat ground, `rough` and `mixed` (default maps).
torch_threads defaults to 1: on a shared 2-core CPU torch's intra-op threads made each small op of the scan 20-30x
slower (8 ms instead of 0.3 ms at 256 x 140 points). docs/terrain.md quotes the figures."""

from __future__ import annotations

import sys
import time

import mujoco
import torch

from benchmarks.steps import step_rate
from isaacgym_envs import ASSETS_DIR, make, terrain
from isaacgym_envs.config import TerrainConfig


def build_times() -> tuple[float, float]:
    start = time.perf_counter()
    terrain.map_heights(TerrainConfig(type="mixed"))
    heights_s = time.perf_counter() - start
    start = time.perf_counter()
    spec = mujoco.MjSpec.from_file(str(ASSETS_DIR / "ant.xml"))
    terrain.add_to_spec(spec, TerrainConfig(type="mixed"), "Ant")
    spec.compile()
    return heights_s, time.perf_counter() - start


def scan_us(task, sampling: str, calls: int = 200) -> float:
    pos, quat = task.robot.root_pos_w, task.robot.root_quat_w
    run = lambda: task.terrain.height_scan(pos, quat, terrain.MEASURED_POINTS_X, terrain.MEASURED_POINTS_Y,  # noqa: E731
                                           sampling=sampling)
    run()
    if task.device.type == "cuda":
        torch.cuda.synchronize()
    start = time.perf_counter()
    for _ in range(calls):
        run()
    if task.device.type == "cuda":
        torch.cuda.synchronize()
    return (time.perf_counter() - start) / calls * 1e6


if __name__ == "__main__":
    num_envs = int(sys.argv[1]) if len(sys.argv) > 1 else 256
    device = sys.argv[2] if len(sys.argv) > 2 else "cpu"
    torch.set_num_threads(int(sys.argv[3]) if len(sys.argv) > 3 else 1)
    heights_s, compile_s = build_times()
    print(f"default mixed map: heights {heights_s:.2f} s, add_to_spec + compile of Ant {compile_s:.2f} s")
    rates = {}
    for kind in ("flat", "rough", "mixed"):
        task = make(task="Ant", num_envs=num_envs, sim_device=device, rl_device=device,
                    overrides=["physics=mujoco", f"task.terrain.type={kind}"])
        if kind == "mixed":
            for sampling in ("isaacgymenvs", "exact"):
                print(f"height_scan ({sampling}), {num_envs} worlds x 140 points: {scan_us(task, sampling):.0f} us")
        rates[kind] = step_rate(task, 100)
        task.close()
    print(", ".join(f"{kind} {rate:,.0f}" for kind, rate in rates.items()), f"env steps/s (Ant, {num_envs} worlds, "
          f"MuJoCo C)")
