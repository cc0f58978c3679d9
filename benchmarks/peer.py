"""Side by side with a peer library on the same machine: `python -m benchmarks peer mjlab [key=value ...]`.

    python -m benchmarks peer mjlab [num_envs=1024] [steps=200] [warmup=20] [step_limit_s=120] [train_s=300]
        [sides=mjlab,ours] [venv=~/.cache/isaacgym_envs/peer/mjlab-1.6.0] [runs_dir=runs] [out=benchmarks/results]

mjlab 1.6.0 (the Isaac Lab API on MuJoCo Warp) goes into its own virtual environment, `venv`, made once with
`python3 -m venv` and `pip install mjlab==1.6.0` and reused after (mjlab pins MuJoCo 3.x, its Warp and rsl_rl; the
project never imports it). Its Go1 flat velocity task (`Mjlab-Velocity-Flat-Unitree-Go1`) runs there through
benchmarks/peer_mjlab.py, ours (`task=Go1`, rl_games PPO, cfg/train/Go1PPO.yaml) through train.py, at the same world
count on the same device: on a CPU mjlab on Warp's CPU device, ours on MuJoCo C on every core (`physics` auto). For
each side, one after the other, never together:
- bare step: env steps/s of the vec env's step with fixed random actions in [-1, 1], after `warmup` steps (resets
  included; ours: `steps.step_rate` on `VecTask.step`, mjlab: `RslRlVecEnvWrapper.step`, stopped early past
  `step_limit_s` seconds, the steps run recorded);
- training: PPO env steps/s (env steps / training time, the first iteration left out: it holds compilation), and the
  learning curve for a `train_s` training-time budget: mean |v_xy - command_xy| (m/s) and |yaw rate - command|
  (rad/s) over each iteration's world-steps, against env steps and training time. Ours logs them as
  `tracking/lin_vel_error` and `tracking/yaw_rate_error`; for mjlab the driver computes the same from its robot's
  base-frame velocities and its `twist` command, and keeps mjlab's own `Metrics/twist/error_vel_xy` beside them.
Each phase records the 1-minute load average before it and after. Writes <out>/Go1_<card>_peer_mjlab.json; `python
-m benchmarks table` renders it in benchmarks/RESULTS.md. A side that fails (install, start, no iteration) is a
row with its error line, and the command exits 1.
"""

from __future__ import annotations

import json
import os
import shlex
import subprocess
import sys
import time
from pathlib import Path

from benchmarks.common import RESULTS, ROOT, check_choices, parse_args, read_rows

PEERS = {  # peer -> what it runs and where it comes from
    "mjlab": {"version": "1.6.0", "pip": ["mjlab==1.6.0"], "task": "Mjlab-Velocity-Flat-Unitree-Go1",
              "ours": "Go1", "driver": "benchmarks/peer_mjlab.py",
              "engine": "MuJoCo Warp on Warp's {device} device, rsl_rl PPO"},
}
SIDES = ("mjlab", "ours")
DEFAULTS = {"num_envs": "1024", "steps": "200", "warmup": "20", "step_limit_s": "120", "train_s": "300",
            "sides": "mjlab,ours",
            "venv": "", "runs_dir": str(ROOT / "runs"), "startup_limit_s": "900", "out": str(RESULTS)}


def load_1min() -> float:
    return os.getloadavg()[0]


def last_line(text: str) -> str:
    lines = [line for line in text.strip().splitlines() if line.strip()]
    return lines[-1].strip() if lines else "(no output)"


def venv_python(venv: Path) -> Path:
    return venv / "bin" / "python"


