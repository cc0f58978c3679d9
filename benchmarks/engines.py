"""MuJoCo C's two engines side by side, `mujoco_engine=batch` (`mujoco.batch`) and `rollout` (`mujoco.rollout`):
VecTask.step and rl_games PPO env steps/s per task, thread count and randomization, interleaved.

    python -m benchmarks engines [tasks=Ant,Humanoid,ShadowHand] [num_envs=4096] [threads=1,2] [randomize=0,1]
        [engines=batch,rollout] [chunks=6] [steps=5|Ant:5,ShadowHand:1] [warmup=2] [epochs=3] [rounds=2]
        [train=Ant:2:0,...] [label=] [out=DIR]

VecTask.step: each (task, threads, randomize) cell builds one task per engine in this process and times them in
turn, `steps` steps a chunk, A/B then B/A, `chunks` chunks each, so on a CPU that other work shares a slow spell
falls on both engines alike; the rate is the median over chunks. Beside it, the process's CPU seconds per 1000 env
steps (`time.process_time`, the physics threads' time included; the idle engine's threads sleep): a proxy that time
spent waiting for a core does not inflate, which on a loaded machine says more than the rate (it still counts
cache and memory contention). PPO: `train` names the task:threads:randomize cells that also train, `rounds` runs per
engine alternated A/B/B/A (`training.training_rate`, one train.py run of `epochs` epochs, the first not counted),
with each run's CPU seconds (start-up included). Writes <out>/engines_<card>[_<label>].json (a label keeps runs of
other cells apart); `python -m benchmarks table` renders them.
"""

from __future__ import annotations

import json
import os
import time

import torch

from benchmarks.common import RESULTS, make_task, parse_args, stamp, write_result
from benchmarks.training import median, training_rate
from isaacgym_envs.utils.errors import ConfigError

DEFAULTS = {"tasks": "Ant,Humanoid,ShadowHand", "num_envs": "4096", "threads": "1,2", "randomize": "0,1",
            "engines": "batch,rollout", "chunks": "6", "steps": "5", "warmup": "2", "epochs": "3", "rounds": "2",
            "train": "Ant:2:0,Humanoid:2:0,ShadowHand:2:0", "label": "", "out": str(RESULTS)}


def vectask_rows(task_name: str, num_envs: int, engines: list[str], threads: int, randomize: bool, steps: int,
                 warmup: int, chunks: int) -> dict[str, dict]:
    """engine -> median VecTask.step env steps/s and CPU seconds per 1000 env steps over interleaved chunks, or the
    one-line error that stopped the engine's task from being built (too many worlds for the RAM, say)."""
    tasks, actions, errors = {}, {}, {}
    for engine in engines:
        try:
            task = make_task(task_name, num_envs, "cpu", randomize=randomize, physics="mujoco",
                             extra=(f"mujoco_engine={engine}", f"physics_threads={threads}"))
        except ConfigError as error:
            errors[engine] = {"error": str(error)}
            continue
        if (task.sim.mujoco_engine, task.sim.threads) != (engine, threads):
            raise RuntimeError(f"asked for {engine} on {threads} threads, got {task.sim.mujoco_engine} on "
                               f"{task.sim.threads}")
        task.reset()
        actions[engine] = torch.rand(num_envs, task.num_actions, generator=torch.Generator().manual_seed(0)) * 2 - 1
        for _ in range(warmup):
            task.step(actions[engine])
        tasks[engine] = task
    built = [engine for engine in engines if engine in tasks]
    rates: dict[str, list[float]] = {engine: [] for engine in built}
    cpu: dict[str, list[float]] = {engine: [] for engine in built}
    for chunk in range(chunks):
        for engine in built if chunk % 2 == 0 else built[::-1]:  # A/B, then B/A
            task, start_cpu, start = tasks[engine], time.process_time(), time.perf_counter()
            for _ in range(steps):
                task.step(actions[engine])
            rates[engine].append(steps * num_envs / (time.perf_counter() - start))
            cpu[engine].append(1000 * (time.process_time() - start_cpu) / (steps * num_envs))
    for task in tasks.values():
        task.close()
    return {**errors, **{engine: {"vectask_steps_per_s": median(rates[engine]),
                                  "cpu_s_per_1000_steps": median(cpu[engine]), "vectask_chunks": rates[engine]}
                         for engine in built}}


