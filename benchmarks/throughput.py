"""Side-by-side throughput of each physics engine: the bare engine, VecTask.step and rl_games PPO, in one process.

    python -m benchmarks throughput task=Ant num_envs=1024,4096,16384 [epochs=10] [steps=200] [cpu_steps=200]
        [device=auto] [physics=warp,mujoco] [out=benchmarks/results]

`physics`: the engines to measure, one table row each per num_envs (default: warp on CUDA; warp,mujoco on the CPU,
where MuJoCo C runs on every core). Prints one table and writes JSON (card, date, versions, commit) to
<out>/<task>_<card>.json. Rates are env (control) steps per second unless marked physics; the raw rate is physics
steps / substeps: graph-captured `mjw.step` for warp; for mujoco, its engine's own call once per control step
(`mujoco.batch.Batch.step`, or `mujoco.rollout` with the state fed back for mujoco_engine=rollout: what
`Simulation.step` does, without the torch views). The VecTask rate is `steps.step_rate`
(the `default` step variant; on CUDA also the `eager` one), the PPO rate `training.training_rate` (the `default`
training variant).
"""

from __future__ import annotations

import json
import os
import time

import mujoco
import numpy as np
import torch

from benchmarks import PROCESS_START
from benchmarks.common import RESULTS, check_choices, make_task, parse_args, stamp, timed, write_result
from benchmarks.steps import step_rate
from benchmarks.training import training_rate

T_IMPORTED = time.perf_counter()
DEFAULTS = {"task": "Ant", "num_envs": "4096", "epochs": "10", "device": "auto", "steps": "200", "cpu_steps": "200",
            "physics": "", "out": str(RESULTS)}


def raw_sim_rate(task, steps: int, device: str) -> float:
    """Physics steps/s of bare mjw.step on the task's own model, graph-captured, random controls."""
    from isaacgym_envs.sim.warp import WarpSimulation

    sim = WarpSimulation(task.mj_model, task.num_envs, device, substeps=task.sim.substeps,
                     buffer_sizes=task.sim.buffer_sizes, use_graph=True)
    sim.ctrl.uniform_(-1, 1)
    seconds = timed(sim.step, steps, device)
    sim.close()
    return task.num_envs * task.sim.substeps / seconds


def rollout_rate(mj_model: mujoco.MjModel, num_envs: int, substeps: int, steps: int) -> float:
    """Env steps/s of bare `mujoco.rollout` on every core: one call per control step (`substeps` physics steps),
    the state fed back, random controls; no torch and no task around it."""
    from mujoco import rollout

    from isaacgym_envs.sim import available_cores

    threads = available_cores()
    full = mujoco.mjtState.mjSTATE_FULLPHYSICS
    data = mujoco.MjData(mj_model)
    state = np.zeros((num_envs, mujoco.mj_stateSize(mj_model, full)))
    mujoco.mj_getState(mj_model, data, state[0], full)
    state[:] = state[0]
    out = np.empty((num_envs, substeps, state.shape[1]))
    sensors = np.empty((num_envs, substeps, mj_model.nsensordata))
    control = np.random.uniform(-1, 1, (num_envs, substeps, mj_model.nu))
    models, datas = [mj_model] * num_envs, [mujoco.MjData(mj_model) for _ in range(threads)]
    with rollout.Rollout(nthread=threads) as runner:
        def one_step() -> None:
            runner.rollout(models, datas, state, control, skip_checks=True, nstep=substeps, state=out,
                           sensordata=sensors)
            state[:] = out[:, -1]

        one_step()
        seconds = timed(one_step, steps, "cpu")
    return num_envs / seconds


def batch_rate(mj_model: mujoco.MjModel, num_envs: int, substeps: int, steps: int) -> float:
    """Env steps/s of bare `mujoco.batch.Batch.step` on every core (the default MuJoCo C engine's stepping): one call
    of `substeps` physics steps per control step, random controls; no torch and no task around it."""
    from mujoco import batch

    from isaacgym_envs.sim import available_cores

    sims = batch.Batch(mj_model, num_envs, nthread=available_cores())
    sims.bind("ctrl")[:] = np.random.uniform(-1, 1, (num_envs, mj_model.nu))
    for name in ("sensordata", "actuator_force"):  # what the engine reads after each call
        sims.bind(name)
    seconds = timed(lambda: sims.step(nstep=substeps), steps, "cpu")
    return num_envs / seconds


def mujoco_c_rate(mj_model: mujoco.MjModel, substeps: int, steps: int) -> tuple[float, int]:
    """Physics steps/s of MuJoCo C's multi-threaded rollout on all host cores (64 worlds per thread)."""
    from mujoco import rollout

    threads = os.cpu_count() or 1
    nworld = 64 * threads
    datas = [mujoco.MjData(mj_model) for _ in range(threads)]
    state0 = np.zeros((nworld, mujoco.mj_stateSize(mj_model, mujoco.mjtState.mjSTATE_FULLPHYSICS)))
    data = mujoco.MjData(mj_model)
    mujoco.mj_forward(mj_model, data)
    full = mujoco.mjtState.mjSTATE_FULLPHYSICS
    mujoco.mj_getState(mj_model, data, state0[0], full)
    state0[:] = state0[0]
    control = np.random.uniform(-1, 1, (nworld, steps, mj_model.nu))
    with rollout.Rollout(nthread=threads) as runner:
        runner.rollout([mj_model] * nworld, datas, state0, control)  # warm-up
        start = time.perf_counter()
        runner.rollout([mj_model] * nworld, datas, state0, control)
        seconds = time.perf_counter() - start
    return nworld * steps / seconds, threads