def ensure_venv(venv: Path, peer: str) -> str | None:
    """mjlab's own environment: made and filled once, reused while it imports the pinned version; an error line or
    None."""
    spec = PEERS[peer]
    python = venv_python(venv)
    probe = [str(python), "-c", f"from importlib.metadata import version; print(version({peer!r}))"]
    if python.exists():
        found = subprocess.run(probe, capture_output=True, text=True)
        if found.returncode == 0 and found.stdout.strip() == spec["version"]:
            return None
    venv.parent.mkdir(parents=True, exist_ok=True)
    base = Path(sys.base_prefix) / "bin" / "python3"  # the interpreter under the project's venv, not the venv
    for command in ([str(base), "-m", "venv", str(venv)], [str(python), "-m", "pip", "install", *spec["pip"]]):
        print("+ " + shlex.join(command), flush=True)
        proc = subprocess.run(command, capture_output=True, text=True)
        if proc.returncode != 0:
            why = last_line(proc.stderr or proc.stdout)
            return f"`{shlex.join(command[-2:])}` failed (exit {proc.returncode}): {why}"
    found = subprocess.run(probe, capture_output=True, text=True)
    if found.returncode != 0 or found.stdout.strip() != spec["version"]:
        return f"{peer} {spec['version']} does not import in {venv}: {last_line(found.stderr or found.stdout)}"
    return None


def training_summary(curve: list[dict]) -> dict:
    """What a curve of {frame, time, lin_vel_error, yaw_rate_error} rows (one per iteration) says: the PPO rate over
    the iterations after the first (which holds compilation and capture) and the errors at the last row."""
    if not curve:
        return {"error": "no training iteration"}
    first, last = curve[0], curve[-1]
    rate = ((last["frame"] - first["frame"]) / (last["time"] - first["time"])
            if len(curve) > 1 and last["time"] > first["time"] else None)
    return {"env_steps_per_s": rate, "iterations": len(curve), "frames": last["frame"], "train_time_s": last["time"],
            "lin_vel_error": last["lin_vel_error"], "yaw_rate_error": last["yaw_rate_error"]}


def mjlab_side(rows: list[dict], returncode: int | None, log_tail: str) -> dict:
    """The mjlab side from the driver's JSON lines (benchmarks/peer_mjlab.py): versions, bare step, curve."""
    by_phase = {row["phase"]: row for row in rows if row["phase"] != "train"}
    curve = [{k: row[k] for k in ("iteration", "frame", "time", "lin_vel_error", "yaw_rate_error",
                                  "Metrics/twist/error_vel_xy", "Metrics/twist/error_vel_yaw") if k in row}
             for row in rows if row["phase"] == "train"]
    side = {"side": "mjlab", "task": by_phase.get("start", {}).get("task"),
            "versions": by_phase.get("start", {}).get("versions", {})}
    if "step" in by_phase:
        side["step"] = {k: by_phase["step"][k] for k in ("env_steps_per_s", "steps", "warmup", "warmup_s")}
    if "train_start" in by_phase:
        side["num_steps_per_env"] = by_phase["train_start"]["num_steps_per_env"]
        if curve:  # process start to the first iteration's end, the bare-step phase left out (as ours runs none)
            step = by_phase.get("step")
            step_s = step["warmup_s"] + step["steps"] * rows[0]["num_envs"] / step["env_steps_per_s"] if step else 0.0
            side["startup_s"] = by_phase["train_start"]["startup_s"] - step_s + curve[0]["time"]
    if "built" in by_phase:
        side["build_s"] = by_phase["built"]["build_s"]
    if curve:
        side["train"] = {**training_summary(curve), "curve": curve}
    if "built" not in by_phase or (returncode not in (0, None) and "done" not in by_phase):
        side["error"] = f"exit {returncode}: {log_tail}"
    return side


def ours_curve(metrics_rows: list[dict]) -> list[dict]:
    """train.py's metrics.jsonl rows as curve rows. Its `frame` is rl_games' count before the epoch, so the env
    steps at the row's end (its `time`: training time since the first step) add one epoch's worth, the step between
    rows (a lone row has none and is left out)."""
    rows = [r for r in metrics_rows if "tracking/lin_vel_error" in r]
    if len(rows) < 2:
        return []
    per_epoch = rows[1]["frame"] - rows[0]["frame"]
    return [{"iteration": r["epoch"], "frame": r["frame"] + per_epoch, "time": r["time"],
             "lin_vel_error": r["tracking/lin_vel_error"], "yaw_rate_error": r["tracking/yaw_rate_error"]}
            for r in rows]


