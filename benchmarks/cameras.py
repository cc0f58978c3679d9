"""Camera rendering next to physics: MuJoCo Warp's batched ray tracer frames/s vs the physics step, per task and size.

    python -m benchmarks cameras [tasks=Cartpole,Ant] [num_envs=1024,4096] [size=64] [steps=50]
        [skip=step,video] out=DIR
    python -m benchmarks cameras part=train [num_envs=1024] [seconds=150] [train_overrides="k=v ..."] out=DIR

part=render (default), for each task and world count:
- physics: one control step of the task's model (its substeps, one Warp graph), random controls;
- render rgb / depth: one `CameraSensors.render()` of a size x size camera in every world (poses, BVH refit, ray
  tracing, unpack into (N, C, H, W) tensors; one Warp graph); frames/s = worlds / seconds;
- CartpoleCamera's `VecTask.step` with and without its camera (the cost of rendering inside the captured step, and
  which graph mode the step got), and with its camera plus visual randomization (`randomize=True`: its YAML's
  appearance-only section, per-world colours and light redrawn on reset), and one 640x480 video frame of
  CartpoleCamera's scene through the batched renderer (1 world and a grid of 16), plus OpenGL's where a GL context
  works here.
Cartpole renders assets/cartpole_camera.xml (Cartpole's physics plus visual geoms and camera "front"); Ant renders
assets/ant.xml with a tracking camera added here through MjSpec (the asset has none).

part=train: `train.py task=CartpoleCamera` for at most `seconds` (run dir under runs/), then the time (s) and epoch
at which the mean episode reward first reached 400, and rl_games' median `fps total` (env steps/s including
learning); out/ gets the log, metrics.jsonl and the learning curve beside the JSON.

Writes <out>/render_throughput_<card>.json (or train_CartpoleCamera_<card>.json) and prints a table.
"""

from __future__ import annotations

import json
import platform
import shutil
import subprocess
import sys
import time
from pathlib import Path

import mujoco
import torch

from benchmarks import common
from benchmarks.common import RESULTS, ROOT, timed

DEFAULTS = {"part": "render", "tasks": "Cartpole,Ant", "num_envs": "1024,4096", "size": "64", "steps": "50",
            "seconds": "150", "skip": "", "train_overrides": "", "device": "auto",
            "out": str(RESULTS)}
REWARD = 400.0


def parse_args(argv: list[str]) -> dict:
    args = common.parse_args(argv, DEFAULTS)
    if args["part"] not in ("render", "train"):
        sys.exit(f"error: part={args['part']!r}; allowed: render, train")
    return args


def card(device: str) -> str:
    return torch.cuda.get_device_name(device) if device.startswith("cuda") else f"CPU ({platform.processor() or 'cpu'})"


def scene(task: str) -> tuple[mujoco.MjModel, str]:
    """(model, camera name) rendered for `task`."""
    if task == "Cartpole":
        return mujoco.MjModel.from_xml_path(str(ROOT / "assets" / "cartpole_camera.xml")), "front"
    if task == "Ant":
        spec = mujoco.MjSpec.from_file(str(ROOT / "assets" / "ant.xml"))
        spec.body("torso").add_camera(name="bench_track", mode=mujoco.mjtCamLight.mjCAMLIGHT_TRACKCOM,
                                      pos=[0.0, -3.0, 1.5], quat=[0.8660254, 0.5, 0.0, 0.0], fovy=45.0)
        return spec.compile(), "bench_track"
    sys.exit(f"error: task {task!r}; allowed: Cartpole, Ant")


def build_task(name: str, num_envs: int, device: str, *overrides: str):
    """The task as cfg/task/<name>.yaml configures it, with command-line style `overrides`."""
    from isaacgym_envs import make

    return make(task=name, num_envs=num_envs, sim_device=device, rl_device=device, seed=0, overrides=list(overrides))


