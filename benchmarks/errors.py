"""Time from process start to train.py's one-line error for the usual mistakes (issue: < 1.5 s on a 2-core CPU).

    python -m benchmarks errors [repeats=5] [out=DIR] [only=NAME,...]

Runs each command `repeats` times from a scratch working dir (so no run dir could land in the checkout; some mistakes
get the files they need there first), checks that it exits 2 with one line on stderr and left nothing behind, and
prints the median wall time (`only=`: the mistakes whose names contain one of these words). With `out=DIR` it writes
DIR/error_latency_<host>.json.
"""

from __future__ import annotations

import json
import os
import platform
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from benchmarks.common import ROOT, commit, parse_args, utc_date

DEFAULTS = {"repeats": "5", "out": "", "only": ""}
TARGET_S = 1.5
HUMANOID_POLICY = ROOT / "assets" / "policies" / "Humanoid.pth"
MISTAKES = {
    "unknown task": ["task=Antt"],
    "typo'd top-level key": ["max_iteration=2"],
    "typo'd top-level key with +": ["+max_iteration=2"],
    "typo'd task key": ["task.env.episodeLenght=100"],
    "bad value": ["num_envs=-5"],
    "typo'd train key with +": ["+train.params.config.learning_rat=1e-3"],
    # Checked against the task's schema, so the task module (torch, the simulator) is imported first: not a target.
    "typo'd task key with + (schema)": ["task=Ant", "+task.env.headingWieght=0.3"],
    # issue #29
    "bad train value": ["task=Ant", "train.params.config.learning_rate=fast"],
    "bad SAC value": ["train=CartpoleSAC", "train.params.config.batch_size=big"],
    "bad task value": ["task=Ant", "task.env.headingWeight=fast"],
    "task name in the wrong case": ["task=humanoid"],
    "train name in the wrong case": ["task=Ant", "train=antppo"],
    "missing checkpoint": ["checkpoint=nonexistent.pth", "test=True"],
    "checkpoint of another task": ["task=Ant", "test=True", f"checkpoint={HUMANOID_POLICY}"],
    "no best checkpoint yet": ["task=Cartpole", "test=True", "checkpoint=runs/Cartpole/nn/Cartpole.pth"],
    "more worlds than RAM holds": ["task=Ant", "num_envs=1000000000", "sim_device=cpu", "rl_device=cpu"],
    "more worlds than RAM holds, MuJoCo Warp": ["task=Cartpole", "num_envs=1000000000", "sim_device=cpu",
                                                 "rl_device=cpu", "physics=warp"],
    "more worlds than RAM holds, camera task": ["task=CartpoleCamera", "num_envs=4096", "sim_device=cpu",
                                                "rl_device=cpu", "task.env.cameras.0.width=128",
                                                "task.env.cameras.0.height=128"],
    # One's own task (examples/pendulum), no recorded size: the simulation layer's estimate from the model, once the
    # task module (torch) and the engine loaded and the model compiled, before the worlds are allocated: not a target.
    "more worlds than RAM holds, no recorded size (model)": ["-cd", str(ROOT / "examples" / "pendulum" / "cfg"),
                                                             "task=Pendulum", "num_envs=1000000000",
                                                             "sim_device=cpu", "rl_device=cpu", "physics=warp"],
    "checkpoint of another observation type": ["task=ShadowHand", "test=True", "checkpoint=openai.pth"],
    # The network is built from the weights' shapes only once the simulator is up: not a target.
    "checkpoint of another network (model)": ["task=Humanoid", "test=True", f"checkpoint={HUMANOID_POLICY}",
                                              "num_envs=2", "sim_device=cpu", "rl_device=cpu", "headless=True",
                                              "train.params.network.mlp.units=[64,32,16]"],
    # A checkpoint that records sizes but not the config behind them (made before checkpoints recorded it): the size
    # needs the task module (torch), before the simulator loads: not a target.
    "checkpoint of another observation size (schema)": ["task=ShadowHand", "test=True", "checkpoint=obs5.pth"],
    # issue #37
    "checkpoint of another library": ["task=Cartpole", "checkpoint=model_5.pt"],
    "-cd to a missing folder": ["-cd", "my_project/cfg", "task=MyTask"],
    "sweep: typo'd top-level key": ["-m", "task=Cartpole", "max_iteration=2"],
    "sweep: unknown task": ["-m", "task=Antt"],
    "sweep: bad value in its first job": ["-m", "task=Cartpole", "num_envs=0,16"],
    "sweep: Optuna's base overrides": ["-m", "hydra/sweeper=optuna_ppo", "task=Cartpole", "num_envs=0"],
    "sweep: typo'd Optuna setting": ["-m", "hydra/sweeper=optuna_ppo", "hydra.sweeper.n_trialz=2"],
    # The jobs before the bad one pass validation, which imports their task module (torch): not a target.
    "sweep: bad value in its second job (jobs)": ["-m", "task=Cartpole", "num_envs=16,0"],
    "sweep: bad value in the 7th of 12 jobs (jobs)": ["-m", "task=Cartpole", "num_envs=16,0", "seed=1,2,3",
                                                       "train.params.config.learning_rate=3e-4,1e-3"],
}
NOT_TARGETS = ("(schema)", "(model)", "(jobs)")  # names of mistakes that are timed but have no < TARGET_S target


