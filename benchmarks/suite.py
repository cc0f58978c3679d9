"""The GPU measurements in one go, those that decide defaults first: `python -m benchmarks run quick|full|<part> ...`.

    python -m benchmarks run [quick|full|ant|humanoid|shadowhand|cameras|libraries ...] [out=benchmarks/results]
        [timeout_s=300] [dry=0]

Each step is one `python -m benchmarks <command> ...` process, stopped (with its children) after `timeout_s` (or
the step's own longer limit), its output in <out>/logs/<nn>_<command>.log and a line per step in <out>/suite.log;
a failed or timed-out step is reported and the suite goes on. The JSON files land in `out`. `quick` is the
shortest useful run, for a short lease: the Ant PPO rate with and without the sync-free rollout, fused Adam and
mixed precision, the Ant step variants that could become defaults (checked against eager stepping), and Ant's
raw-vs-VecTask and start-up figures. `full` is every part but quick. dry=1 prints the commands only.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

from benchmarks.common import RESULTS, ROOT, parse_args


def step(command: str, *args: str, timeout_s: float | None = None) -> tuple[str, tuple[str, ...], float | None]:
    return command, args, timeout_s


PARTS = {
    "quick": [
        step("train", "task=Ant", "num_envs=4096", "epochs=5",
             "variants=default,rl_games_rollout,fused_adam,mixed_precision"),
        step("steps", "task=Ant", "num_envs=4096", "variants=default,whole,compile", "steps=200", "repeat_steps=10",
             "check_steps=30"),
        step("throughput", "task=Ant", "num_envs=4096", "epochs=0", "cpu_steps=20"),
    ],
    "ant": [
        step("steps", "task=Ant", "num_envs=4096", "variants=default,eager,whole,compile,compile_whole",
             "check_steps=30"),
        step("train", "task=Ant", "num_envs=4096", "epochs=6",
             "variants=default,rl_games_rollout,torch_compile,torch_compile_graphs,mixed_precision,compile_step,"
             "whole_step"),
        step("throughput", "task=Ant", "num_envs=4096,16384", "epochs=6"),
        step("profile", "task=Ant", "num_envs=4096"),
        step("profile", "task=Ant", "num_envs=4096", "overrides=train.params.config.sync_free_rollout=false",
             "out={out}/rl_games_rollout"),
    ],
    "humanoid": [
        step("steps", "task=Humanoid", "num_envs=4096", "variants=default,whole,compile"),
        step("train", "task=Humanoid", "num_envs=4096", "epochs=6", "variants=default,rl_games_rollout"),
        step("throughput", "task=Humanoid", "num_envs=4096", "epochs=6"),
    ],
    "shadowhand": [
        step("throughput", "task=ShadowHand", "num_envs=16384", "epochs=6"),
        step("steps", "task=ShadowHand", "num_envs=16384", "variants=default,compile"),
    ],
    "cameras": [
        step("cameras", "tasks=Cartpole,Ant", "num_envs=1024,4096"),
        step("cameras", "part=train", "num_envs=1024", "seconds=150", timeout_s=450),
    ],
    "libraries": [
        step("libraries", "task=Ant", "num_envs=4096", "budget_s=120", "libraries=rl_games_ppo,rl_games_sac,rsl_rl",
             timeout_s=1500),
    ],
}
NO_OUT = {"ops", "refresh"}  # commands that write no JSON
FULL = ["ant", "humanoid", "shadowhand", "cameras", "libraries"]
DEFAULTS = {"out": str(RESULTS), "timeout_s": "300", "dry": "0"}


def plan(parts: list[str], out: str) -> list[tuple[str, list[str], float | None]]:
    """The steps of `parts` (full expanded), with `out=` set: (command, arguments, own time limit or None)."""
    names = [name for part in parts for name in (FULL if part == "full" else [part])]
    unknown = [name for name in names if name not in PARTS]
    if unknown:
        sys.exit(f"error: unknown part(s) {unknown}; allowed: {', '.join(['full', *PARTS])}")
    steps = []
    for name in names:
        for command, args, limit in PARTS[name]:
            args = [a.replace("{out}", out) for a in args]
            if command not in NO_OUT and not any(a.startswith("out=") for a in args):
                args.append(f"out={out}")
            steps.append((command, args, limit))
    return steps


def run_step(cmd: list[str], log_path: Path, timeout_s: float) -> str:
    """Run `cmd` with its output in `log_path`; 'ok', 'failed (rc N)' or 'timed out after N s'."""
    with open(log_path, "w") as log:
        proc = subprocess.Popen(cmd, cwd=ROOT, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
        try:
            rc = proc.wait(timeout=timeout_s)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGTERM)  # its own process group: the training runs it started go too
            try:
                proc.wait(timeout=30)
            except subprocess.TimeoutExpired:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait()
            return f"timed out after {timeout_s:.0f} s"
    return "ok" if rc == 0 else f"failed (rc {rc})"


def table_of(log_path: Path, limit: int = 30) -> str:
    """The step's closing table: its output after the last blank line, at most `limit` lines."""
    lines = log_path.read_text(errors="replace").rstrip().splitlines()
    blank = max((i for i, line in enumerate(lines) if not line.strip()), default=-1)
    return "\n".join(lines[blank + 1:][-limit:])


def main(argv: list[str]) -> None:
    parts = [a for a in argv if "=" not in a] or ["quick"]
    args = parse_args([a for a in argv if "=" in a], DEFAULTS)
    out, timeout_s = Path(args["out"]), float(args["timeout_s"])
    steps = plan(parts, str(out))
    if args["dry"] == "1":
        for command, step_args, limit in steps:
            print(f"python -m benchmarks {command} {' '.join(step_args)}  # limit {limit or timeout_s:.0f} s")
        return
    (out / "logs").mkdir(parents=True, exist_ok=True)
    start = time.monotonic()
    failures = 0
    with open(out / "suite.log", "a") as suite_log:
        def say(line: str) -> None:
            print(line, flush=True)
            suite_log.write(line + "\n")
            suite_log.flush()

        say(f"== suite {' '.join(parts)}: {len(steps)} steps, out={out}")
        for n, (command, step_args, limit) in enumerate(steps, 1):
            cmd = [sys.executable, "-m", "benchmarks", command, *step_args]
            log_path = out / "logs" / f"{n:02d}_{command}.log"
            say(f"== {time.monotonic() - start:.0f} s: python {' '.join(cmd[1:])}")
            status = run_step(cmd, log_path, limit or timeout_s)
            failures += status != "ok"
            say(f"   {status} (log: {log_path})")
            print(table_of(log_path), flush=True)
        say(f"== {time.monotonic() - start:.0f} s: done, {failures} of {len(steps)} steps failed")
    if failures:
        sys.exit(1)
