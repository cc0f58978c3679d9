"""Too many worlds for the memory: the simulation layer's estimate from the model (every task, both engines), the
one-line error before anything is allocated, and no run dir left by train.py (issue 29 item 7)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import mujoco
import numpy as np
import pytest
import torch

from isaacgym_envs import memory
from isaacgym_envs.run_dirs import remove_unused_run_dir
from isaacgym_envs.sim import BufferSizes, make_simulation, mujoco_batch, mujoco_c, warp
from isaacgym_envs.utils.errors import ConfigError

ROOT = Path(__file__).resolve().parent.parent
TRAIN = str(ROOT / "train.py")


def model(name: str) -> mujoco.MjModel:
    return mujoco.MjModel.from_xml_path(str(ROOT / "assets" / f"{name}.xml"))


def held_bytes(sim) -> int:
    """Bytes of the numpy arrays and torch tensors a MuJoCo C simulation holds, each buffer counted once."""
    seen: set[int] = set()
    total = 0

    def add(value) -> None:
        nonlocal total
        if isinstance(value, dict):
            for item in value.values():
                add(item)
            return
        if isinstance(value, torch.Tensor):
            key, size = value.untyped_storage().data_ptr(), value.untyped_storage().nbytes()
        elif isinstance(value, np.ndarray):
            while isinstance(value.base, np.ndarray):
                value = value.base
            key, size = value.__array_interface__["data"][0], value.nbytes
        else:
            return
        if key not in seen:
            seen.add(key)
            total += size

    for value in vars(sim).values():
        add(value)
    return total


def allocated_per_world(engine: str, mj_model: mujoco.MjModel, sizes: tuple[int, int] = (8, 16),
                        mujoco_engine: str = "batch", batch_sizes: dict[str, int] | None = None) -> float:
    """What one more world costs, measured: the arrays the engine allocated at two world counts."""
    totals = []
    for n in sizes:
        sim = make_simulation(engine, mj_model, n, "cpu", 2, buffer_sizes=BufferSizes(nconmax=16, njmax=32),
                              use_graph=False, threads=1, mujoco_engine=mujoco_engine,
                              batch_sizes={name: n for name in batch_sizes or {}})
        totals.append(warp.array_bytes(sim.data, set()) if engine == "warp" else held_bytes(sim))
        sim.close()
    return (totals[1] - totals[0]) / (sizes[1] - sizes[0])


@pytest.mark.parametrize("engine", ["batch", "rollout", "warp"])
def test_the_estimate_for_cartpole_is_what_the_engine_allocates(engine):
    mj_model = model("cartpole")
    if engine == "warp":
        estimate = warp.bytes_per_world(mj_model, BufferSizes(nconmax=16, njmax=32), 8)
    elif engine == "rollout":
        estimate = mujoco_c.bytes_per_world(mj_model, 2)
    else:
        estimate = mujoco_batch.bytes_per_world(mj_model)
    measured = allocated_per_world("warp" if engine == "warp" else "mujoco", mj_model, mujoco_engine=engine)
    assert measured > 0 and measured <= estimate <= 1.05 * measured, (estimate, measured)


def test_randomized_fields_on_the_batch_engine_cost_their_rows_not_a_model_per_world():
    ant, fields = model("ant"), {"geom_friction": 1, "body_mass": 1}
    estimate = mujoco_batch.bytes_per_world(ant, fields)
    measured = allocated_per_world("mujoco", ant, batch_sizes=fields)
    assert measured <= estimate <= 1.05 * measured, (estimate, measured)
    assert estimate - mujoco_batch.bytes_per_world(ant) == 12 * (ant.ngeom * 3 + ant.nbody)  # float64 + float32
    assert estimate < mujoco.mj_sizeModel(ant) < mujoco_c.bytes_per_world(ant, 2, fields)


def test_mujoco_c_worlds_are_smaller_than_mujoco_warp_worlds():
    ant = model("ant")
    on_c = mujoco_c.bytes_per_world(ant, 2)
    on_warp = warp.bytes_per_world(ant, BufferSizes(nconmax=16, njmax=58), 8)
    assert 0 < on_c < on_warp / 3, (on_c, on_warp)
    randomized = mujoco_c.bytes_per_world(ant, 2, {"geom_friction": 8})
    assert randomized > on_c + 2 * mujoco.mj_sizeModel(ant)  # each world's own MjModel and its timestep-0 copy


@pytest.mark.parametrize("engine", ["mujoco", "warp"])
def test_too_many_cartpole_worlds_are_one_line_before_anything_is_allocated(engine, monkeypatch):
    """Cartpole has no size in benchmarks/results: the simulation layer's check is the one that fires."""
    mj_model = model("cartpole")
    assert "Cartpole" not in memory.recorded_bytes_per_world()
    sizes = BufferSizes(nconmax=16, njmax=32)
    per_world = (warp.bytes_per_world(mj_model, sizes, 1000) if engine == "warp"
                 else mujoco_batch.bytes_per_world(mj_model)) * memory.MARGIN
    monkeypatch.setattr(memory, "available_ram_bytes", lambda: int(per_world * 1000))
    with pytest.raises(ConfigError) as info:
        make_simulation(engine, mj_model, 10**12, "cpu", 2, buffer_sizes=sizes, use_graph=False, threads=1)
    message = str(info.value)
    name = "MuJoCo Warp" if engine == "warp" else "MuJoCo C"
    assert message.startswith(f"num_envs={10**12} will not fit: the cartpole model on {name} needs about "), message
    assert message.endswith("of RAM is available; the largest num_envs that fits is about 1000"), message
    assert "\n" not in message
    make_simulation(engine, mj_model, 1000, "cpu", 2, buffer_sizes=sizes, use_graph=False, threads=1).close()


