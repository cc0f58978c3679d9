"""Will `num_envs` worlds fit? An estimate before anything is allocated, so that too many worlds is one line
(with the estimate and the largest `num_envs` that fits) instead of the kernel's OOM killer or a CUDA error.

Two checks share the message (`check_fits`):
- train.py's pre-flight, before torch loads, from figures recorded in benchmarks/results:
  - on the CPU, a CPU training run's peak RAM per world for the task and engine (`cpu_bytes_per_world`, from
    `python -m benchmarks memory`: the simulation, the task's and PPO's buffers together) + MARGIN;
  - else (a GPU, or no CPU figure) the device bytes per world that `python -m benchmarks throughput` measured
    (`gpu_bytes_per_world`: the simulation, its graphs and the task's buffers) + MARGIN for the policy's rollout
    buffers and the allocator. Warp's CPU device allocates the same arrays in RAM.
  Tasks without a recorded figure are left to the second check.
- the simulation layer (isaacgym_envs/sim), right before an engine allocates its worlds: the bytes per world of that
  engine's own arrays for this model, plus the same margin. It covers every task, one's own included, and both
  engines, but not the policy's training buffers: a lower bound for a training run.
Available: MemAvailable of /proc/meminfo on the CPU, the device's free memory on a GPU. Only the standard library
here: it runs in train.py's pre-flight, before torch loads, and the simulation layer imports it.
"""

from __future__ import annotations

import functools
import glob
import json
import os
from pathlib import Path

from isaacgym_envs.utils.engines import ENGINES
from isaacgym_envs.utils.errors import ConfigError

RESULTS = Path(__file__).resolve().parent.parent / "benchmarks" / "results"
# x the recorded bytes per world: PPO's rollout buffers and allocator slack on top of a simulation's figure; run to
# run spread (15-17 KiB for Cartpole) on a CPU training run's measured peak
MARGIN = 1.25


@functools.cache
def _result_rows(results: Path) -> tuple[tuple[str, str, dict], ...]:
    """(task, physics, row) of every row of the JSON files in `results`, read once per process (the pre-flight
    looks up three fields); physics "" where a file has none."""
    found = []
    for path in sorted(glob.glob(str(results / "*.json"))):
        try:
            data = json.loads(Path(path).read_text())
        except (OSError, ValueError):
            continue
        rows = data.get("rows", []) if isinstance(data, dict) else []
        for row in rows if isinstance(rows, list) else []:
            if isinstance(row, dict) and isinstance(task := row.get("task", data.get("task")), str):
                found.append((task, str(row.get("physics", "")), row))
    return tuple(found)


def _recorded(field: str) -> dict[tuple[str, str], float]:
    """(task, physics) -> the largest `field` recorded under benchmarks/results."""
    found: dict[tuple[str, str], float] = {}
    for task, physics, row in _result_rows(RESULTS):
        value = row.get(field)
        if isinstance(value, (int, float)) and value > 0:
            found[task, physics] = max(found.get((task, physics), 0.0), float(value))
    return found


@functools.cache
def recorded_bytes_per_world() -> dict[str, float]:
    """Task name -> the largest `gpu_bytes_per_world` recorded for it under benchmarks/results (any card)."""
    found: dict[str, float] = {}
    for (task, _), value in _recorded("gpu_bytes_per_world").items():
        found[task] = max(found.get(task, 0.0), value)
    return found


@functools.cache
def recorded_cpu_training_bytes_per_world() -> dict[tuple[str, str], float]:
    """(task, physics) -> `cpu_bytes_per_world`: a CPU training run's peak RAM per world, simulation and PPO's
    buffers together (`python -m benchmarks memory`)."""
    return _recorded("cpu_bytes_per_world")


def available_ram_bytes() -> int | None:
    """MemAvailable from /proc/meminfo (Linux), else None (not checked)."""
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        return None
    return None


def format_gib(n: float, digits: int = 1) -> str:
    return f"{n / 2**30:.{digits}f} GiB"


def _kib(n: float) -> str:
    kib = n / 1024
    return f"{kib:.0f} KiB" if kib >= 10 else f"{kib:.1f} KiB"