def run_mjlab(args: dict, venv: Path, run_dir: Path) -> dict:
    spec = PEERS["mjlab"]
    error = ensure_venv(venv, "mjlab")
    if error:
        return {"side": "mjlab", "error": error}
    out = run_dir / "mjlab.jsonl"
    out.unlink(missing_ok=True)
    command = [str(venv_python(venv)), spec["driver"], f"out={out}", f"task={spec['task']}",
               f"num_envs={args['num_envs']}", "device=cpu", f"warmup={args['warmup']}", f"steps={args['steps']}",
               f"step_limit_s={args['step_limit_s']}",
               f"train_s={args['train_s']}", f"log_dir={run_dir / 'mjlab_tb'}"]
    print("+ " + shlex.join(command), flush=True)
    log_path = run_dir / "mjlab.log"
    load_before = load_1min()
    with open(log_path, "w") as log:
        try:
            proc = subprocess.run(command, cwd=ROOT, stdout=log, stderr=subprocess.STDOUT, env={
                **os.environ, "CUDA_VISIBLE_DEVICES": ""},
                timeout=float(args["startup_limit_s"]) + float(args["train_s"]) + 600)
            returncode = proc.returncode
        except subprocess.TimeoutExpired:
            returncode = None
    side = mjlab_side(read_rows(out), returncode, last_line(log_path.read_text(errors="replace")))
    return {**side, "engine": spec["engine"].format(device="CPU"), "command": shlex.join(command[1:]),
            "log": str(log_path), "load_1min": {"before": load_before, "after": load_1min()}}


def run_ours(args: dict, run_dir: Path, parts: list[str]) -> dict:
    from benchmarks.common import make_task
    from benchmarks.libraries import run_library
    from benchmarks.steps import step_rate

    task_name, num_envs = PEERS["mjlab"]["ours"], int(args["num_envs"])
    side = {"side": "ours", "task": task_name, "engine": "MuJoCo C (mujoco.batch) on every core, rl_games PPO"}
    loads = {"before": load_1min()}
    if "step" in parts:
        task = make_task(task_name, num_envs, "cpu", physics="mujoco")
        start = time.perf_counter()
        rate = step_rate(task, int(args["steps"]), int(args["warmup"]))
        side["step"] = {"env_steps_per_s": rate, "steps": int(args["steps"]), "warmup": int(args["warmup"]),
                        "seconds": time.perf_counter() - start}
        task.close()
    if "train" in parts:
        train_dir = run_dir / "ours"
        result = run_library("rl_games_ppo", task_name, num_envs, float(args["train_s"]), "cpu", train_dir,
                             float(args["startup_limit_s"]))
        side.update(command=result["command"], log=result["log"],
                    startup_s=result.get("startup_s"))
        curve = ours_curve(read_rows(train_dir / "metrics.jsonl"))
        if curve:
            side["train"] = {**training_summary(curve), "curve": curve}
        if "error" in result:
            side["error"] = result["error"]
    side["load_1min"] = {**loads, "after": load_1min()}
    return side