def ppo_runs(task: str, num_envs: int, engines: list[str], threads: int, randomize: bool, epochs: int,
             rounds: int) -> dict[str, dict]:
    """engine -> median PPO fps total and CPU seconds per 1000 env steps over `rounds` train.py runs each."""
    runs: dict[str, list[dict]] = {engine: [] for engine in engines}
    for round_ in range(rounds):
        for engine in engines if round_ % 2 == 0 else engines[::-1]:
            runs[engine].append(training_rate(task, num_envs, epochs, "cpu",
                                              ("physics=mujoco", f"mujoco_engine={engine}",
                                               f"physics_threads={threads}", f"randomize={randomize}")))
    out = {}
    for engine, results in runs.items():
        ok = [r for r in results if "fps_total" in r]
        out[engine] = {"ppo_runs": results}
        if ok:  # the runs' CPU seconds: the same env steps on each engine, so their ratio is the proxy's
            out[engine]["fps_total"] = median([r["fps_total"] for r in ok])
            out[engine]["ppo_cpu_s"] = median([r["cpu_s"] for r in ok])
    return out


def main(argv: list[str]) -> None:
    args = parse_args(argv, DEFAULTS)
    tasks, engines = args["tasks"].split(","), args["engines"].split(",")
    threads = [int(t) for t in args["threads"].split(",")]
    randomize = [bool(int(r)) for r in args["randomize"].split(",")]
    num_envs, chunks, warmup = (int(args[k]) for k in ("num_envs", "chunks", "warmup"))
    per_task = dict(item.split(":") for item in args["steps"].split(",")) if ":" in args["steps"] else {}
    steps = {task: int(per_task.get(task, 5) if per_task else args["steps"]) for task in tasks}
    train = {tuple(cell.split(":")) for cell in args["train"].split(",") if cell}
    rows = []
    for task in tasks:
        for t in threads:
            for r in randomize:
                cell = vectask_rows(task, num_envs, engines, t, r, steps[task], warmup, chunks)
                built = [engine for engine in engines if "error" not in cell[engine]]
                if (task, str(t), str(int(r))) in train:
                    for engine, ppo in ppo_runs(task, num_envs, built, t, r, int(args["epochs"]),
                                                int(args["rounds"])).items():
                        cell[engine].update(ppo)
                load = os.getloadavg()[0]  # the 1-minute load average as the cell ends: how shared the CPU was
                for engine in engines:
                    row = {"task": task, "threads": t, "randomize": r, "engine": engine, **cell[engine],
                           "load_average": load}
                    rows.append(row)
                    print(json.dumps(row), flush=True)
                result = {"task": "engines", "benchmark": "engines", "num_envs": num_envs, **stamp("cpu"),
                          "command": "python -m benchmarks engines " + " ".join(argv), "chunks": chunks,
                          "steps": steps, "rows": rows}
                # after each cell: a stopped run keeps what it measured
                write_result(result, args["out"], f"_{args['label']}" if args["label"] else "")
    print(f"\nMuJoCo C engines at {num_envs} worlds on {result['card']} (commit {result['commit']})")
    for row in rows:
        if "error" in row:
            print(f"{row['task']:>11} threads={row['threads']} randomize={int(row['randomize'])} {row['engine']:>8}: "
                  f"{row['error']}")
            continue
        print(f"{row['task']:>11} threads={row['threads']} randomize={int(row['randomize'])} {row['engine']:>8}: "
              f"VecTask {row['vectask_steps_per_s']:>9,.0f}/s, {row['cpu_s_per_1000_steps']:.3f} CPU s/1000 steps"
              + (f", PPO {row['fps_total']:,.0f}/s ({row['ppo_cpu_s']:.0f} CPU s a run)" if "fps_total" in row
                 else ""))