def check_fits(num_envs: int, per_world: float, available: int | None, where: str, whose: str, basis: str) -> None:
    """The one line for `num_envs` worlds of `per_world` bytes each (margin included) that need more than
    `available` bytes: `whose` needs it ("Ant", "the cartpole model on MuJoCo C"), `basis` says where the figure
    comes from, `where` what is available ("of RAM", "free on cuda:0"). None available: not checked."""
    if available is None or num_envs <= 0 or per_world <= 0:
        return
    need = num_envs * per_world
    if need <= available:
        return
    fits = int(available // per_world)
    raise ConfigError(
        f"num_envs={num_envs} will not fit: {whose} needs about {_kib(per_world)} per world ({format_gib(need)} in "
        f"all; {basis}), and {format_gib(available)} {where} is available; the largest num_envs that fits is about "
        f"{fits}")


def check_recorded_worlds_fit(task_name: str, num_envs: int, available: int | None, where: str) -> None:
    """One line if `num_envs` worlds of `task_name` need more than `available` bytes (`where`: 'of RAM', ...), by
    the size benchmarks/results recorded for it (none recorded: left to the simulation layer's check)."""
    per_world = recorded_bytes_per_world().get(task_name)
    if per_world is None:
        return
    check_fits(num_envs, per_world * MARGIN, available, where, task_name,
               f"benchmarks/results' measured size + {MARGIN - 1:.0%} for the policy's buffers")


@functools.cache
def recorded_cpu_image_bytes_per_world() -> dict[tuple[str, str], float]:
    """(task, physics) -> the camera tensors' bytes per world of the config a `cpu_bytes_per_world` was measured at."""
    return _recorded("image_bytes_per_world")


def check_cpu_worlds_fit(task_name: str, num_envs: int, sim_device: str, physics: str | None = None,
                         image_bytes: int | None = 0) -> None:
    """Before torch loads: the CPU case (sim_device=cpu, or auto on a machine without an NVIDIA device). A CPU
    training run's measured peak per world for this engine, where one is recorded, else the GPU figure.

    A camera task's figure is scaled by this run's camera tensors per world (`image_bytes`, from its
    `task.env.cameras`) against those it was measured with: images, their rollout storage and the encoder's
    activations make up nearly all of it (6 MiB per world for CartpoleCamera's two stacked 64x64 RGB frames).
    `image_bytes` None (cameras that do not parse): left to the simulation layer's check."""
    if not (sim_device == "cpu" or (sim_device == "auto" and not os.path.exists("/dev/nvidia0"))):
        return
    engine = physics if physics in ENGINES else "mujoco"  # auto on the CPU: MuJoCo C
    per_world = recorded_cpu_training_bytes_per_world().get((task_name, engine))
    measured_images = recorded_cpu_image_bytes_per_world().get((task_name, engine), 0)
    if per_world is None or (measured_images and not image_bytes):
        if not image_bytes:
            check_recorded_worlds_fit(task_name, num_envs, available_ram_bytes(), "of RAM")
        return
    basis = f"a CPU training run's measured peak in benchmarks/results + {MARGIN - 1:.0%}"
    if measured_images and image_bytes != measured_images:
        per_world *= image_bytes / measured_images
        basis += (f", scaled by this run's camera tensors ({_kib(image_bytes)} per world; "
                  f"{_kib(measured_images)} where measured)")
    engine_name = "MuJoCo Warp" if engine == "warp" else "MuJoCo C"
    check_fits(num_envs, per_world * MARGIN, available_ram_bytes(), "of RAM", f"{task_name} on {engine_name}", basis)


def check_gpu_worlds_fit(task_name: str, num_envs: int, sim_device: str) -> None:
    """Once torch is loaded: the GPU case, against the device's free memory now."""
    import torch

    if not sim_device.startswith("cuda") or not torch.cuda.is_available():
        return
    free, _ = torch.cuda.mem_get_info(torch.device(sim_device))
    check_recorded_worlds_fit(task_name, num_envs, free, f"free on {sim_device}")
