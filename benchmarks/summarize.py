"""Summarise a training run's metrics.jsonl: when it first met thresholds, health totals, GPU memory drift.

    python -m benchmarks summarize runs/<name>/metrics.jsonl [episode/length_mean>=900]
        [tracking/vx_abs_error<0.25] [--log runs/<name>/train.log] [--out summary.json]

Each threshold is KEY>=VALUE or KEY<VALUE (ditto <=, >); the summary gives the first epoch and training time (s)
at which all of them held together and each one alone. With --log, rl_games' console log adds the median
`fps total` (env steps/s, epochs after the first).
"""

from __future__ import annotations

import json
import operator
import re
import statistics
import sys

OPS = {">=": operator.ge, "<=": operator.le, ">": operator.gt, "<": operator.lt}


def parse_threshold(text: str) -> tuple[str, str, float]:
    match = re.fullmatch(r"([\w/]+)(>=|<=|>|<)([-+0-9.eE]+)", text)
    if not match:
        sys.exit(f"error: threshold {text!r} must look like KEY>=VALUE, KEY<VALUE, KEY<=VALUE or KEY>VALUE")
    return match[1], match[2], float(match[3])


def first_epoch(rows: list[dict], tests: list[tuple[str, str, float]]) -> dict | None:
    for row in rows:
        if all(key in row and row[key] is not None and OPS[op](row[key], value) for key, op, value in tests):
            return {"epoch": row["epoch"], "time_s": row["time"], "frame": row["frame"]}
    return None


def summarize(rows: list[dict], thresholds: list[str], log: str | None = None) -> dict:
    tests = [parse_threshold(t) for t in thresholds]
    last = rows[-1]
    summary = {
        "epochs": last["epoch"], "training_time_s": last["time"], "env_steps": last["frame"],
        "last": {k: v for k, v in last.items()
                 if k.startswith(("episode/", "tracking/", "successes/", "drawer/", "terrain/"))},
        "health_totals": {k: sum(r.get(k, 0) for r in rows) for k in ("health/nonfinite_worlds",
                                                                      "health/overflow_worlds")},
    }
    if thresholds:
        summary["first_all"] = first_epoch(rows, tests)
        summary["first_each"] = {t: first_epoch(rows, [test]) for t, test in zip(thresholds, tests)}
    for key in ("gpu/device_used_mib", "gpu/torch_reserved_mib"):
        values = [r[key] for r in rows if key in r]
        if values:
            summary[key] = {"first_epoch": values[0], "last": values[-1],
                            "min": min(values), "max": max(values)}
    if log:
        with open(log) as f:
            fps = [float(m) for m in re.findall(r"fps total: ([0-9.]+)", f.read())][1:]
        if fps:
            summary["fps_total_median"] = statistics.median(fps)
    return summary


def main(argv: list[str]) -> None:
    args = list(argv)
    if not args or args[0].startswith("-"):
        sys.exit(f"error: give a metrics.jsonl first; usage:\n{__doc__}")
    options = {}
    for flag in ("--log", "--out"):
        if flag in args:
            i = args.index(flag)
            options[flag] = args[i + 1]
            del args[i:i + 2]
    with open(args[0]) as f:
        rows = [json.loads(line) for line in f if line.strip()]
    summary = summarize(rows, args[1:], options.get("--log"))
    text = json.dumps(summary, indent=2)
    print(text)
    if "--out" in options:
        with open(options["--out"], "w") as f:
            f.write(text + "\n")