def engine_row(args: dict, engine: str, num_envs: int, steps: int, epochs: int,
               time_first_step: bool) -> tuple[dict, mujoco.MjModel, tuple | None]:
    """One table row: the bare engine, VecTask.step and PPO of `engine` at `num_envs` (MuJoCo C on the CPU)."""
    device = args["device"] if engine == "warp" else "cpu"
    if device.startswith("cuda"):
        torch.cuda.reset_peak_memory_stats()
    free_before = torch.cuda.mem_get_info()[0] if device.startswith("cuda") else 0
    t_build = time.perf_counter()
    task = make_task(args["task"], num_envs, device, physics=engine)
    first = None
    if time_first_step:
        t_built = time.perf_counter()
        task.reset()
        task.step(torch.zeros(task.num_envs, task.num_actions, device=device))
        if device.startswith("cuda"):
            torch.cuda.synchronize()
        t_stepped = time.perf_counter()
        # Where the start goes: module imports, building the task (model upload, Warp module loads), first step
        # (graph capture and the kernels' first launches).
        first = (t_stepped - PROCESS_START, {"imports_s": T_IMPORTED - PROCESS_START,
                                             "build_task_s": t_built - t_build, "first_step_s": t_stepped - t_built})
    used = (free_before - torch.cuda.mem_get_info()[0]) if device.startswith("cuda") else 0
    substeps = task.sim.substeps
    if engine == "warp":
        raw = raw_sim_rate(task, steps, device) / substeps
    elif task.sim.mujoco_engine == "batch":
        raw = batch_rate(task.mj_model, num_envs, substeps, steps)
    else:
        raw = rollout_rate(task.mj_model, num_envs, substeps, steps)
    stepped = step_rate(task, steps)
    row = {"num_envs": num_envs, "physics": engine, "threads": getattr(task.sim, "threads", 1),
           "raw_env_steps_per_s": raw, "vectask_steps_per_s": stepped, "vectask_fraction_of_raw": stepped / raw,
           "gpu_bytes_per_world": used / num_envs, "substeps": substeps, "step_graph_mode": task.step_graph_mode}
    mj_model = task.mj_model
    task.close()
    if device.startswith("cuda"):  # the same step without the whole-step CUDA graph, for comparison
        eager = make_task(args["task"], num_envs, device, capture_step=False)
        row["vectask_no_step_graph_steps_per_s"] = step_rate(eager, steps)
        eager.close()
    if epochs > 0:
        row["train"] = training_rate(args["task"], num_envs, epochs, device, (f"physics={engine}",))
    return row, mj_model, first


def main(argv: list[str]) -> None:
    args = parse_args(argv, DEFAULTS)
    device = args["device"]
    engines = (args["physics"] or ("warp" if device.startswith("cuda") else "warp,mujoco")).split(",")
    check_choices("physics engine(s)", engines, ("warp", "mujoco"))
    sizes = [int(n) for n in args["num_envs"].split(",")]
    steps, epochs = int(args["steps"]), int(args["epochs"])
    rows = []
    first_step_s = None
    start_breakdown = {}
    mj_model = None
    for num_envs in sizes:
        for engine in engines:
            row, mj_model, first = engine_row(args, engine, num_envs, steps, epochs, first_step_s is None)
            if first:
                first_step_s, start_breakdown = first
            rows.append(row)
            print(json.dumps(row), flush=True)
    cpu_rate, threads = mujoco_c_rate(mj_model, rows[0]["substeps"], int(args["cpu_steps"]))
    result = {
        "task": args["task"], **stamp(device),
        "time_to_first_env_step_s": first_step_s,
        "start_breakdown_s": start_breakdown,
        "mujoco_c": {"threads": threads, "physics_steps_per_s": cpu_rate,
                     "env_steps_per_s": cpu_rate / rows[0]["substeps"]},
        "rows": rows,
    }
    print_table(result)
    write_result(result, args["out"])


def print_table(result: dict) -> None:
    print(f"\n{result['task']} on {result['card']} (commit {result['commit']}); env steps/s (raw engine: mjw.step "
          f"graph for warp, mujoco.rollout per control step for mujoco; VecTask: step graphs; no graph: physics graph "
          f"only)")
    print(f"{'num_envs':>9} {'physics':>8} {'raw engine':>12} {'VecTask':>12} {'% raw':>6} {'no graph':>12} "
          f"{'PPO total':>12} {'PPO step':>12} {'KiB/world':>10}")
    for row in result["rows"]:
        train = row.get("train", {})
        engine = row.get("physics", "warp")
        print(f"{row['num_envs']:>9} {engine:>8} {row['raw_env_steps_per_s']:>12,.0f} "
              f"{row['vectask_steps_per_s']:>12,.0f} "
              f"{100 * row['vectask_fraction_of_raw']:>5.0f}% "
              f"{row.get('vectask_no_step_graph_steps_per_s', float('nan')):>12,.0f} "
              f"{train.get('fps_total', float('nan')):>12,.0f} "
              f"{train.get('fps_step', float('nan')):>12,.0f} {row['gpu_bytes_per_world'] / 1024:>10.1f}")
    c = result["mujoco_c"]
    print(f"MuJoCo C rollout, {c['threads']} threads: {c['env_steps_per_s']:,.0f} env steps/s "
          f"({c['physics_steps_per_s']:,.0f} physics steps/s)")
    parts = ", ".join(f"{k.removesuffix('_s').replace('_', ' ')} {v:.1f} s"
                      for k, v in result.get("start_breakdown_s", {}).items())
    print(f"process start to first env step: {result['time_to_first_env_step_s']:.1f} s ({parts})")


if __name__ == "__main__":
    main()
