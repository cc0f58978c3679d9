"""Camera observations on the CPU: MuJoCo Warp's batched ray tracer on Warp's CPU device (the path CI uses).

One CartpoleCamera at 32x32 (rgb + depth + segmentation, two stacked frames, image + state observations) serves
the tensor tests; a second one with camera jitter, a third stepping eagerly. One train.py run covers training from
pixels and a grid video written with MuJoCo's OpenGL switched off.
"""

from __future__ import annotations

import dataclasses
import glob
import json
import os
import subprocess
import sys

import imageio
import numpy as np
import pytest
import torch
from rl_games.algos_torch import model_builder

from isaacgym_envs.config import RandomizationConfig, RandomParamConfig, merge_into_schema
from isaacgym_envs.render import available_gl_backend, grid_shape, tile
from isaacgym_envs.rl import networks  # noqa: F401  (registers actor_critic_dict)
from isaacgym_envs.tasks import task_class
from isaacgym_envs.utils.errors import ConfigError

from conftest import ROOT, run_train
from test_no_host_sync import host_syncs_forbidden

N, SIZE = 4, 32
CAMERA = {"name": "front", "width": SIZE, "height": SIZE, "modalities": ["rgb", "depth", "segmentation"],
          "frames": 2}
POLE, CART = "pole_view", "cart_view"  # the visual geoms the camera sees


def camera_task(randomize: bool = False, camera_jitter: dict | None = None, **sim):
    cls = task_class("CartpoleCamera")
    values = {"env": {"numEnvs": N, "cameras": [CAMERA], "observations": ["front/rgb", "state"]}, "sim": sim}
    cfg = merge_into_schema(cls.config_class, values, "task", "test")
    if randomize:
        jitter = {k: RandomParamConfig(**v) for k, v in (camera_jitter or {}).items()}
        randomization = RandomizationConfig(physics={}, action_noise_std=0.0, action_latency=0,
                                            push=dataclasses.replace(RandomizationConfig().push, enabled=False),
                                            camera=dataclasses.replace(RandomizationConfig().camera, enabled=True,
                                                                       **jitter))
        cfg = dataclasses.replace(cfg, randomize=True, randomization=randomization)
    return cls(cfg, "cpu", "cpu", seed=0)


@pytest.fixture(scope="module")
def cam():
    task = camera_task()
    yield task
    task.close()


def geom_id(task, name: str) -> int:
    return task.mj_model.geom(name).id


def pose(task, cart: list[float], pole: list[float]) -> None:
    """Put every world at rest at the given cart positions (m) and pole angles (rad) and render."""
    task.dof_pos.copy_(torch.tensor([cart, pole]).T)
    task.dof_vel.zero_()
    task.cameras.render()


def test_tensors_have_the_configured_shapes_and_dtypes(cam):
    obs = cam.reset()["obs"]
    images = cam.cameras.images["front"]
    assert images["rgb"].shape == (N, 3, SIZE, SIZE) and images["rgb"].dtype == torch.uint8
    assert images["depth"].shape == (N, 1, SIZE, SIZE) and images["depth"].dtype == torch.float32
    assert images["segmentation"].shape == (N, 1, SIZE, SIZE) and images["segmentation"].dtype == torch.int32
    assert set(obs) == {"front", "state"}  # one modality of camera front goes to the policy: keyed by its name
    assert obs["front"].shape == (N, 6, SIZE, SIZE) and obs["front"].dtype == torch.uint8  # two stacked frames
    assert obs["state"].shape == (N, 2)
    assert obs["front"].data_ptr() == cam.cameras.observation("front", "rgb").data_ptr()  # no copy
    spaces = cam.observation_space.spaces
    assert spaces["front"].shape == (6, SIZE, SIZE) and spaces["front"].dtype == np.uint8
    assert spaces["state"].shape == (2,)
    obs, *_ = cam.step(torch.zeros(N, 1))
    assert set(obs["obs"]) == {"front", "state"}


