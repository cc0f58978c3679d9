"""Where a PPO epoch's time goes, and where it waits for the GPU.

    python -m benchmarks profile task=Ant num_envs=4096 [warmup=3] [epochs=3] [device=auto]
        [overrides="train.params.config.sync_free_rollout=false ..."] [out=benchmarks/results]

Trains in this process through `isaacgym_envs.launch.run`: `warmup` epochs first, not profiled (they include graph
capture and compilation), then `epochs` epochs under torch.profiler. For each profiled epoch it prints the rollout
(`play_steps`) and update wall times, and on CUDA the host syncs torch made in each (counted with
`torch.cuda.set_sync_debug_mode`, with the source lines that made them). After that come the top ops by device and
host time. Writes <task>_<card>_profile.json and a Chrome trace (<task>_<card>_trace.json, for chrome://tracing or
Perfetto) to `out`.
"""

from __future__ import annotations

import collections
import json
import shlex
import sys
import tempfile
import time
import warnings
from pathlib import Path

import torch
from torch.profiler import ProfilerActivity, profile

from benchmarks.common import RESULTS, card_slug, parse_args, stamp
from isaacgym_envs import compose
from isaacgym_envs.launch import run
from isaacgym_envs.rl.rlgames import A2CAgent

DEFAULTS = {"task": "Ant", "num_envs": "4096", "warmup": "3", "epochs": "3", "device": "auto", "overrides": "",
            "out": str(RESULTS)}


class EpochProfiler:
    """Wraps A2CAgent.train_epoch and play_steps: wall times, host syncs per phase, and the profiler window."""

    def __init__(self, device: str, warmup: int, epochs: int) -> None:
        self.cuda = device.startswith("cuda")
        self.warmup, self.epochs = warmup, epochs
        activities = [ProfilerActivity.CPU] + ([ProfilerActivity.CUDA] if self.cuda else [])
        self.profiler = profile(activities=activities)
        self.rows: list[dict] = []
        self.sync_sites: collections.Counter[str] = collections.Counter()
        self._epoch = 0
        self._play = {}

    def _synchronize(self) -> None:
        if self.cuda:
            torch.cuda.synchronize()

    def _counting_syncs(self, fn, *args):
        """fn(*args) with torch's sync debug mode on: returns (result, sync source lines)."""
        if not self.cuda:
            return fn(*args), None
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            torch.cuda.set_sync_debug_mode("warn")
            try:
                result = fn(*args)
            finally:
                torch.cuda.set_sync_debug_mode("default")
        sites = [f"{Path(w.filename).name}:{w.lineno}" for w in caught if "synchroniz" in str(w.message)]
        return result, sites

    def install(self) -> None:
        """Replace A2CAgent's methods in this process (this script trains once, then exits)."""
        real_train_epoch, real_play_steps = A2CAgent.train_epoch, A2CAgent.play_steps
        me = self

        def play_steps(agent):
            start = time.perf_counter()
            batch, sites = me._counting_syncs(real_play_steps, agent)
            me._synchronize()
            me._play = {"play_s": time.perf_counter() - start, "play_syncs": sites}
            return batch

        def train_epoch(agent):
            profiled = me.warmup <= me._epoch < me.warmup + me.epochs
            me._synchronize()
            if profiled and me._epoch == me.warmup:
                me.profiler.start()
            start = time.perf_counter()
            result, update_sites = me._counting_syncs(real_train_epoch, agent)  # the rollout's syncs are not here
            me._synchronize()
            total = time.perf_counter() - start
            if profiled:
                play_sites = me._play["play_syncs"]
                row = {"epoch": me._epoch + 1, "epoch_s": total, "play_s": me._play["play_s"],
                       "update_s": total - me._play["play_s"],
                       "play_syncs": None if play_sites is None else len(play_sites),
                       "update_syncs": None if update_sites is None else len(update_sites)}
                me.rows.append(row)
                for site in (play_sites or []) + (update_sites or []):
                    me.sync_sites[site] += 1
                if me._epoch == me.warmup + me.epochs - 1:
                    me.profiler.stop()
            me._epoch += 1
            return result

        A2CAgent.train_epoch = train_epoch
        A2CAgent.play_steps = play_steps


def top_ops(prof, sort_by: str, limit: int = 15) -> list[dict]:
    rows = []
    for event in sorted(prof.key_averages(), key=lambda e: getattr(e, sort_by), reverse=True)[:limit]:
        rows.append({"op": event.key, "calls": event.count,
                     "self_cpu_ms": event.self_cpu_time_total / 1e3,
                     "self_device_ms": getattr(event, "self_device_time_total", 0.0) / 1e3})
    return rows


def main(argv: list[str]) -> None:
    args = parse_args(argv, DEFAULTS)
    device, warmup, epochs = args["device"], int(args["warmup"]), int(args["epochs"])
    if epochs < 1 or warmup < 0:
        sys.exit(f"error: epochs={epochs} must be >= 1 and warmup={warmup} >= 0")
    overrides = [f"task={args['task']}", f"num_envs={args['num_envs']}", f"max_iterations={warmup + epochs}",
                 f"sim_device={device}", f"rl_device={device}", "headless=True",
                 "train.params.config.save_best_after=100000", "train.params.config.save_frequency=0",
                 *shlex.split(args["overrides"])]
    config = compose(overrides)
    profiler = EpochProfiler(device, warmup, epochs)
    profiler.install()
    with tempfile.TemporaryDirectory() as run_dir:
        run(config, run_dir)
    prof = profiler.profiler
    device_key = "self_device_time_total" if profiler.cuda else "self_cpu_time_total"
    result = {"task": args["task"], "num_envs": int(args["num_envs"]), **stamp(device), "overrides": args["overrides"],
              "epochs": profiler.rows, "sync_sites": dict(profiler.sync_sites.most_common()),
              "top_device_ops": top_ops(prof, device_key), "top_host_ops": top_ops(prof, "self_cpu_time_total")}
    print(f"\n{args['task']} PPO at {args['num_envs']} envs on {result['card']} (commit {result['commit']})")
    print(f"{'epoch':>5} {'epoch ms':>9} {'rollout ms':>10} {'update ms':>9} {'rollout syncs':>13} "
          f"{'update syncs':>12}")
    for r in profiler.rows:
        print(f"{r['epoch']:>5} {r['epoch_s'] * 1e3:>9.1f} {r['play_s'] * 1e3:>10.1f} {r['update_s'] * 1e3:>9.1f} "
              f"{'n/a' if r['play_syncs'] is None else r['play_syncs']:>13} "
              f"{'n/a' if r['update_syncs'] is None else r['update_syncs']:>12}")
    if profiler.sync_sites:
        print("host syncs by source line: " + ", ".join(f"{k} x{v}" for k, v in profiler.sync_sites.most_common(8)))
    print(prof.key_averages().table(sort_by=device_key, row_limit=15))
    out = Path(args["out"])
    out.mkdir(parents=True, exist_ok=True)
    stem = f"{args['task']}_{card_slug(result['card'])}"
    prof.export_chrome_trace(str(out / f"{stem}_trace.json"))
    (out / f"{stem}_profile.json").write_text(json.dumps(result, indent=2) + "\n")
    print(f"wrote {out / (stem + '_profile.json')} and {out / (stem + '_trace.json')}")