def render_rows(args: dict) -> list[dict]:
    from isaacgym_envs.cameras import CameraSensors
    from isaacgym_envs.config import CameraConfig
    from isaacgym_envs.sim.warp import WarpSimulation

    device, size, steps = args["device"], int(args["size"]), int(args["steps"])
    rows = []
    for task in args["tasks"].split(","):
        model, camera = scene(task)
        for n in [int(v) for v in args["num_envs"].split(",")]:
            sim = WarpSimulation(model, n, device, substeps=2, use_graph=True)
            sim.ctrl.uniform_(-1, 1)
            for _ in range(5):
                sim.step()
            physics = timed(sim.step, steps, device)
            row = {"task": task, "num_envs": n, "physics_step_ms": physics * 1e3, "physics_steps_per_s": n / physics}
            for modality in ("rgb", "depth"):
                cams = CameraSensors(sim, [CameraConfig(name=camera, width=size, height=size,
                                                        modalities=[modality])], task_name=task)
                seconds = timed(cams.render, steps, device)
                row[f"{modality}_render_ms"] = seconds * 1e3
                row[f"{modality}_frames_per_s"] = n / seconds
                row[f"{modality}_render_over_physics"] = seconds / physics
                cams.close()
            sim.close()
            rows.append(row)
            print(f"{task:9s} {n:6d} worlds | physics {physics * 1e3:7.3f} ms | rgb {row['rgb_render_ms']:7.3f} ms "
                  f"({row['rgb_frames_per_s']:11.0f} frames/s, x{row['rgb_render_over_physics']:.2f}) | depth "
                  f"{row['depth_render_ms']:7.3f} ms ({row['depth_frames_per_s']:11.0f} frames/s)", flush=True)
    return rows


def step_rows(args: dict) -> list[dict]:
    """CartpoleCamera's env step with its camera, with its camera and visual randomization (the YAML's
    `randomize=True` section: appearance only), and without a camera (observations: state), random actions."""
    device, size, steps = args["device"], int(args["size"]), int(args["steps"])
    rows = []
    for n in [int(v) for v in args["num_envs"].split(",")]:
        row = {"task": "CartpoleCamera", "num_envs": n}
        camera = (f"task.env.cameras.0.width={size}", f"task.env.cameras.0.height={size}")
        for label, overrides in (("camera", camera), ("camera_visual", (*camera, "randomize=True")),
                                 ("no_camera", ("task.env.cameras=[]", "task.env.observations=[state]"))):
            task = build_task("CartpoleCamera", n, device, *overrides)
            task.reset()
            actions = torch.rand(n, 1, device=device) * 2 - 1
            seconds = timed(lambda: task.step(actions), max(steps, 10), device)  # the first steps capture graphs
            seconds = timed(lambda: task.step(actions), steps, device)
            row[f"step_ms_{label}"] = seconds * 1e3
            row[f"graph_mode_{label}"] = task.step_graph_mode
            task.close()
        row["camera_cost_ms"] = row["step_ms_camera"] - row["step_ms_no_camera"]
        row["visual_randomization_cost_ms"] = row["step_ms_camera_visual"] - row["step_ms_camera"]
        rows.append(row)
        print(f"CartpoleCamera {n:6d} envs | step {row['step_ms_camera']:.3f} ms with the camera, "
              f"{row['step_ms_camera_visual']:.3f} ms with visual randomization too, "
              f"{row['step_ms_no_camera']:.3f} ms without ({row['graph_mode_camera']})", flush=True)
    return rows


def video_rows(args: dict) -> list[dict]:
    """Milliseconds per 640x480 clip frame (host copy included) through each renderer that works here."""
    from isaacgym_envs.render import FrameRenderer, available_gl_backend, make_frame_renderer

    device = args["device"]
    task = build_task("CartpoleCamera", 64, device, "task.env.cameras=[]", "task.env.observations=[state]")
    task.reset()
    rows = []
    backend, why = available_gl_backend()
    for renderer, grid in (("batched", 1), ("batched", 16), ("gl", 1), ("gl", 16)):
        if renderer == "gl" and backend is None:
            rows.append({"renderer": "gl", "grid": grid, "skipped": why})
            continue
        frames = make_frame_renderer(task, renderer, grid=grid) if renderer == "batched" else \
            FrameRenderer(task, grid=grid)
        seconds = timed(frames.render, 20, device)
        frames.close()
        rows.append({"renderer": renderer, "grid": grid, "frame_ms": seconds * 1e3})
        print(f"video frame 640x480, {renderer}, {grid} worlds: {seconds * 1e3:.2f} ms", flush=True)
    task.close()
    return rows


