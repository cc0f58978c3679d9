"""MuJoCo C's two engines side by side, `mujoco_engine=batch` (`mujoco.batch`) and `rollout` (`mujoco.rollout`):
VecTask.step and rl_games PPO env steps/s per task, thread count and randomization, interleaved.

    python -m benchmarks engines [tasks=Ant,Humanoid,ShadowHand] [num_envs=4096] [threads=1,2] [randomize=0,1]
        [engines=batch,rollout] [rounds=2] [steps=20|Ant:20,ShadowHand:2] [warmup=3] [epochs=3]
        [train=Ant:2:0,...] [out=DIR]

Each round measures every (task, threads, randomize) cell on each engine in turn, so on a CPU that other work shares,
a slow spell falls on both engines alike (A/B/A/B); a cell's figure is the median over rounds. Beside the wall-clock
rate, each VecTask row gives the process's CPU seconds per 1000 env steps (`time.process_time`, the physics
threads' time included): a proxy that time the process spends waiting for a core does not inflate, which on a
loaded machine says more than the rate (it still counts cache and memory contention). `train` names the
task:threads:randomize cells that also run PPO (`training.training_rate`, one train.py run of `epochs` epochs each,
the first not counted), since a PPO run costs minutes a cell on a CPU. Writes <out>/engines_<card>.json; `python -m
benchmarks table` renders it.
"""

from __future__ import annotations

import json
import time

from benchmarks.common import RESULTS, make_task, parse_args, stamp, write_result
from benchmarks.steps import step_rate
from benchmarks.training import median, training_rate

DEFAULTS = {"tasks": "Ant,Humanoid,ShadowHand", "num_envs": "4096", "threads": "1,2", "randomize": "0,1",
            "engines": "batch,rollout", "rounds": "2", "steps": "20", "warmup": "3", "epochs": "3",
            "train": "Ant:2:0,Humanoid:2:0,ShadowHand:2:0", "out": str(RESULTS)}


def vectask_row(task_name: str, num_envs: int, engine: str, threads: int, randomize: bool, steps: int,
                warmup: int) -> dict:
    """VecTask.step env steps/s and CPU seconds per 1000 env steps of one engine in one cell."""
    task = make_task(task_name, num_envs, "cpu", randomize=randomize, physics="mujoco",
                     extra=(f"mujoco_engine={engine}", f"physics_threads={threads}"))
    assert task.sim.mujoco_engine == engine and task.sim.threads == threads
    cpu = time.process_time()
    rate = step_rate(task, steps, warmup)
    cpu = time.process_time() - cpu
    task.close()
    return {"vectask_steps_per_s": rate, "cpu_s_per_1000_steps": 1000 * cpu / ((steps + warmup + 1) * num_envs)}


def main(argv: list[str]) -> None:
    args = parse_args(argv, DEFAULTS)
    tasks, engines = args["tasks"].split(","), args["engines"].split(",")
    threads = [int(t) for t in args["threads"].split(",")]
    randomize = [bool(int(r)) for r in args["randomize"].split(",")]
    num_envs, rounds, warmup = (int(args[k]) for k in ("num_envs", "rounds", "warmup"))
    per_task = dict(item.split(":") for item in args["steps"].split(",")) if ":" in args["steps"] else {}
    steps = {task: int(per_task.get(task, args["steps"] if not per_task else 20)) for task in tasks}
    train = {tuple(cell.split(":")) for cell in args["train"].split(",") if cell}
    cells = [(task, t, r) for task in tasks for t in threads for r in randomize]
    samples: dict[tuple, list[dict]] = {}
    for round_ in range(rounds):
        for task, t, r in cells:
            for engine in engines if round_ % 2 == 0 else engines[::-1]:  # A/B, then B/A
                sample = vectask_row(task, num_envs, engine, t, r, steps[task], warmup)
                if (task, str(t), str(int(r))) in train:
                    fps = training_rate(task, num_envs, int(args["epochs"]), "cpu",
                                        ("physics=mujoco", f"mujoco_engine={engine}", f"physics_threads={t}",
                                         f"randomize={r}"))
                    sample["fps_total"] = fps.get("fps_total", float("nan"))
                sample["round"] = round_
                samples.setdefault((task, t, r, engine), []).append(sample)
                print(json.dumps({"task": task, "threads": t, "randomize": r, "engine": engine, **sample}),
                      flush=True)
    rows = []
    for (task, t, r, engine), runs in samples.items():
        row = {"task": task, "threads": t, "randomize": r, "engine": engine, "samples": runs}
        for key in ("vectask_steps_per_s", "cpu_s_per_1000_steps", "fps_total"):
            values = [run[key] for run in runs if key in run]
            if values:
                row[key] = median(values)
        rows.append(row)
    result = {"task": "engines", "benchmark": "engines", "num_envs": num_envs, **stamp("cpu"),
              "command": "python -m benchmarks engines " + " ".join(argv), "rounds": rounds, "steps": steps,
              "rows": rows}
    print(f"\nMuJoCo C engines at {num_envs} worlds on {result['card']} (commit {result['commit']}), medians of "
          f"{rounds} rounds")
    for row in rows:
        print(f"{row['task']:>11} threads={row['threads']} randomize={int(row['randomize'])} {row['engine']:>8}: "
              f"VecTask {row['vectask_steps_per_s']:>9,.0f}/s, {row['cpu_s_per_1000_steps']:.3f} CPU s/1000 steps"
              + (f", PPO {row['fps_total']:,.0f}/s" if "fps_total" in row else ""))
    write_result(result, args["out"])