def test_a_task_without_a_recorded_size_is_checked_when_it_is_built(monkeypatch, tmp_path):
    from isaacgym_envs import make

    monkeypatch.setattr(memory, "available_ram_bytes", lambda: 4096)
    monkeypatch.setattr(memory, "RESULTS", tmp_path)  # nothing recorded: no pre-flight figure
    for cached in (memory.recorded_cpu_training_bytes_per_world, memory.recorded_cpu_image_bytes_per_world,
                   memory.recorded_bytes_per_world):
        cached.cache_clear()
    try:
        with pytest.raises(ConfigError, match=r"^num_envs=64 will not fit: the cartpole_camera model on MuJoCo C "):
            make(task="CartpoleCamera", num_envs=64, sim_device="cpu", rl_device="cpu", overrides=["physics=mujoco"])
    finally:
        for cached in (memory.recorded_cpu_training_bytes_per_world, memory.recorded_cpu_image_bytes_per_world,
                       memory.recorded_bytes_per_world):
            cached.cache_clear()


def test_camera_images_are_counted_with_the_worlds(monkeypatch):
    from isaacgym_envs.cameras import CameraSensors, images_bytes_per_world
    from isaacgym_envs.config import CameraConfig

    mj_model = model("cartpole_camera")
    cameras = [CameraConfig(name="front", width=64, height=64, modalities=["rgb"], dtype="uint8", frames=2)]
    context = dict(cam_res=[(64, 64)], render_rgb=[True], render_depth=[False], render_seg=[False],
                   cam_active=[mujoco.mj_name2id(mj_model, mujoco.mjtObj.mjOBJ_CAMERA, "front")],
                   use_precomputed_rays=True, use_shadows=False)
    images = images_bytes_per_world(mj_model, cameras, context, "cpu")
    assert images >= 64 * 64 * 4 + 3 * 64 * 64 * 3  # the packed ray-traced image, the uint8 image, 2 stacked frames
    n = 4
    sim = make_simulation("mujoco", mj_model, n, "cpu", 2, threads=1)
    mirror = warp.bytes_per_world(mj_model, BufferSizes(nconmax=1, njmax=1), n)
    monkeypatch.setattr(memory, "available_ram_bytes", lambda: int(n * mirror * memory.MARGIN) + 1)  # the mirror fits
    with pytest.raises(ConfigError, match=r"^num_envs=4 will not fit: the cartpole_camera model with its cameras "):
        CameraSensors(sim, cameras, task_name="CartpoleCamera", use_graph=False)
    sim.close()