def train_part(args: dict, out: Path) -> dict:
    from benchmarks.summarize import summarize

    n, seconds = int(args["num_envs"].split(",")[0]), int(args["seconds"])
    run_dir = ROOT / "runs" / f"render_throughput_CartpoleCamera_{n}_{time.strftime('%Y-%m-%d_%H-%M-%S')}"
    log = out / f"train_CartpoleCamera_{n}.log"  # out gets a few files: log, metrics, learning curve, JSON
    cmd = [sys.executable, str(ROOT / "train.py"), "task=CartpoleCamera", f"num_envs={n}", "headless=True",
           "max_iterations=100000", f"sim_device={args['device']}", f"rl_device={args['device']}",
           f"hydra.run.dir={run_dir}", *args["train_overrides"].split()]
    start = time.perf_counter()
    with open(log, "w") as f:  # SIGINT at the limit: train.py saves a checkpoint and exits 0
        proc = subprocess.Popen(cmd, cwd=ROOT, stdout=f, stderr=subprocess.STDOUT)
        try:
            proc.wait(timeout=seconds)
        except subprocess.TimeoutExpired:
            proc.send_signal(2)
            proc.wait(timeout=120)
    if not (run_dir / "metrics.jsonl").exists():
        print(f"CartpoleCamera {n} envs: no epoch finished in {seconds} s (log: {log})", flush=True)
        return {"num_envs": n, "error": f"no epoch finished in {seconds} s", "returncode": proc.returncode}
    rows = [json.loads(line) for line in open(run_dir / "metrics.jsonl")]
    shutil.copy(run_dir / "metrics.jsonl", out / f"train_CartpoleCamera_{n}_metrics.jsonl")
    if (run_dir / "summary.png").exists():
        shutil.copy(run_dir / "summary.png", out / f"train_CartpoleCamera_{n}_curve.png")
    summary = summarize(rows, [f"episode/reward_mean>={REWARD}"], str(log))
    summary.update(num_envs=n, wall_s=time.perf_counter() - start, returncode=proc.returncode, run_dir=str(run_dir))
    first = summary.get("first_all")
    print(f"CartpoleCamera {n} envs: reward >= {REWARD:.0f} "
          + (f"at {first['time_s']:.1f} s of training (epoch {first['epoch']})" if first else "not reached")
          + f"; fps total (median) {summary.get('fps_total_median', float('nan')):.0f}; "
          f"last {summary['last']}", flush=True)
    return summary


def main(argv: list[str]) -> None:
    args = parse_args(argv)
    out = Path(args["out"])
    out.mkdir(parents=True, exist_ok=True)
    import mujoco_warp
    import warp

    meta = {"card": card(args["device"]), "device": args["device"], "torch": torch.__version__,
            "warp": warp.__version__, "mujoco": mujoco.__version__,
            "mujoco_warp": getattr(mujoco_warp, "__version__", "4.0.0"), "args": args, "commit": common.commit(),
            "date": common.utc_date(),
            "versions": common.versions()}
    tag = meta["card"].replace(" ", "_").replace("(", "").replace(")", "")
    if args["part"] == "train":
        path = out / f"train_CartpoleCamera_{tag}.json"
        parts = {"train": train_part}
    else:
        path = out / f"render_throughput_{tag}.json"
        skip = args["skip"].split(",")
        parts = {name: fn for name, fn in (("render", render_rows), ("step", step_rows), ("video", video_rows))
                 if name not in skip}
    result = dict(meta)
    for name, fn in parts.items():  # the JSON is rewritten after each part: a run cut short keeps what it measured
        result[name] = fn(args, out) if name == "train" else fn(args)
        path.write_text(json.dumps(result, indent=2) + "\n")
    print(f"wrote {path}")

