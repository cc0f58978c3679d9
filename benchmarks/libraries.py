"""RL libraries side by side on one task: mean episode reward after a fixed training wall time, and env steps/s.

    python -m benchmarks libraries task=Ant num_envs=4096 budget_s=120 [libraries=rl_games_ppo,rl_games_sac,rsl_rl]
        [sac_num_envs=...] [device=auto] [runs_dir=runs] [out=benchmarks/results]

Each library is one `train.py` run (a fresh process) with `train=<Task><suffix>` (LIBRARIES). The run's
metrics.jsonl (one row per epoch / iteration, appended as it trains, with the training time since the first step)
is read as it grows, and the process is stopped once a row passes `budget_s`. Reported per library: the mean episode
reward of the first row at or past the budget, frames / time of that row (env steps/s, learning included), the
start-up time (process start to first row: imports, model build, kernel compilation) and the whole curve. Writes
<out>/<task>_<card>_rl_libraries.json. The runs and their logs go to `runs_dir` (bench_libraries_<task>_<library>).
A library that is not installed stops the benchmark before any run, with train.py's one line; a run that ends
without a metrics row is reported with the last line of its log, and the benchmark exits 1.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

from benchmarks.common import RESULTS, ROOT, check_choices, parse_args, read_rows, stamp, write_result

LIBRARIES = {  # name -> train config suffix (cfg/train/<Task><suffix>.yaml)
    "rl_games_ppo": "PPO",
    "rl_games_sac": "SAC",
    "rsl_rl": "RslRl",
    "skrl": "Skrl",
}


def run_library(library: str, task: str, num_envs: int, budget_s: float, device: str, run_dir: Path,
                startup_limit_s: float) -> dict:
    """Train until the run's own clock passes `budget_s` (or it ends), then stop it; summarize its curve."""
    if run_dir.exists():
        for name in ("metrics.jsonl",):
            (run_dir / name).unlink(missing_ok=True)
    command = [sys.executable, "train.py", f"task={task}", f"train={task}{LIBRARIES[library]}", f"num_envs={num_envs}",
               "max_iterations=1000000", f"sim_device={device}", f"rl_device={device}", "headless=True",
               f"hydra.run.dir={run_dir}"]
    log = open(run_dir.with_suffix(".log"), "w")
    start = time.perf_counter()
    proc = subprocess.Popen(command, cwd=ROOT, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
    metrics = run_dir / "metrics.jsonl"
    first_row_s = None
    try:
        while proc.poll() is None:
            time.sleep(1.0)
            rows = read_rows(metrics)
            if rows and first_row_s is None:
                first_row_s = time.perf_counter() - start
            if rows and rows[-1]["time"] >= budget_s:
                break
            if first_row_s is None and time.perf_counter() - start > startup_limit_s:
                break
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGTERM)
            try:
                proc.wait(timeout=30)
            except subprocess.TimeoutExpired:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait()
        log.close()
    rows = read_rows(metrics)
    result = {"library": library, "train": f"{task}{LIBRARIES[library]}", "num_envs": num_envs,
              "command": " ".join(command[1:]), "log": str(run_dir.with_suffix(".log"))}
    if not rows:
        lines = run_dir.with_suffix(".log").read_text(errors="replace").strip().splitlines()
        why = f": {lines[-1]}" if lines else ""
        return {**result, "error": f"no metrics row (exit code {proc.returncode}){why}"}
    at_budget = next((row for row in rows if row["time"] >= budget_s), rows[-1])
    return {
        **result,
        "budget_s": budget_s,
        "reward_at_budget": at_budget.get("episode/reward_mean"),
        "episode_length_at_budget": at_budget.get("episode/length_mean"),
        "train_time_s": at_budget["time"],
        "frames": at_budget["frame"],
        "env_steps_per_s": at_budget["frame"] / at_budget["time"] if at_budget["time"] > 0 else None,
        "epochs": at_budget["epoch"],
        "startup_s": first_row_s,
        "reached_budget": at_budget["time"] >= budget_s,
        "curve": [{"time": r["time"], "frame": r["frame"], "reward": r.get("episode/reward_mean")} for r in rows],
    }


DEFAULTS = {"task": "Ant", "num_envs": "4096", "sac_num_envs": "", "budget_s": "120",
            "libraries": "rl_games_ppo,rl_games_sac,rsl_rl", "device": "auto", "startup_limit_s": "600",
            "runs_dir": str(ROOT / "runs"), "out": str(RESULTS)}
NEEDS = {"rsl_rl": "rsl_rl", "skrl": "skrl"}  # benchmark name -> train.library that must be installed


def require_libraries(libraries: list[str]) -> None:
    """Stop with train.py's own one line (naming the pip command) if a library to run is not installed."""
    from isaacgym_envs.rl.libraries import require
    from isaacgym_envs.utils.errors import ConfigError

    for library in libraries:
        if library in NEEDS:
            try:
                require(NEEDS[library])
            except ConfigError as error:
                sys.exit(f"error: {error}")


def main(argv: list[str]) -> None:
    args = parse_args(argv, DEFAULTS)
    libraries = args["libraries"].split(",")
    check_choices("libraries", libraries, LIBRARIES)
    require_libraries(libraries)
    task, device, budget_s = args["task"], args["device"], float(args["budget_s"])
    rows = []
    for library in libraries:
        num_envs = int(args["sac_num_envs"] or args["num_envs"]) if library == "rl_games_sac" else int(args["num_envs"])
        run_dir = Path(args["runs_dir"]).resolve() / f"bench_libraries_{task}_{library}"
        run_dir.parent.mkdir(parents=True, exist_ok=True)
        row = run_library(library, task, num_envs, budget_s, device, run_dir, float(args["startup_limit_s"]))
        rows.append(row)
        print(json.dumps({k: v for k, v in row.items() if k != "curve"}), flush=True)
    meta = stamp(device)
    print(f"\n{task} on {meta['card']} (commit {meta['commit']}): mean episode reward after {budget_s:.0f} s "
          "of training")
    print(f"{'library':<14} {'envs':>6} {'reward':>9} {'env steps/s':>12} {'epochs':>7} {'start-up s':>10}")
    for r in rows:
        if "error" in r:
            print(f"{r['library']:<14} {r['num_envs']:>6} error: {r['error']}")
            continue
        reward = "n/a" if r["reward_at_budget"] is None else f"{r['reward_at_budget']:.1f}"
        print(f"{r['library']:<14} {r['num_envs']:>6} {reward:>9} {r['env_steps_per_s']:>12.0f} {r['epochs']:>7} "
              f"{r['startup_s'] or float('nan'):>10.1f}")
    write_result({"task": task, **meta, "budget_s": budget_s, "rows": rows}, args["out"], "_rl_libraries")
    if any("error" in r for r in rows):
        sys.exit(1)

