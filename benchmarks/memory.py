"""A CPU training run's RAM per world, for train.py's memory check: peak RSS of `train.py` at two sizes.

    python -m benchmarks memory [tasks=Cartpole,Ant,Humanoid] [physics=mujoco] [sizes=1024,8192] [out=DIR]
                                [config_dir=DIR]

`mujoco_engine`: batch (the default) or rollout, for physics=mujoco.
`config_dir`: a folder of task/train configs (train.py's `-cd`), for one's own task: its recorded figure then gives
it train.py's pre-flight check too (without one, only the simulation layer's lower bound checks it).

Runs `train.py task=T num_envs=n max_iterations=1 sim_device=cpu rl_device=cpu physics=P` at each size from a
scratch working dir, reads each process's peak resident memory (the kernel's ru_maxrss, from `os.wait4`), and
records the slope, (peak at the larger size - peak at the smaller) / (difference in worlds), as `cpu_bytes_per_world`:
the simulation, the task's buffers, rl_games' rollout buffers and the PPO update's activations together, without
the process's fixed cost (Python, torch, the compiled model). One epoch is enough: the rollout buffers are full by
its end and PPO's minibatches grow with `num_envs`. memory.py reads the figure (it is checked before torch loads).
A camera task's row also records its camera tensors' bytes per world (`image_bytes_per_world`), by which memory.py
scales the figure for other camera settings.
Writes <out>/memory_<card>_<physics>.json (default out: benchmarks/results), keeping the rows of tasks not measured
this time (so `tasks=ShadowHand` adds ShadowHand's row to the others).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

from benchmarks.common import RESULTS, ROOT, card_slug, parse_args, stamp

DEFAULTS = {"tasks": "Cartpole,Ant,Humanoid", "physics": "mujoco", "sizes": "1024,8192", "out": str(RESULTS),
            "config_dir": "", "mujoco_engine": "batch"}


def peak_rss_bytes(task: str, num_envs: int, physics: str, cwd: str, config_dir: str = "",
                   mujoco_engine: str = "batch") -> int:
    """Peak RSS of one `train.py` run of one epoch (ru_maxrss is KiB on Linux)."""
    where = ["-cd", str(Path(config_dir).resolve())] if config_dir else []
    args = [sys.executable, str(ROOT / "train.py"), *where, f"task={task}", f"num_envs={num_envs}", "max_iterations=1",
            "sim_device=cpu", "rl_device=cpu", "headless=True", f"physics={physics}", f"mujoco_engine={mujoco_engine}",
            "experiment=memory",
            f"hydra.run.dir={cwd}/runs/{task}_{physics}_{num_envs}"]
    proc = subprocess.Popen(args, cwd=cwd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    _, status, usage = os.wait4(proc.pid, 0)
    proc.returncode = os.waitstatus_to_exitcode(status)
    if proc.returncode != 0:
        raise RuntimeError(f"{' '.join(args[1:])} exited {proc.returncode}: {proc.stderr.read()[-2000:]}")
    return int(usage.ru_maxrss) * 1024


def camera_bytes(task: str, config_dir: str = "") -> int:
    """The camera tensors' bytes per world of the task's YAML (what the run measured): memory.py scales a camera
    task's figure by a run's own against these."""
    from omegaconf import OmegaConf

    from isaacgym_envs.api import compose_config
    from isaacgym_envs.config import camera_tensor_bytes

    cfg = compose_config([f"task={task}"], [config_dir] if config_dir else [])
    return camera_tensor_bytes(OmegaConf.select(cfg, "task.env.cameras")) or 0


def kept_rows(path: Path, measured: set[str]) -> list[dict]:
    """The rows of an earlier result at `path` for tasks not in `measured`, each with the commit and date it was
    measured at (the file's stamp is this run's)."""
    try:
        earlier = json.loads(path.read_text())
    except (OSError, ValueError):
        return []
    stamp_of = {"commit": earlier.get("commit"), "date": earlier.get("date")}
    return [{**stamp_of, **row} for row in earlier.get("rows", []) if row.get("task") not in measured]


def main(argv: list[str]) -> None:
    args = parse_args(argv, DEFAULTS)
    small, large = (int(v) for v in args["sizes"].split(","))
    # physics=mujoco's rows are the default engine's (train.py's pre-flight reads them); the rollout engine's are
    # recorded apart, as physics "mujoco_rollout", for the comparison in RESULTS.md.
    rollout = args["physics"] == "mujoco" and args["mujoco_engine"] == "rollout"
    physics = "mujoco_rollout" if rollout else args["physics"]
    rows = []
    with tempfile.TemporaryDirectory(prefix="bench_memory_") as cwd:
        for task in args["tasks"].split(","):
            peaks = {n: peak_rss_bytes(task, n, args["physics"], cwd, args["config_dir"], args["mujoco_engine"])
                     for n in (small, large)}
            per_world = (peaks[large] - peaks[small]) / (large - small)
            rows.append({"task": task, "physics": physics, "sizes": [small, large],
                         "peak_rss_bytes": [peaks[small], peaks[large]], "cpu_bytes_per_world": per_world,
                         **({"image_bytes_per_world": images} if (images := camera_bytes(task, args["config_dir"]))
                            else {})})
            print(f"{task:10s} {physics:6s} peak RSS {peaks[small] / 2**20:7.0f} MiB at {small} worlds, "
                  f"{peaks[large] / 2**20:7.0f} MiB at {large}: {per_world / 1024:6.1f} KiB per world", flush=True)
    result = {"benchmark": "memory", **stamp("cpu"), "command": "python -m benchmarks memory " + " ".join(argv),
              "rows": rows}
    out = Path(args["out"])
    out.mkdir(parents=True, exist_ok=True)
    path = out / f"memory_{card_slug(result['card'])}_{physics}.json"
    result["rows"] = kept_rows(path, {row["task"] for row in rows}) + rows
    path.write_text(json.dumps(result, indent=2) + "\n")
    print(f"wrote {path}")
