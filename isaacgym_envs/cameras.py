"""Camera sensors: MJCF cameras rendered for every world at once by MuJoCo Warp's batched ray tracer.

`CameraSensors` owns one `mjw.create_render_context` for the task's cameras (`task.env.cameras`) and renders after
each control step, once the resets of that step are written, so an image always shows the state the observations
describe. `render()` is a fixed sequence of Warp launches on the simulation's device:

    mjw.kinematics (+ com_pos when a camera or light tracks a centre of mass) -> mjw.camlight   poses of this state
    mjw.refit_bvh -> mjw.render                                                                  the ray tracer
    one unpack kernel per (camera, modality)                                   into (N, C, H, W) torch tensors

No OpenGL, EGL or display is involved, and the output never leaves the device. The sequence is captured: inside
torch's CUDA graph of the step when that is being captured (`VecTask`), else in its own Warp graph (CUDA and CPU).

Per-world appearance (`task.randomization.visual`, randomization/visual.py) is held in the Model the ray tracer reads
(`render_model`: the simulation's on MuJoCo Warp, the mirror's on MuJoCo C), which it reads as field[world % batch]:
`geom_rgba` (colours), `light_diffuse` / `light_ambient` / `light_specular` (intensity), `light_dir` / `light_dir0`
and `light_pos` / `light_pos0` / `light_poscom0` (poses, through camlight) and `mat_texid` (textures). The headlight
and the background colour are compiled into the render kernel: shared by every world.

The batched renderer runs on Warp's CPU device too (checked with mujoco_warp 4.0.0 / warp 1.20.1 on a 2-core CPU:
8 worlds x 32x32 RGB+depth of Cartpole in ~0.8 ms, the render kernel's first compile ~4 s, cached afterwards), so
CPU-only machines and CI use the same path as GPUs: there is no separate CPU renderer.
"""

from __future__ import annotations

from dataclasses import dataclass

import gymnasium
import mujoco
import numpy as np
import torch
import warp as wp

from isaacgym_envs.config import CAMERA_CHANNELS, CameraConfig
from isaacgym_envs.sim import BufferSizes, Simulation
from isaacgym_envs.sim.base import check_model_worlds_fit
from isaacgym_envs.sim.warp import GraphedLaunches, WarpSimulation, array_bytes, mjw
from isaacgym_envs.utils.errors import ConfigError
from isaacgym_envs.utils.model_names import model_name, object_id

RENDERER_NAME = "MuJoCo Warp batched ray tracer"


@wp.kernel(enable_backward=False)
def _unpack_rgb_uint8(packed: wp.array2d[wp.uint32], adr: int, width: int, out: wp.array4d[wp.uint8]):
    world, pixel = wp.tid()
    value = packed[world, adr + pixel]
    y = pixel // width
    x = pixel - y * width
    out[world, 0, y, x] = wp.uint8((value >> wp.uint32(16)) & wp.uint32(0xFF))
    out[world, 1, y, x] = wp.uint8((value >> wp.uint32(8)) & wp.uint32(0xFF))
    out[world, 2, y, x] = wp.uint8(value & wp.uint32(0xFF))


@wp.kernel(enable_backward=False)
def _unpack_rgb_float(packed: wp.array2d[wp.uint32], adr: int, width: int, out: wp.array4d[wp.float32]):
    world, pixel = wp.tid()
    value = packed[world, adr + pixel]
    y = pixel // width
    x = pixel - y * width
    scale = float(1.0 / 255.0)
    out[world, 0, y, x] = float((value >> wp.uint32(16)) & wp.uint32(0xFF)) * scale
    out[world, 1, y, x] = float((value >> wp.uint32(8)) & wp.uint32(0xFF)) * scale
    out[world, 2, y, x] = float(value & wp.uint32(0xFF)) * scale


@wp.kernel(enable_backward=False)
def _unpack_depth(depth: wp.array2d[wp.float32], adr: int, width: int, out: wp.array4d[wp.float32]):
    world, pixel = wp.tid()
    y = pixel // width
    out[world, 0, y, pixel - y * width] = depth[world, adr + pixel]


@wp.kernel(enable_backward=False)
def _unpack_segmentation(seg: wp.array2d[wp.vec2i], adr: int, width: int, out: wp.array4d[wp.int32]):
    world, pixel = wp.tid()
    y = pixel // width
    out[world, 0, y, pixel - y * width] = seg[world, adr + pixel][0]


def _needs_subtree_com(mj_model: mujoco.MjModel) -> bool:
    """Whether camlight reads subtree_com (a camera or light in trackcom / targetbodycom mode)."""
    com_modes = (int(mujoco.mjtCamLight.mjCAMLIGHT_TRACKCOM), int(mujoco.mjtCamLight.mjCAMLIGHT_TARGETBODYCOM))
    return bool(np.isin(mj_model.cam_mode, com_modes).any() or np.isin(mj_model.light_mode, com_modes).any())