def test_images_follow_the_pole(cam):
    pose(cam, [0.0, 0.0, 0.0, 1.5], [0.0, 0.6, -0.6, 0.0])
    images = cam.cameras.images["front"]
    rgb, depth, seg = images["rgb"], images["depth"][:, 0], images["segmentation"][:, 0]
    pole = seg == geom_id(cam, POLE)
    cart = seg == geom_id(cam, CART)
    assert all(pole[w].any() and cart[w].any() for w in range(N))
    assert not torch.equal(pole[0], pole[1]) and not torch.equal(pole[1], pole[2])  # the pole moved
    assert torch.equal(cart[0], cart[1]) and torch.equal(cart[0], cart[2])  # the cart did not
    assert not torch.equal(cart[0], cart[3])  # until it does
    assert not torch.equal(rgb[0], rgb[1])
    # A leaning pole is drawn on the side it leans to: positive hinge angles tip it towards +x (right).
    columns = torch.arange(SIZE)
    centre = [float(columns[pole[w].any(0)].float().mean()) for w in range(3)]
    assert centre[1] > centre[0] > centre[2]
    assert (depth[pole] > 5.0).all() and (depth[pole] < 7.0).all()  # metres from a camera 6 m away
    assert (depth[seg < 0] == 0).all()  # nothing hit: 0
    assert (seg[seg >= 0] < cam.mj_model.ngeom).all()


def test_frame_stack_holds_the_previous_image_and_restarts_on_reset(cam):
    cam.reset()
    first = cam.cameras.images["front"]["rgb"].clone()
    stack = cam.cameras.observation("front", "rgb")
    assert torch.equal(stack[:, :3], first) and torch.equal(stack[:, 3:], first)  # a reset fills the stack
    cam.step(torch.ones(N, 1))
    assert torch.equal(stack[:, :3], first)  # oldest first
    assert torch.equal(stack[:, 3:], cam.cameras.images["front"]["rgb"])
    assert not torch.equal(stack[:, 3:], first)


def test_eager_and_captured_stepping_give_the_same_images(cam):
    eager = camera_task(use_graph=False)  # Warp launches one by one: physics and rendering
    try:
        actions = torch.linspace(-1, 1, N).unsqueeze(-1)
        for task in (cam, eager):
            task.generator.manual_seed(7)
            task.reset()
            for _ in range(6):
                task.step(actions)
        assert cam.cameras._render.graph is not None and eager.cameras._render.graph is None
        for modality in ("rgb", "depth", "segmentation"):
            assert torch.equal(cam.cameras.images["front"][modality], eager.cameras.images["front"][modality])
    finally:
        eager.close()


def test_step_with_cameras_makes_no_host_sync(cam):
    cam.reset()
    cam.progress_buf[0] = cam.max_episode_length - 1  # a reset inside the guarded steps
    with host_syncs_forbidden():
        for _ in range(2):
            cam.step(torch.zeros(N, 1))


def test_randomized_cameras_differ_per_world(cam):
    jittered = camera_task(randomize=True, camera_jitter={"position": {"range": [-0.3, 0.3], "operation": "additive"},
                                                          "fovy": {"range": [-10.0, 10.0], "operation": "additive"}})
    try:
        assert not jittered.cameras.rc.use_precomputed_rays  # per-world field of view: rays computed per world
        jittered.reset()
        fovy = jittered.sim.model_field("cam_fovy")[:, 0]
        assert fovy.shape == (N,) and len(set(fovy.tolist())) == N and (abs(fovy - 58.0) <= 10.0).all()
        for task in (cam, jittered):
            pose(task, [0.0] * N, [0.2] * N)  # every world in the same state
        plain = cam.cameras.images["front"]["rgb"]
        assert all(torch.equal(plain[0], plain[w]) for w in range(N))  # without jitter: identical images
        rgb = jittered.cameras.images["front"]["rgb"]
        assert all(not torch.equal(rgb[0], rgb[w]) for w in range(1, N))
        scalars = jittered.pop_log_scalars()
        assert -10.0 <= scalars["randomization/camera_fovy_min"] <= scalars["randomization/camera_fovy_max"] <= 10.0
        before = fovy.clone()
        mask = torch.tensor([True, False, False, False])
        jittered.reset_envs(mask)  # redrawn on that world's reset only
        assert fovy[0] != before[0] and torch.equal(fovy[1:], before[1:])
    finally:
        jittered.close()


