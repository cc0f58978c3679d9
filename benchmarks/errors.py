"""Time from process start to train.py's one-line error for the usual mistakes (issue: < 1.5 s on a 2-core CPU).

    python -m benchmarks errors [repeats=5] [out=DIR]

Runs each command `repeats` times from a scratch working dir (so no run dir could land in the checkout), checks that it
exits 2 with one line on stderr and left nothing behind, and prints the median wall time. With `out=DIR` it writes
DIR/error_latency_<host>.json.
"""

from __future__ import annotations

import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from benchmarks.common import ROOT, commit, parse_args, utc_date

DEFAULTS = {"repeats": "5", "out": ""}
TARGET_S = 1.5
MISTAKES = {
    "unknown task": ["task=Antt"],
    "typo'd top-level key": ["max_iteration=2"],
    "typo'd top-level key with +": ["+max_iteration=2"],
    "typo'd task key": ["task.env.episodeLenght=100"],
    "bad value": ["num_envs=-5"],
    "typo'd train key with +": ["+train.params.config.learning_rat=1e-3"],
    # Checked against the task's schema, so the task module (torch, the simulator) is imported first: not a target.
    "typo'd task key with + (schema)": ["task=Ant", "+task.env.headingWieght=0.3"],
}


def time_mistake(args: list[str], repeats: int) -> dict:
    times, lines = [], []
    for _ in range(repeats):
        with tempfile.TemporaryDirectory() as cwd:
            start = time.perf_counter()
            proc = subprocess.run([sys.executable, str(ROOT / "train.py"), *args], cwd=cwd, capture_output=True,
                                  text=True)
            times.append(time.perf_counter() - start)
            lines = proc.stderr.strip().splitlines()
            if proc.returncode != 2 or len(lines) != 1 or os.listdir(cwd):
                sys.exit(f"error: {args}: rc {proc.returncode}, stderr {lines}, left {os.listdir(cwd)}")
    return {"args": args, "median_s": statistics.median(times), "max_s": max(times), "error": lines[0]}


def main(argv: list[str]) -> None:
    args = parse_args(argv, DEFAULTS)
    repeats, out = int(args["repeats"]), args["out"]
    rows = {name: time_mistake(mistake, repeats) for name, mistake in MISTAKES.items()}
    host = f"{platform.node()} ({os.cpu_count()} CPUs)"
    print(f"train.py, process start to its one-line error, median of {repeats} ({host}); target < {TARGET_S} s")
    for name, row in rows.items():
        print(f"  {row['median_s']:5.2f} s (max {row['max_s']:.2f})  {name}: {' '.join(row['args'])}")
    if out:
        path = Path(out) / f"error_latency_{platform.node()}.json"
        path.parent.mkdir(parents=True, exist_ok=True)
        result = {"host": host, "date": utc_date(), "commit": commit(), "repeats": repeats, "target_s": TARGET_S,
                  "rows": rows}
        path.write_text(json.dumps(result, indent=2))
        print(f"wrote {path}")