@dataclass
class _Output:
    camera: str
    modality: str
    kernel: object
    source: object  # the render context's buffer it unpacks
    adr: int
    width: int
    height: int
    tensor: torch.Tensor  # (N, C, H, W) what the task reads
    view: wp.array  # Warp view of `tensor`


def images_bytes_per_world(mj_model: mujoco.MjModel, cameras: list[CameraConfig], context: dict, device) -> int:
    """Bytes one more world's images cost: the ray tracer's buffers (`mjw.create_render_context` at 1 and 2 worlds on
    the simulation's device, a few ms; Warp's CPU compiler may be absent on a GPU host) and the torch images and
    frame stacks `CameraSensors` keeps."""
    with wp.ScopedDevice(device):
        one, two = (array_bytes(mjw.create_render_context(mj_model, nworld=n, **context), set()) for n in (1, 2))
    return two - one + sum(cam.tensor_bytes() for cam in cameras)


class CameraSensors:
    """The images of `cameras` for every world of `sim`: `images[camera][modality]`, (N, C, H, W) device tensors.

    `observation(camera, modality)` is the image the policy sees: the image itself, or with `frames > 1` the last
    `frames` images stacked along channels (oldest first; a reset world's stack is filled with its first image).
    """

    def __init__(self, sim: Simulation, cameras: list[CameraConfig], *, task_name: str,
                 per_world_fovy: bool = False, use_graph: bool = True,
                 batch_sizes: dict[str, int] | None = None) -> None:
        """`batch_sizes`: the render-only Model fields held per world (visual randomization: colours, lights,
        textures; `randomization.render_batch_sizes`). On physics=warp the simulation's model must hold them."""
        mj_model = sim.mj_model
        self.sim = sim
        # On MuJoCo C the ray tracer runs on Warp's CPU device over a MuJoCo Warp copy of the worlds (never stepped:
        # `render` copies qpos and the mocap poses into it first); the render-only per-world fields live there.
        self._mirror = None if sim.engine == "warp" else WarpSimulation(
            mj_model, sim.num_worlds, "cpu", 1, buffer_sizes=BufferSizes(nconmax=1, njmax=1), use_graph=use_graph,
            batch_sizes=batch_sizes)
        self._warp: WarpSimulation = self._mirror or sim
        for name in batch_sizes or {}:
            if self.model_field(name).shape[0] != sim.num_worlds:
                raise ConfigError(f"the render model's {name} is not batched per world; allowed: a simulation "
                                  f"built with it in batch_sizes")
        self.configs = {cam.name: cam for cam in cameras}
        self.ids = [object_id(mj_model, "camera", cam.name, f"task.env.cameras[{i}].name", task_name)
                    for i, cam in enumerate(cameras)]
        self._render = GraphedLaunches(self._warp, self._launch, use_graph)
        self._needs_com = _needs_subtree_com(mj_model)
        n = sim.num_worlds
        # Rays are precomputed from the model's field of view unless it varies per world (randomized cameras).
        context = dict(cam_res=[(cam.width, cam.height) for cam in cameras],
                       render_rgb=["rgb" in cam.modalities for cam in cameras],
                       render_depth=["depth" in cam.modalities for cam in cameras],
                       render_seg=["segmentation" in cam.modalities for cam in cameras],
                       cam_active=self.ids, use_precomputed_rays=not per_world_fovy, use_shadows=False)
        simulated = sim.bytes_per_world + (self._mirror.bytes_per_world if self._mirror else 0)
        images = images_bytes_per_world(mj_model, cameras, context, self._warp.wp_device)
        check_model_worlds_fit(n, simulated + images, sim.torch_device,
                         f"the {model_name(mj_model)} model with its cameras", "its simulation arrays and images",
                         held=n * simulated)
        with wp.ScopedDevice(self._warp.wp_device):
            self.rc = mjw.create_render_context(mj_model, nworld=n, **context)
        rc = self.rc
        adr = {"rgb": rc.rgb_adr.numpy(), "depth": rc.depth_adr.numpy(), "segmentation": rc.seg_adr.numpy()}
        source = {"rgb": self.rc.rgb_data, "depth": self.rc.depth_data, "segmentation": self.rc.seg_data}
        dev = sim.torch_device
        self.images: dict[str, dict[str, torch.Tensor]] = {}
        self._outputs: list[_Output] = []
        self._stacks: dict[tuple[str, str], torch.Tensor] = {}
        for index, cam in enumerate(cameras):
            self.images[cam.name] = {}
            for modality in cam.modalities:
                shape = (n, CAMERA_CHANNELS[modality], cam.height, cam.width)
                if modality == "rgb":
                    dtype = torch.uint8 if cam.dtype == "uint8" else torch.float32
                    kernel = _unpack_rgb_uint8 if cam.dtype == "uint8" else _unpack_rgb_float
                elif modality == "depth":
                    dtype, kernel = torch.float32, _unpack_depth
                else:
                    dtype, kernel = torch.int32, _unpack_segmentation
                tensor = torch.zeros(shape, dtype=dtype, device=dev)
                self.images[cam.name][modality] = tensor
                self._outputs.append(_Output(cam.name, modality, kernel, source[modality], int(adr[modality][index]),
                                             cam.width, cam.height, tensor, wp.from_torch(tensor)))
                if cam.frames > 1 and modality != "segmentation":
                    self._stacks[(cam.name, modality)] = torch.zeros(
                        (n, cam.frames * shape[1], cam.height, cam.width), dtype=dtype, device=dev)
        self.description = (f"{RENDERER_NAME} on {self._warp.wp_device} ({n} worlds; "
                            + ", ".join(f"{c.name} {c.width}x{c.height} {'+'.join(c.modalities)}" for c in cameras)
                            + ")")

    @property
    def render_model(self):
        """The MuJoCo Warp Model the ray tracer reads (the simulation's on physics=warp, else the mirror's)."""
        return self._warp.model

    def model_field(self, name: str) -> torch.Tensor:
        """Zero-copy torch view (batch, ...) of a field of `render_model`, e.g. the per-world geom_rgba that visual
        randomization writes in place."""
        return self._warp.model_field(name)

    # -- rendering -----------------------------------------------------------------------------------------------
    def _launch(self) -> None:
        m, d, rc = self._warp.model, self._warp.data, self.rc
        mjw.kinematics(m, d)  # the state after the step and its resets (mjw.step leaves the pre-integration poses)
        if self._needs_com:
            mjw.com_pos(m, d)
        mjw.camlight(m, d)
        mjw.refit_bvh(m, d, rc)
        mjw.render(m, d, rc)
        for out in self._outputs:
            wp.launch(out.kernel, dim=(d.nworld, out.width * out.height), inputs=[out.source, out.adr, out.width],
                      outputs=[out.view])

    def render(self) -> None:
        """Render every camera of every world into `images` (no host sync)."""
        if self._mirror is not None:
            for mine, theirs in ((self._mirror.qpos, self.sim.qpos), (self._mirror.mocap_pos, self.sim.mocap_pos),
                                 (self._mirror.mocap_quat, self.sim.mocap_quat)):
                mine.copy_(theirs)
        self._render()

    def update_stacks(self, reset_mask: torch.Tensor) -> None:
        """Push this step's images into the frame stacks; worlds in `reset_mask` (N,) restart theirs."""
        for (name, modality), stack in self._stacks.items():
            frame = self.images[name][modality]
            n, c, h, w = frame.shape
            history = stack.view(n, self.configs[name].frames, c, h, w)  # (N, frames, C, H, W), oldest first
            history[:, :-1] = history[:, 1:].clone()
            history[:, -1] = frame
            # Not cat / repeat / where(out=): on the CPU those took 25x longer on uint8 images (64 worlds, 32x32).
            history.copy_(torch.where(reset_mask.view(-1, 1, 1, 1, 1), frame.unsqueeze(1), history))

    # -- what the policy sees ------------------------------------------------------------------------------------
    def observation(self, camera: str, modality: str) -> torch.Tensor:
        return self._stacks.get((camera, modality), self.images[camera][modality])

    def observation_space(self, camera: str, modality: str) -> gymnasium.spaces.Box:
        image = self.observation(camera, modality)
        shape = tuple(image.shape[1:])
        if image.dtype == torch.uint8:
            return gymnasium.spaces.Box(0, 255, shape, np.uint8)
        high = 1.0 if modality == "rgb" else np.inf
        return gymnasium.spaces.Box(0.0, high, shape, np.float32)

    def close(self) -> None:
        self._render.release()
        self._outputs = []
        self.images = {}
        self._stacks = {}
        self.rc = None
        if self._mirror is not None:
            self._mirror.close()
            self._mirror = None


def observation_key(entry: str, observations: list[str]) -> str:
    """The obs-dict key of a `task.env.observations` entry: "state", the camera's name, or <camera>_<modality> when
    that camera gives the policy several modalities."""
    if entry == "state":
        return "state"
    name, _, modality = entry.partition("/")
    same_camera = [e for e in observations if e.partition("/")[0] == name]
    return name if len(same_camera) == 1 else f"{name}_{modality}"