def cfg_error(**camera) -> str:
    cls = task_class("CartpoleCamera")
    with pytest.raises(ConfigError) as info:
        name = camera.get("name", "front")
        env = {"numEnvs": 2, "cameras": [dict(CAMERA, **camera)], "observations": [f"{name}/rgb"]}
        cfg = merge_into_schema(cls.config_class, {"env": env}, "task", "test")
        cls(cfg, "cpu", "cpu", seed=0).close()
    message = str(info.value)
    assert "\n" not in message
    return message


def test_bad_camera_configs_give_one_line_errors():
    assert cfg_error(name="back") == ("task.env.cameras[0].name: the CartpoleCamera model has no camera named "
                                      "'back'; its cameras: front")
    assert cfg_error(width=0) == ("task.env.cameras[0] (front).width=0 is not allowed: it must be a positive "
                                  "integer (test)")  # (the file the task's values came from)
    assert cfg_error(height=-8).startswith("task.env.cameras[0] (front).height=-8 is not allowed")
    assert cfg_error(modalities=["rgb", "normals"]) == ("task.env.cameras[0] (front).modalities: 'normals' is not "
                                                        "supported; allowed: rgb, depth, segmentation (test)")
    assert cfg_error(dtype="float16").startswith("task.env.cameras[0] (front).dtype='float16' is not allowed")
    cls = task_class("CartpoleCamera")
    with pytest.raises(ConfigError, match=r"'front/depth': camera 'front' renders rgb, not 'depth'"):
        merge_into_schema(cls.config_class, {"env": {"cameras": [{"name": "front"}],
                                                     "observations": ["front/depth"]}}, "task", "test")
    with pytest.raises(ConfigError, match=r"'side/rgb' is not a configured camera output; allowed: state, front/rgb"):
        merge_into_schema(cls.config_class, {"env": {"observations": ["side/rgb"]}}, "task", "test")


def test_dict_network_builds_from_rl_games_parts_and_normalizes_the_state(cam):
    network = model_builder.NetworkBuilder().load({
        "name": "actor_critic_dict", "separate": False,
        "space": {"continuous": {"mu_activation": "None", "sigma_activation": "None", "mu_init": {"name": "default"},
                                 "sigma_init": {"name": "const_initializer", "val": 0}, "fixed_sigma": True}},
        "cnn": {"type": "conv2d", "activation": "relu", "initializer": {"name": "default"},
                "convs": [{"filters": 8, "kernel_size": 5, "strides": 2, "padding": 0}]},
        "mlp": {"units": [16], "activation": "elu", "initializer": {"name": "default"}},
    })
    shapes = {key: space.shape for key, space in cam.observation_space.spaces.items()}
    net = network.build("test", input_shape=shapes, actions_num=1, value_size=1)
    assert isinstance(net.encoders["front"][0], torch.nn.Conv2d) and "state" in net.vector_norms
    obs = cam.reset()["obs"]
    mu, sigma, value, _ = net({"obs": {"front": obs["front"].float() / 255, "state": obs["state"]}})
    assert mu.shape == (N, 1) and value.shape == (N, 1) and torch.isfinite(mu).all()


def test_train_configs_that_cannot_take_the_observations_are_refused(cam):
    from isaacgym_envs.job import check_observation_network

    def train(**config):
        network = {"name": config.pop("network", "actor_critic_dict")}
        return {"params": {"network": network, "config": {"normalize_input": False, **config}}}

    check_observation_network(cam, train())
    with pytest.raises(ConfigError, match=r"returns dict observations \(front, state\); set "
                                          r"train.params.network.name=actor_critic_dict"):
        check_observation_network(cam, train(network="actor_critic"))
    with pytest.raises(ConfigError, match=r"normalize_input=true does not work with dict observations"):
        check_observation_network(cam, train(normalize_input=True))