def prepare(name: str, cwd: str) -> None:
    """Files some mistakes need in the scratch dir: a short run without a best checkpoint, checkpoints of
    another observation size or type."""
    if name == "no best checkpoint yet":
        run = Path(cwd) / "runs" / "Cartpole_2026-01-01_10-00-00"
        (run / "nn").mkdir(parents=True)
        (run / "nn" / "last_Cartpole_ep_5_rew_2.3.pth").write_bytes(b"")
        (run / "config.yaml").write_text("train:\n  params:\n    config:\n      save_best_after: 10\n")
        (Path(cwd) / "runs" / "Cartpole").symlink_to(run.name)
    elif name.startswith("checkpoint of another observation size"):
        import torch

        torch.save({"model": {}, "task_info": {"name": "ShadowHand", "num_obs": 5, "num_actions": 20}},
                   Path(cwd) / "obs5.pth")
    elif name == "checkpoint of another library":  # an rsl_rl checkpoint given to rl_games
        import torch

        torch.save({"actor_state_dict": {}, "infos": {"name": "Cartpole", "num_obs": 4, "num_actions": 1,
                                                      "library": "rsl_rl"}}, Path(cwd) / "model_5.pt")
    elif name == "checkpoint of another observation type":  # what a ShadowHand run on `openai` observations saves
        import torch

        config = {"observationType": "openai", "asymmetric_observations": False}
        torch.save({"model": {}, "task_info": {"name": "ShadowHand", "num_obs": 42, "num_actions": 20,
                                               "observation_config": config}}, Path(cwd) / "openai.pth")


def listing(cwd: str) -> list[str]:
    return sorted(str(p.relative_to(cwd)) for p in Path(cwd).rglob("*"))


def _children_cpu_s() -> float:
    """User + system CPU seconds of the finished child processes: on a shared machine the wall time also counts the
    time others' processes held the cores."""
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def time_mistake(name: str, args: list[str], repeats: int) -> dict:
    times, cpu, lines = [], [], []
    for _ in range(repeats):
        with tempfile.TemporaryDirectory() as cwd:
            prepare(name, cwd)
            before = listing(cwd)
            start, cpu_start = time.perf_counter(), _children_cpu_s()
            proc = subprocess.run([sys.executable, str(ROOT / "train.py"), *args], cwd=cwd, capture_output=True,
                                  text=True)
            times.append(time.perf_counter() - start)
            cpu.append(_children_cpu_s() - cpu_start)
            lines = proc.stderr.strip().splitlines()
            left = sorted(set(listing(cwd)) - set(before))
            if proc.returncode != 2 or len(lines) != 1 or left:
                sys.exit(f"error: {args}: rc {proc.returncode}, stderr {lines}, left {left}")
    return {"args": args, "median_s": statistics.median(times), "max_s": max(times),
            "median_cpu_s": statistics.median(cpu), "error": lines[0]}


def main(argv: list[str]) -> None:
    args = parse_args(argv, DEFAULTS)
    repeats, out = int(args["repeats"]), args["out"]
    only = [n for n in args["only"].split(",") if n]
    rows = {name: time_mistake(name, mistake, repeats) for name, mistake in MISTAKES.items()
            if not only or any(o in name for o in only)}
    host = f"{platform.node()} ({os.cpu_count()} CPUs)"
    print(f"train.py, process start to its one-line error, median of {repeats} ({host}); target < {TARGET_S} s")
    for name, row in rows.items():
        over = "" if row["median_s"] < TARGET_S or name.endswith(NOT_TARGETS) else "  OVER TARGET"
        print(f"  {row['median_s']:5.2f} s (max {row['max_s']:.2f}, CPU {row['median_cpu_s']:.2f})  {name}: "
              f"{' '.join(row['args'])}{over}")
    if out:
        path = Path(out) / f"error_latency_{platform.node()}.json"
        path.parent.mkdir(parents=True, exist_ok=True)
        result = {"host": host, "date": utc_date(), "commit": commit(), "repeats": repeats, "target_s": TARGET_S,
                  "rows": rows}
        path.write_text(json.dumps(result, indent=2))
        print(f"wrote {path}")

