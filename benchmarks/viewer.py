"""What `viewer=web` costs a training when the page is open in a browser on another machine (issue: < 5%).

    python -m benchmarks viewer [task=Ant] [num_envs=256] [max_iterations=15] [pairs=3] [out=DIR]

On one machine the browser would share the training's cores, and headless Chromium's software WebGL takes a core of
its own, so this splits the CPUs: the training (and the viewer's Studio server, its child) run on the first half
of the CPUs, Chromium on the other half, standing in for the remote machine an `ssh -L` tunnel reaches. Runs
alternate without the viewer (A) and with `viewer=web` and the page opened as soon as the start-up banner names the
port (B), `pairs` times; each run's training time is its metrics' last `time` (train.py's own clock). The report:
the median training time of each, the overhead of B over A, whether the page drew the model (its canvas in the
task's colours, checked on a screenshot) and the viewer's own closing line. `out=DIR` writes
DIR/viewer_overhead_<host>.json.
"""

from __future__ import annotations

import io
import json
import os
import platform
import socket
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

from benchmarks.common import ROOT, commit, parse_args, read_rows, utc_date, versions

DEFAULTS = {"task": "Ant", "num_envs": "256", "max_iterations": "15", "pairs": "3", "out": ""}
TARGET = 0.05


def free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def cpu_halves() -> tuple[list[int], list[int]]:
    """(the training's CPUs, the browser's): the available CPUs split in two."""
    cpus = sorted(os.sched_getaffinity(0))
    if len(cpus) < 2:
        sys.exit("error: the viewer benchmark needs 2 or more CPUs (one side for the training, one for the browser)")
    half = len(cpus) // 2
    return cpus[:half], cpus[half:]


def model_pixels(shot) -> int:
    """Pixels of the page's 3D view (between the side panels) in the Ant's body colour (orange, MJCF rgba .97 .38
    .06 lit), of an (H, W, 3) int16 screenshot: 0 on a blank or an error page. tests/test_web_viewer.py uses it too."""
    view = shot[60:600, 260:1010]
    r, g, b = view[..., 0], view[..., 1], view[..., 2]
    return int(((r > 150) & (r - b > 60) & (g > 90)).sum())


def page_drawn(png: bytes) -> int:
    """`model_pixels` of a PNG screenshot."""
    import numpy as np
    from PIL import Image

    return model_pixels(np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), dtype=np.int16))


def run_once(args: dict, viewer: bool, train_cpus: list[int], browser: str, scratch: Path) -> dict:
    """One train.py run on `train_cpus`; with `viewer`, the Chromium that the `browser` script starts opens its
    page."""
    run_dir = scratch / f"run_{time.monotonic_ns()}"
    port = free_port()
    cmd = ["taskset", "-c", ",".join(map(str, train_cpus)), sys.executable, "train.py", f"task={args['task']}",
           f"num_envs={args['num_envs']}", f"max_iterations={args['max_iterations']}", "sim_device=cpu",
           "rl_device=cpu", "headless=True", "seed=1", f"hydra.run.dir={run_dir}"]
    if viewer:
        cmd += ["viewer=web", f"viewer.port={port}"]
    lines: list[str] = []
    proc = subprocess.Popen(cmd, cwd=ROOT, env=dict(os.environ, PYTHONUNBUFFERED="1"), stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)
    reader = threading.Thread(target=lambda: lines.extend(proc.stdout), daemon=True)
    reader.start()
    drawn, drawn_after = 0, None
    if viewer:
        from chromium import Chromium  # the DevTools driver the browser test uses (tests/ is on sys.path: main)

        start = time.monotonic()
        while not any(line.startswith("viewer: MuJoCo Studio at") for line in lines) and proc.poll() is None:
            time.sleep(0.2)
        with Chromium(executable=browser) as page:
            page.open(f"http://localhost:{port}/")
            while proc.poll() is None:
                time.sleep(2.0)
                if drawn_after is None and proc.poll() is None:
                    try:
                        drawn = page_drawn(page.screenshot())
                    except Exception:  # the page may still be loading, or the run just ended
                        drawn = 0
                    if drawn > 2000:
                        drawn_after = time.monotonic() - start
    proc.wait()
    reader.join(timeout=10)
    rows = read_rows(run_dir / "metrics.jsonl")
    if proc.returncode != 0 or not rows:
        sys.exit(f"error: the run failed (rc {proc.returncode}):\n{''.join(lines[-20:])}")
    closing = next((line.strip() for line in lines if line.startswith("viewer: ") and "updates sent" in line), "")
    return {"viewer": viewer, "training_s": float(rows[-1]["time"]), "epochs": int(rows[-1]["epoch"]),
            "reward": rows[-1].get("episode/reward_mean"), "page_model_pixels": drawn,
            "page_drawn_after_s": drawn_after, "viewer_line": closing}


