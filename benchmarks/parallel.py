"""Several training runs at once on one GPU, each stopped by SIGINT after a wall-time budget, each summarised.

    python -m benchmarks parallel OUT SECONDS "task=Humanoid a=1" "task=Humanoid a=2" ...
        [--thresholds "episode/length_mean>=900 tracking/vx_abs_error<0.25"] [--stagger-s 2]

One Humanoid run at 4096 envs leaves most of an H100 idle, so a small weight search finishes in the wall time of one
run. `train.py -m` runs jobs one after another; this is the same search side by side. Each job gets OUT/job<i>/
with overrides.txt, its run/ dir, train.log, rc and summary.json (`summarize` against the thresholds). A job stopped
at its budget reports rc=124 (it still saved its SIGINT checkpoint: train.py exits 0 after it).
"""

from __future__ import annotations

import argparse
import json
import shlex
import signal
import subprocess
import sys
import time
from pathlib import Path

from benchmarks.common import ROOT, stamp
from benchmarks.summarize import summarize

STOPPED_AT_BUDGET = 124  # as `timeout` reports it
GRACE_S = 300  # after the SIGINT: rl_games finishes its epoch and writes the checkpoint


def parse(argv: list[str]) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog="python -m benchmarks parallel", description=__doc__.split("\n")[0])
    parser.add_argument("out", type=Path)
    parser.add_argument("seconds", type=float)
    parser.add_argument("jobs", nargs="+", help="one quoted string of train.py overrides per job")
    parser.add_argument("--thresholds", default="", help="space-separated KEY>=VALUE / KEY<VALUE for summarize")
    parser.add_argument("--stagger-s", type=float, default=2.0, help="seconds between job starts")
    return parser.parse_args(argv)


def main(argv: list[str]) -> None:
    args = parse(argv)
    procs, deadlines = [], []
    for i, overrides in enumerate(args.jobs, 1):
        job = args.out / f"job{i}"
        job.mkdir(parents=True, exist_ok=True)
        (job / "overrides.txt").write_text(overrides + "\n")
        cmd = [sys.executable, str(ROOT / "train.py"), "headless=True", "verbose=True", "max_iterations=1000000",
               f"hydra.run.dir={job / 'run'}", *shlex.split(overrides)]
        with open(job / "train.log", "w") as log:
            procs.append(subprocess.Popen(cmd, cwd=ROOT, stdout=log, stderr=subprocess.STDOUT))
        deadlines.append(time.monotonic() + args.seconds)
        time.sleep(args.stagger_s)
    for i, (proc, deadline) in enumerate(zip(procs, deadlines), 1):
        try:
            rc = proc.wait(timeout=max(0.0, deadline - time.monotonic()))
        except subprocess.TimeoutExpired:
            proc.send_signal(signal.SIGINT)
            proc.wait(timeout=GRACE_S)
            rc = STOPPED_AT_BUDGET
        (args.out / f"job{i}" / "rc").write_text(f"job{i} rc={rc}\n")
    thresholds = shlex.split(args.thresholds)
    import torch

    meta = stamp("cuda:0" if torch.cuda.is_available() else "cpu")  # this machine ran the jobs just now
    for i, overrides in enumerate(args.jobs, 1):
        job = args.out / f"job{i}"
        print(f"== job{i}: {overrides} ({(job / 'rc').read_text().strip()})")
        metrics = sorted((job / "run").rglob("metrics.jsonl"))
        rows = [json.loads(line) for line in metrics[0].read_text().splitlines() if line.strip()] if metrics else []
        if not rows:
            print("\n".join((job / "train.log").read_text().splitlines()[-5:]))
            continue
        summary = {"overrides": overrides, **meta, **summarize(rows, thresholds, str(job / "train.log"))}
        text = json.dumps(summary, indent=2)
        (job / "summary.json").write_text(text + "\n")
        print(text)