def test_a_run_dir_with_only_what_a_job_writes_first_is_removed(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    run = tmp_path / "runs" / "Cartpole_1"
    (run / ".hydra").mkdir(parents=True)
    for name in (".hydra/config.yaml", ".hydra/hydra.yaml", ".hydra/overrides.yaml", "config.yaml"):
        (run / name).write_text("x")
    (run / "nn").mkdir()
    assert remove_unused_run_dir(str(run)) and not (tmp_path / "runs").exists()  # runs/ was left empty: gone too
    kept = tmp_path / "runs" / "Cartpole_2"
    (kept / "nn").mkdir(parents=True)
    (kept / "config.yaml").write_text("x")
    (kept / "nn" / "last_Cartpole.pth").write_text("x")
    assert not remove_unused_run_dir(str(kept)) and (kept / "nn" / "last_Cartpole.pth").exists()
    assert not remove_unused_run_dir(str(tmp_path))  # the working directory itself is never removed


@pytest.mark.parametrize("task, physics, starts", [
    # a CPU training run's figure in benchmarks/results: checked before torch loads
    ("Cartpole", "mujoco", "Cartpole on MuJoCo C needs about "),
    ("CartpoleCamera", "warp", "CartpoleCamera on MuJoCo Warp needs about "),
    # one's own task (examples/pendulum), no recorded figure: the simulation layer's check from the model
    ("Pendulum", "warp", "the pendulum model on MuJoCo Warp needs about "),
])
def test_too_many_worlds_from_train_py_exit_2_with_no_run_dir_and_no_allocation(task, physics, starts, tmp_path):
    """10**9 worlds fit no machine; the peak RSS shows nothing was allocated for them."""
    code = ("import resource, subprocess, sys; p = subprocess.run(sys.argv[1:]); "
            "print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss, p.returncode)")
    config_dir = ["-cd", str(ROOT / "examples" / "pendulum" / "cfg")] if task == "Pendulum" else []
    train = [sys.executable, TRAIN, *config_dir, f"task={task}", "num_envs=1000000000", "sim_device=cpu",
             "rl_device=cpu", "headless=True", "max_iterations=1", f"physics={physics}"]
    proc = subprocess.run([sys.executable, "-c", code, *train], cwd=tmp_path, capture_output=True, text=True,
                          timeout=300)
    max_rss_kib, returncode = map(int, proc.stdout.strip().splitlines()[-1].split())
    lines = proc.stderr.strip().splitlines()
    assert returncode == 2 and len(lines) == 1, proc.stdout[-2000:] + proc.stderr[-2000:]
    assert lines[0].startswith(f"error: num_envs=1000000000 will not fit: {starts}"), lines[0]
    assert 0 < int(lines[0].rsplit(" ", 1)[1]) < 10**9
    assert max_rss_kib < 2 * 2**20, max_rss_kib  # KiB: under 2 GiB, torch and the simulator loaded, no worlds
    assert os.listdir(tmp_path) == []  # no runs/ (Hydra's job dir was removed with the error)


def test_a_camera_tasks_figure_scales_with_its_camera_tensors(tmp_path, monkeypatch):
    """CartpoleCamera's CPU figure was measured with two stacked 64x64 RGB frames; 128x128 needs 4x as much per
    world, said with the sizes it was scaled by. Cameras that do not parse are left to the simulation layer."""
    from isaacgym_envs.config import camera_tensor_bytes

    measured = camera_tensor_bytes([{"name": "front", "width": 64, "height": 64, "frames": 2}])
    larger = camera_tensor_bytes([{"name": "front", "width": 128, "height": 128, "frames": 2}])
    assert (measured, larger) == (3 * 64 * 64 * 3, 4 * 3 * 64 * 64 * 3)  # the image and its stack of 2, uint8 RGB
    assert camera_tensor_bytes([{"name": "front", "widht": 64}]) is None
    (tmp_path / "memory.json").write_text(json.dumps({"rows": [
        {"task": "Cam", "physics": "mujoco", "cpu_bytes_per_world": 8000.0, "image_bytes_per_world": measured}]}))
    monkeypatch.setattr(memory, "RESULTS", tmp_path)
    for cached in (memory.recorded_cpu_training_bytes_per_world, memory.recorded_cpu_image_bytes_per_world):
        cached.cache_clear()
    monkeypatch.setattr(memory, "available_ram_bytes", lambda: 10_000_000)
    try:
        memory.check_cpu_worlds_fit("Cam", 1000, "cpu", "mujoco", measured)  # 1000 x 8000 x 1.25 fits
        with pytest.raises(ConfigError) as info:
            memory.check_cpu_worlds_fit("Cam", 1000, "cpu", "mujoco", larger)
        assert str(info.value) == (
            "num_envs=1000 will not fit: Cam on MuJoCo C needs about 39 KiB per world (0.0 GiB in all; a CPU "
            "training run's measured peak in benchmarks/results + 25%, scaled by this run's camera tensors (144 KiB "
            "per world; 36 KiB where measured)), and 0.0 GiB of RAM is available; the largest num_envs that fits is "
            "about 250")
        memory.check_cpu_worlds_fit("Cam", 10**9, "cpu", "mujoco", None)  # unparsed cameras: not judged here
    finally:
        for cached in (memory.recorded_cpu_training_bytes_per_world, memory.recorded_cpu_image_bytes_per_world):
            cached.cache_clear()


def test_a_cpu_training_figure_is_preferred_on_the_cpu(tmp_path, monkeypatch):
    """On the CPU the pre-flight takes a CPU training run's recorded peak for the task and engine (it includes
    PPO's buffers, which the simulation's own figure does not), and the GPU figure where none is recorded."""
    (tmp_path / "memory.json").write_text(json.dumps({"rows": [
        {"task": "MyTask", "physics": "mujoco", "cpu_bytes_per_world": 4000.0}]}))
    (tmp_path / "MyTask_gpu.json").write_text(json.dumps({"task": "MyTask", "rows": [{"gpu_bytes_per_world": 8000}]}))
    monkeypatch.setattr(memory, "RESULTS", tmp_path)
    memory.recorded_bytes_per_world.cache_clear()
    memory.recorded_cpu_training_bytes_per_world.cache_clear()
    monkeypatch.setattr(memory, "available_ram_bytes", lambda: 5_000_000)
    try:
        with pytest.raises(ConfigError) as info:
            memory.check_cpu_worlds_fit("MyTask", 2000, "cpu", None)  # physics auto on the CPU: MuJoCo C
        assert str(info.value).startswith("num_envs=2000 will not fit: MyTask on MuJoCo C needs about 4.9 KiB per "
                                          "world (0.0 GiB in all; a CPU training run's measured peak in "
                                          "benchmarks/results + 25%)")
        assert str(info.value).endswith("the largest num_envs that fits is about 1000")
        with pytest.raises(ConfigError, match=r"MyTask needs about 9.8 KiB .* fits is about 500$"):
            memory.check_cpu_worlds_fit("MyTask", 2000, "cpu", "warp")  # no CPU figure for Warp: the GPU's
        memory.check_cpu_worlds_fit("MyTask", 1000, "cpu", "mujoco")  # fits
    finally:
        memory.recorded_bytes_per_world.cache_clear()
        memory.recorded_cpu_training_bytes_per_world.cache_clear()


def test_on_a_gpu_both_checks_read_the_devices_free_memory(monkeypatch):
    """No GPU here: torch.cuda's free-memory query is stood in for, so the GPU branch's arithmetic and message are
    checked (train.py's pre-flight from the recorded figure, and the simulation layer's from the model)."""
    from isaacgym_envs.sim.base import check_model_worlds_fit

    asked = []

    def mem_get_info(device):
        asked.append(str(device))
        return 2**30, 80 * 2**30  # 1 GiB free of 80

    monkeypatch.setattr(torch.cuda, "is_available", lambda: True)
    monkeypatch.setattr(torch.cuda, "mem_get_info", mem_get_info)
    per_world = memory.recorded_bytes_per_world()["Ant"] * memory.MARGIN
    fits = int(2**30 // per_world)
    memory.check_gpu_worlds_fit("Ant", fits, "cuda:0")
    with pytest.raises(ConfigError) as info:
        memory.check_gpu_worlds_fit("Ant", fits + 1, "cuda:0")
    assert str(info.value).endswith(f"and 1.0 GiB free on cuda:0 is available; the largest num_envs that fits is "
                                    f"about {fits}"), info.value
    memory.check_gpu_worlds_fit("Ant", 10**9, "cpu")  # a CPU simulation: not this check's
    with pytest.raises(ConfigError, match=r"the ant model on MuJoCo Warp needs about 1280 KiB per world .* 1.0 GiB "
                                          r"free on cuda:1 is available; the largest num_envs that fits is about 819$"):
        check_model_worlds_fit(1000, 2**20, torch.device("cuda:1"), "the ant model on MuJoCo Warp")
    assert asked == ["cuda:0", "cuda:0", "cuda:1"]