CPUSET = Path("/sys/fs/cgroup/cpuset")  # cgroup v1's cpuset hierarchy, where the machine has one


def browser_cpuset(cpus: list[int]) -> Path | None:
    """A cpuset cgroup holding `cpus` for the browser, or None where none can be made. taskset alone does not hold
    Chromium: its GPU process's SwiftShader threads set their own affinity (measured: 45% of the training's CPU)."""
    group = CPUSET / "bench_viewer_browser"
    try:
        group.mkdir(exist_ok=True)
        (group / "cpuset.cpus").write_text(",".join(map(str, cpus)))
        (group / "cpuset.mems").write_text((CPUSET / "cpuset.mems").read_text().strip() or "0")
    except OSError:
        return None
    return group


def pinned_chromium(cpus: list[int], group: Path | None, scratch: Path) -> str:
    """A wrapper script that starts Chromium on `cpus` only (tests/chromium.py takes an executable): inside the
    cpuset cgroup `group` where one could be made, else under taskset (which its threads may leave)."""
    from chromium import CHROMIUM

    enter = f"echo $$ > {group / 'tasks'}\n" if group else ""
    wrapper = scratch / "chromium_pinned.sh"
    wrapper.write_text(f"#!/bin/sh\n{enter}exec taskset -c {','.join(map(str, cpus))} {CHROMIUM} \"$@\"\n")
    wrapper.chmod(0o755)
    return str(wrapper)


def main(argv: list[str]) -> None:
    args = parse_args(argv, DEFAULTS)
    train_cpus, browser_cpus = cpu_halves()
    sys.path.insert(0, str(ROOT / "tests"))  # tests/chromium.py, the browser test's DevTools driver
    group = browser_cpuset(browser_cpus)
    held = "a cpuset cgroup" if group else "taskset only (its threads may leave them)"
    runs = []
    with tempfile.TemporaryDirectory(prefix="bench_viewer_") as scratch:
        browser = pinned_chromium(browser_cpus, group, Path(scratch))
        for pair in range(int(args["pairs"])):
            for viewer in (False, True):
                run = run_once(args, viewer, train_cpus, browser, Path(scratch))
                runs.append(run)
                print(f"pair {pair + 1} {'B (viewer=web, page open)' if viewer else 'A (no viewer)'}: "
                      f"{run['training_s']:.1f} s of training, {run['epochs']} epochs"
                      + (f", page drawn after {run['page_drawn_after_s']:.0f} s" if run["page_drawn_after_s"]
                         else ", page not drawn" if viewer else "")
                      + (f"; {run['viewer_line']}" if run["viewer_line"] else ""), flush=True)
    a = statistics.median(r["training_s"] for r in runs if not r["viewer"])
    b = statistics.median(r["training_s"] for r in runs if r["viewer"])
    overhead = b / a - 1.0
    drawn = sum(1 for r in runs if r["viewer"] and r["page_drawn_after_s"])
    print(f"viewer overhead: {100 * overhead:+.1f}% (median {b:.1f} s with the page open against {a:.1f} s; "
          f"training on CPUs {train_cpus}, the browser on {browser_cpus} by {held}; the page drew in {drawn} of "
          f"{int(args['pairs'])} runs; target < {100 * TARGET:.0f}%)")
    if args["out"]:
        out = Path(args["out"])
        out.mkdir(parents=True, exist_ok=True)
        path = out / f"viewer_overhead_{platform.node() or 'host'}.json"
        path.write_text(json.dumps({"benchmark": "viewer", "date": utc_date(), "commit": commit(),
                                    "versions": versions(), "args": args, "training_cpus": train_cpus,
                                    "browser_cpus": browser_cpus, "browser_held_by": held, "median_a_s": a,
                                    "median_b_s": b, "overhead": overhead, "pages_drawn": drawn, "runs": runs},
                                   indent=2))
        print(f"wrote {path}")