def test_grid_tiles_worlds_row_major():
    assert grid_shape(1) == (1, 1, 480, 640) and grid_shape(4) == (2, 2, 240, 320)
    rows, cols, h, w = grid_shape(3)
    frames = np.stack([np.full((h, w, 3), k + 1, np.uint8) for k in range(3)])
    grid = tile(frames, rows, cols)
    assert grid.shape == (2 * h, 2 * w, 3)
    assert grid[0, 0, 0] == 1 and grid[0, w, 0] == 2 and grid[h, 0, 0] == 3 and grid[h, w, 0] == 0
    assert torch.equal(tile(torch.from_numpy(frames), rows, cols), torch.from_numpy(grid))


def test_hidden_egl_counts_as_no_gl(monkeypatch):
    monkeypatch.setenv("MUJOCO_GL", "egl")
    monkeypatch.setenv("__EGL_VENDOR_LIBRARY_FILENAMES", "/nonexistent/egl_vendor.json")  # no EGL driver found
    backend, why = available_gl_backend()
    assert backend is None and why.startswith("MUJOCO_GL=egl: ")
    monkeypatch.setenv("MUJOCO_GL", "disable")
    assert available_gl_backend() == (None, "MUJOCO_GL=disable switches MuJoCo's OpenGL off")


def test_cartpole_camera_trains_from_pixels_and_records_grid_video_without_gl(tmp_path, monkeypatch):
    monkeypatch.setenv("MUJOCO_GL", "disable")  # MuJoCo's own switch: no OpenGL context can be made
    run_dir = tmp_path / "run"
    proc = run_train("task=CartpoleCamera", "num_envs=8", "max_iterations=2", f"task.env.cameras.0.width={SIZE}",
                     f"task.env.cameras.0.height={SIZE}", "train.params.config.horizon_length=16",
                     "train.params.config.save_best_after=1", "capture_video=True", "capture_video_freq=16",
                     "capture_video_len=5", "capture_video_grid=4", f"hydra.run.dir={run_dir}", timeout=600)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    assert "cameras: MuJoCo Warp batched ray tracer on cpu (8 worlds; front 32x32 rgb)" in proc.stdout
    assert "video: no offscreen OpenGL here (MUJOCO_GL=disable switches MuJoCo's OpenGL off)" in proc.stdout
    assert glob.glob(str(run_dir / "nn" / "*.pth"))
    videos = sorted(glob.glob(str(run_dir / "videos" / "rl-video-step-*.mp4")))
    assert [os.path.basename(v) for v in videos] == ["rl-video-step-0.mp4", "rl-video-step-16.mp4"]
    reader = imageio.get_reader(videos[0])
    try:
        frames = np.stack([frame for frame in reader])  # (len() is inf for ffmpeg readers: no list())
    finally:
        reader.close()
    assert frames.shape == (5, 480, 640, 3)
    h, w = 240, 320  # four worlds, 2 x 2 tiles
    tiles = [frames[0, r * h:(r + 1) * h, c * w:(c + 1) * w].astype(int) for r in range(2) for c in range(2)]
    assert all(t.max() > 100 for t in tiles)  # each tile shows a world (the cart and pole are bright)


def test_render_benchmark_writes_its_json(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "benchmarks", "cameras", "tasks=Cartpole", "num_envs=4",
                           "size=8", "steps=2", "skip=step,video", "device=cpu", f"out={tmp_path}"],
                          cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-3000:]
    (path,) = tmp_path.glob("render_throughput_*.json")
    (row,) = json.loads(path.read_text())["render"]
    assert row["num_envs"] == 4 and row["physics_step_ms"] > 0
    assert row["rgb_frames_per_s"] > 0 and row["depth_frames_per_s"] > 0
