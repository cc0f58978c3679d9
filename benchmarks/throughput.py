"""Side-by-side throughput: raw MuJoCo Warp, VecTask.step, rl_games PPO training and MuJoCo C, in one process.

    python benchmarks/throughput.py task=Ant num_envs=1024,4096,16384 [epochs=20] [device=cuda:0]

Prints one table and writes JSON (card, versions, commit) to benchmarks/results/<task>_<card>.json.
Rates are env (control) steps per second unless marked physics; the raw rate is physics steps / substeps.
"""

from __future__ import annotations

import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

T_PROCESS_START = time.perf_counter()

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import mujoco  # noqa: E402
import mujoco_warp as mjw  # noqa: E402
import numpy as np  # noqa: E402
import torch  # noqa: E402
import warp as wp  # noqa: E402

T_IMPORTED = time.perf_counter()


def parse_args(argv: list[str], defaults: dict[str, str] | None = None) -> dict:
    """key=value arguments over `defaults` (this script's when None); an unknown key exits with the allowed ones."""
    args = dict(defaults or {"task": "Ant", "num_envs": "4096", "epochs": "10", "device": "auto", "steps": "200",
                             "cpu_steps": "200", "out": str(ROOT / "benchmarks" / "results")})
    for item in argv:
        key, _, value = item.partition("=")
        if key not in args:
            sys.exit(f"error: unknown argument {key!r}; allowed: {', '.join(args)}")
        args[key] = value
    if args.get("device") == "auto":
        args["device"] = "cuda:0" if torch.cuda.is_available() else "cpu"
    return args


def timed(fn, repeats: int, device: str) -> float:
    """Seconds per call of fn over `repeats` calls, synchronised at both ends."""
    fn()
    if device.startswith("cuda"):
        torch.cuda.synchronize()
    start = time.perf_counter()
    for _ in range(repeats):
        fn()
    if device.startswith("cuda"):
        torch.cuda.synchronize()
    return (time.perf_counter() - start) / repeats


def make_task(name: str, num_envs: int, device: str, randomize: bool = False, **sim: bool):
    """The task as `cfg/task/<name>.yaml` configures it, with `num_envs` worlds and `task.sim` overrides `sim`."""
    import isaacgym_envs

    overrides = [f"randomize={randomize}", *(f"task.sim.{key}={value}" for key, value in sim.items())]
    return isaacgym_envs.make(task=name, num_envs=num_envs, sim_device=device, rl_device=device, seed=0,
                              overrides=overrides)


def raw_sim_rate(task, steps: int, device: str) -> float:
    """Physics steps/s of bare mjw.step on the task's own model, graph-captured, random controls."""
    from isaacgym_envs.simulation import Simulation

    sim = Simulation(task.mj_model, task.num_envs, device, substeps=task.sim.substeps,
                     buffer_sizes=task.sim.buffer_sizes, use_graph=True)
    sim.ctrl.uniform_(-1, 1)
    seconds = timed(sim.step, steps, device)
    sim.close()
    return task.num_envs * task.sim.substeps / seconds


def vec_task_rate(task, steps: int, device: str) -> float:
    task.reset()
    actions = torch.rand(task.num_envs, task.num_actions, device=device) * 2 - 1
    seconds = timed(lambda: task.step(actions), steps, device)
    return task.num_envs / seconds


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


def training_rate(task_name: str, num_envs: int, epochs: int, device: str, overrides: tuple[str, ...] = ()) -> dict:
    """Env steps/s of rl_games PPO training (rl_games' own 'fps total'), over `epochs` epochs after the first.
    The run dir is a temporary one (nothing is saved)."""
    with tempfile.TemporaryDirectory(prefix="bench_train_") as run_dir:
        cmd = [sys.executable, str(ROOT / "train.py"), f"task={task_name}", f"num_envs={num_envs}",
               f"max_iterations={epochs}", "headless=True", f"sim_device={device}", f"rl_device={device}",
               f"hydra.run.dir={run_dir}", "verbose=True", "train.params.config.save_best_after=100000",
               "train.params.config.save_frequency=0", *overrides]
        proc = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
    if proc.returncode != 0:
        return {"error": proc.stderr[-2000:]}
    lines = [line for line in proc.stdout.splitlines() if line.startswith("fps step:")]
    totals = [float(line.split("fps total:")[1].split()[0]) for line in lines[1:]]  # epoch 1 includes capture
    steps = [float(line.split("fps step:")[1].split()[0]) for line in lines[1:]]
    # Rollout share: env steps / wall time of play_steps (env + policy; rl_games syncs every step there).
    play = [float(line.split("fps step and policy inference:")[1].split()[0]) for line in lines[1:]]
    return {"fps_total": float(np.median(totals)), "fps_step": float(np.median(steps)),
            "fps_step_and_inference": float(np.median(play)), "epochs": epochs}