def main(argv: list[str]) -> None:
    if not argv or "=" in argv[0]:
        sys.exit(f"error: name the peer first: python -m benchmarks peer PEER [key=value ...]; allowed: "
                 f"{', '.join(PEERS)}")
    peer, argv = argv[0], argv[1:]
    check_choices("peer", [peer], PEERS)
    args = parse_args(argv, DEFAULTS)
    sides = args["sides"].split(",")
    check_choices("side(s)", sides, SIDES)
    parts = ["step"] * (int(args["steps"]) > 0) + ["train"] * (float(args["train_s"]) > 0)
    venv = Path(args["venv"] or Path.home() / ".cache" / "isaacgym_envs" / "peer" / f"{peer}-{PEERS[peer]['version']}")
    run_dir = Path(args["runs_dir"]).resolve() / f"bench_peer_{peer}"
    run_dir.mkdir(parents=True, exist_ok=True)

    from benchmarks.common import stamp, write_result

    rows = []
    for side in sides:
        row = run_mjlab(args, venv.expanduser(), run_dir) if side == "mjlab" else run_ours(args, run_dir, parts)
        rows.append(row)
        print(json.dumps({k: v for k, v in row.items() if k != "train"}), flush=True)
    meta = stamp("cpu")
    command = "python -m benchmarks peer " + shlex.join([peer, *argv])
    result = {"benchmark": "peer", "peer": peer, "peer_version": PEERS[peer]["version"],
              "task": PEERS[peer]["ours"], "peer_task": PEERS[peer]["task"], **meta, "num_envs": int(args["num_envs"]),
              "train_s": float(args["train_s"]), "command": command, "cpu_count": os.cpu_count(), "sides": rows}
    print()
    print("\n".join(summary_lines(result)))
    write_result(result, args["out"], f"_peer_{peer}")
    if any("error" in r for r in rows):
        sys.exit(1)


def summary_lines(result: dict) -> list[str]:
    lines = [f"{result['task']} ({result['peer']}: {result['peer_task']}) at {result['num_envs']:,} worlds on "
             f"{result['card']}, commit {result['commit']}"]
    for r in result["sides"]:
        step = r.get("step", {}).get("env_steps_per_s")
        train = r.get("train", {})
        lines.append(f"{r['side']:>6}: bare step {fmt(step)} env steps/s, training {fmt(train.get('env_steps_per_s'))}"
                     f" env steps/s, after {fmt(train.get('train_time_s'), '.0f')} s / {fmt(train.get('frames'))} env "
                     f"steps: |v_xy error| {fmt(train.get('lin_vel_error'), '.3f')} m/s"
                     + (f"  error: {r['error']}" if "error" in r else ""))
    return lines


def fmt(value, spec: str = ",.0f") -> str:
    return "n/a" if value is None else format(value, spec)


# --- RESULTS.md: the section `python -m benchmarks table` renders from the peer files ---------------------------

def value_at(curve: list[dict], key: str, limit: float) -> dict | None:
    """The last curve row with `key` <= limit (None before the first)."""
    rows = [r for r in curve if r[key] <= limit]
    return rows[-1] if rows else None


def checkpoints(top: float, count: int = 5) -> list[float]:
    return [top * (i + 1) / count for i in range(count)]



def curve_table(pair: list, names: list[str], by: str, other: str) -> list[str]:
    """Both sides' curves against `by` ("time": training s, or "frame": env steps): at each checkpoint, each side's
    last iteration at or before it, with its `other` column and the two tracking errors."""
    heads = {"time": ("training time", "training s", "the time"), "frame": ("env steps", "env steps", "the env steps")}
    lines = ["", f"Against {heads[by][0]}: each side's last iteration at or before {heads[by][2]}.", "",
             f"| {heads[by][1]} | " + " | ".join(f"{n} {heads[other][1]} | {n} \\|v_xy error\\| | {n} \\|yaw error\\|"
                                               for n in names) + " |",
             "|---:|" + "---:|---:|---:|" * len(pair)]
    show = {"time": lambda v: f"{v:.0f}", "frame": lambda v: f"{v:,.0f}"}
    for at in checkpoints(min(c[3][-1][by] for c in pair)):
        cells = []
        for c in pair:
            row = value_at(c[3], by, at)
            cells += (["-"] * 3 if row is None else
                      [show[other](row[other]), f"{row['lin_vel_error']:.3f}", f"{row['yaw_rate_error']:.3f}"])
        lines.append(f"| {show[by](at)} | " + " | ".join(cells) + " |")
    return lines