def card_slug(card: str) -> str:
    """A card name as a file-name part: "NVIDIA H100 80GB HBM3" -> "NVIDIA_H100_80GB_HBM3"."""
    return card.replace(" ", "_").replace("/", "_").replace("(", "").replace(")", "").replace(",", "")


def write_result(result: dict, out_dir: str, suffix: str = "") -> Path:
    """Write `result` (with "task" and "card") as <out_dir>/<task>_<card><suffix>.json and say where."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    path = out / f"{result['task']}_{card_slug(result['card'])}{suffix}.json"
    path.write_text(json.dumps(result, indent=2))
    print(f"wrote {path}")
    return path


def card_name(device: str) -> str:
    if device.startswith("cuda"):
        return torch.cuda.get_device_name(torch.device(device))
    return f"CPU ({platform.processor() or platform.machine()}, {os.cpu_count()} threads)"


def commit() -> str:
    if os.environ.get("BENCH_COMMIT"):  # set where the tree has no .git (e.g. a copied checkout)
        return os.environ["BENCH_COMMIT"]
    try:
        return subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True,
                              text=True).stdout.strip()
    except OSError:
        return "unknown"


def main() -> None:
    args = parse_args(sys.argv[1:])
    device = args["device"]
    sizes = [int(n) for n in args["num_envs"].split(",")]
    steps, epochs = int(args["steps"]), int(args["epochs"])
    rows = []
    first_step_s = None
    start_breakdown = {}
    for num_envs in sizes:
        if device.startswith("cuda"):
            torch.cuda.reset_peak_memory_stats()
        mem_before = torch.cuda.memory_allocated() if device.startswith("cuda") else 0
        free_before = torch.cuda.mem_get_info()[0] if device.startswith("cuda") else 0
        t_build = time.perf_counter()
        task = make_task(args["task"], num_envs, device)
        if first_step_s is None:
            t_built = time.perf_counter()
            task.reset()
            task.step(torch.zeros(task.num_envs, task.num_actions, device=device))
            if device.startswith("cuda"):
                torch.cuda.synchronize()
            t_stepped = time.perf_counter()
            first_step_s = t_stepped - T_PROCESS_START
            # Where the start goes: module imports, building the task (model upload, Warp module loads), first step
            # (graph capture and the kernels' first launches).
            start_breakdown = {"imports_s": T_IMPORTED - T_PROCESS_START, "build_task_s": t_built - t_build,
                               "first_step_s": t_stepped - t_built}
        used = (free_before - torch.cuda.mem_get_info()[0]) if device.startswith("cuda") else 0
        raw = raw_sim_rate(task, steps, device) / task.sim.substeps
        stepped = vec_task_rate(task, steps, device)
        graph_mode = task.step_graph_mode
        row = {"num_envs": num_envs, "raw_env_steps_per_s": raw, "vectask_steps_per_s": stepped,
               "vectask_fraction_of_raw": stepped / raw, "gpu_bytes_per_world": used / num_envs,
               "substeps": task.sim.substeps, "step_graph_mode": graph_mode}
        mj_model = task.mj_model
        task.close()
        if device.startswith("cuda"):  # the same step without the whole-step CUDA graph, for comparison
            eager = make_task(args["task"], num_envs, device, capture_step=False)
            row["vectask_no_step_graph_steps_per_s"] = vec_task_rate(eager, steps, device)
            eager.close()
        del task, mem_before
        if epochs > 0:
            train = training_rate(args["task"], num_envs, epochs, device)
            row["train"] = train
        rows.append(row)
        print(json.dumps(row), flush=True)
    cpu_rate, threads = mujoco_c_rate(mj_model, rows[0]["substeps"], int(args["cpu_steps"]))
    result = {
        "task": args["task"], "device": device, "card": card_name(device), "commit": commit(),
        "versions": {"mujoco": mujoco.__version__, "mujoco_warp": mjw.__version__, "warp": wp.__version__,
                     "torch": torch.__version__, "python": platform.python_version()},
        "time_to_first_env_step_s": first_step_s,
        "start_breakdown_s": start_breakdown,
        "mujoco_c": {"threads": threads, "physics_steps_per_s": cpu_rate,
                     "env_steps_per_s": cpu_rate / rows[0]["substeps"]},
        "rows": rows,
    }
    print_table(result)
    write_result(result, args["out"])


def print_table(result: dict) -> None:
    print(f"\n{result['task']} on {result['card']} (commit {result['commit']}); env steps/s "
          f"(VecTask: step graphs; no graph: physics graph only)")
    print(f"{'num_envs':>9} {'raw mjw':>12} {'VecTask':>12} {'% raw':>6} {'no graph':>12} {'PPO total':>12} "
          f"{'PPO step':>12} {'KiB/world':>10}")
    for row in result["rows"]:
        train = row.get("train", {})
        print(f"{row['num_envs']:>9} {row['raw_env_steps_per_s']:>12,.0f} {row['vectask_steps_per_s']:>12,.0f} "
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