def table_section(files: dict, link, source_versions) -> list[str]:
    """The markdown of the peer comparison: rates, then the curves against training time and against env steps.
    `files`: path -> peer JSON; `link(path)`: a markdown link; `source_versions(dict)`: a versions string."""
    if not files:
        return []
    lines = ["## Side by side with mjlab", "",
             "`python -m benchmarks peer mjlab`: mjlab 1.6.0's Go1 flat velocity task in its own virtual environment "
             "and ours (`task=Go1`), at the same world count on the same device, one after the other. Bare step: the "
             "vec env's step with fixed random actions after a warm-up (resets included). Training: PPO env steps / "
             "training time, the first iteration left out; each side's own PPO (mjlab: rsl_rl with its Go1 config, "
             "24 steps per env; ours: rl_games, cfg/train/Go1PPO.yaml, horizon 24). Tracking errors: mean |v_xy - "
             "command_xy| (m/s) and |yaw rate - command| (rad/s) over an iteration's world-steps, computed the same "
             "way for both. Start to 1st iteration: process start to the end of the first training iteration "
             "(imports, build, kernel compilation, that iteration; mjlab's bare-step phase left out). Load: the "
             "1-minute load average before and after each side's run (the machine is "
             "shared: above its core count, other work was competing).", "",
             "| task | card | side | engine | num_envs | bare step env steps/s | training env steps/s | iterations "
             "| env steps | training s | \\|v_xy error\\| at end | \\|yaw error\\| at end | start to 1st iteration s "
             "| load 1 min "
             "| date | commit |",
             "|---|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|---|---|"]
    curves = []
    for path, data in files.items():
        for r in data["sides"]:
            name = "ours" if r["side"] == "ours" else f"{data['peer']} {data.get('peer_version', '')}".strip()
            task = data["task"] if r["side"] == "ours" else r.get("task") or data.get("peer_task")
            head = f"| {task} | {data['card']} | {name} | {cell(r.get('engine', ''))} | {data['num_envs']:,} "
            tail = f"| {date_of(data)} | {data['commit']} |"
            load = r.get("load_1min", {})
            load_text = f"{load['before']:.1f} -> {load['after']:.1f}" if load else "not recorded"
            train = r.get("train", {})
            if "error" in r and not train and "step" not in r:
                lines.append(head + f"| error: {cell(r['error'][:200])} | | | | | | | | {load_text} " + tail)
                continue
            lines.append(head + f"| {fmt(r.get('step', {}).get('env_steps_per_s'))} "
                         f"| {fmt(train.get('env_steps_per_s'))} | {fmt(train.get('iterations'))} "
                         f"| {fmt(train.get('frames'))} | {fmt(train.get('train_time_s'))} "
                         f"| {fmt(train.get('lin_vel_error'), '.3f')} | {fmt(train.get('yaw_rate_error'), '.3f')} "
                         f"| {fmt(r.get('startup_s'), '.0f')} | {load_text} " + tail)
            if train.get("curve"):
                curves.append((path, data, name, train["curve"]))
    errors = [f"{link(path)} {r['side']}: {cell(r['error'])}" for path, data in files.items() for r in data["sides"]
              if "error" in r]
    if errors:
        lines += ["", "Errors recorded: " + "; ".join(errors)]
    for path, data in files.items():
        pair = [c for c in curves if c[0] == path]
        if len(pair) < 2:
            continue
        names = [c[2] for c in pair]
        lines += ["", f"### Learning curve, {data['task']} at {data['num_envs']:,} worlds on {data['card']} "
                  f"({link(path)})"]
        lines += curve_table(pair, names, "time", "frame")
        lines += curve_table(pair, names, "frame", "time")
    lines += ["", "Sources:", ""]
    for path, data in files.items():
        line = (f"- {link(path)}: {data['card']}, {date_of(data)}, commit {data['commit']}; ours: "
                f"{source_versions(data)}; command as run then: `{data['command']}`")
        if data.get("note"):
            line += f"; note: {cell(data['note'])}"
        for r in data["sides"]:
            if r["side"] != "ours" and r.get("versions"):
                line += f"; {r['side']}'s venv: " + ", ".join(f"{k} {v}" for k, v in r["versions"].items())
            if r.get("command"):
                line += f"; {r['side']} ran `{r['command']}`"
        lines.append(line)
    return lines


def date_of(data: dict) -> str:
    return data.get("date") or "date not recorded"


def cell(text) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")
