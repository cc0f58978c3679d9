"""Seeing the worlds: MP4 clips (`capture_video=True`, also in playback) and MuJoCo's viewer (`headless=False`;
`viewer=web`: MuJoCo Studio in a browser, isaacgym_envs/viewer_web.py).

Clips come from one of two renderers (`capture_video_renderer`):
- gl: MuJoCo's OpenGL renderer. World 0's (or each grid world's) qpos/qvel are copied into a host `mujoco.MjData`,
  `mj_forward` runs and the scene is drawn offscreen through EGL or OSMesa.
- batched: MuJoCo Warp's batched ray tracer on the simulation's device (CUDA or Warp's CPU device), no OpenGL at
  all: the grid worlds' qpos are copied on the device into a small MuJoCo Warp `Data` of K worlds, their poses
  recomputed and rendered through an MJCF camera; only the finished frame comes to the host.
- auto (default): gl when an offscreen GL context works here, else batched; the choice is printed once.
Either way that work happens only while a clip records, never in a plain training step.
`capture_video_grid=K` tiles worlds 0..K-1 into each frame.

Offscreen OpenGL: MuJoCo binds its GL backend from `MUJOCO_GL` when it is first imported. If the user set it, that
is used. Otherwise `select_gl_backend` picks EGL (NVIDIA's driver on GPU machines, Mesa's software rasteriser on
CPU-only ones; Debian packages libegl1, libegl-mesa0, libgl1-mesa-dri) and falls back to OSMesa (libosmesa6), each
tried once in a child process so a missing library can't leave this process with a half-loaded GL.
"""

from __future__ import annotations

import logging
import math
import os
import subprocess
import sys
from collections.abc import Callable
from typing import Any

import mujoco
import numpy as np
import torch

from isaacgym_envs.utils.model_names import object_id

# Frame size: MuJoCo's default offscreen buffer (640x480); both sides are multiples of 16, so ffmpeg needn't resize.
VIDEO_WIDTH = 640
VIDEO_HEIGHT = 480
NO_DISPLAY_NOTE = "note: no display available for the viewer; running headless"

_PROBE = """
import mujoco
m = mujoco.MjModel.from_xml_string('<mujoco><worldbody><geom type="sphere" size="1"/></worldbody></mujoco>')
r = mujoco.Renderer(m, 16, 16)
r.update_scene(mujoco.MjData(m))
r.render()
"""
_selected_backend: str | None = None


class RenderError(RuntimeError):
    """Offscreen rendering is not possible on this machine (the message says what to install)."""


def _probe(backend: str) -> str:
    """'' if a child process can render with `backend`, else the last line of its error."""
    env = dict(os.environ, MUJOCO_GL=backend)
    env.pop("PYOPENGL_PLATFORM", None)
    try:
        proc = subprocess.run([sys.executable, "-c", _PROBE], env=env, capture_output=True, text=True, timeout=120)
    except subprocess.TimeoutExpired:
        return "timed out"
    if proc.returncode == 0:
        return ""
    lines = [line for line in proc.stderr.strip().splitlines() if line.strip()]
    return lines[-1] if lines else f"exit code {proc.returncode}"


def _bind_backend(backend: str) -> None:
    """Make `mujoco.Renderer` use `backend`, as if MUJOCO_GL had been set before mujoco was imported."""
    from mujoco.rendering.classic import gl_context

    logging.getLogger("OpenGL.acceleratesupport").setLevel(logging.WARNING)  # an INFO line under Hydra's logging
    if backend == "egl":
        os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
        from mujoco.egl import GLContext
    elif backend == "osmesa":
        os.environ.setdefault("PYOPENGL_PLATFORM", "osmesa")
        from mujoco.osmesa import GLContext
    else:
        from mujoco.glfw import GLContext
    gl_context.GLContext = GLContext  # the attribute `mujoco.Renderer` reads when it creates its context
    os.environ["MUJOCO_GL"] = backend  # child processes (and a later mujoco import) agree


def select_gl_backend() -> str:
    """The offscreen GL backend for this process ('egl', 'osmesa' or the user's MUJOCO_GL); chosen once."""
    global _selected_backend
    if _selected_backend is not None:
        return _selected_backend
    requested = os.environ.get("MUJOCO_GL", "").strip().lower()
    if requested:  # mujoco bound it at import already
        _selected_backend = requested
        return requested
    if sys.platform != "linux":
        _selected_backend = "glfw"
        return _selected_backend
    errors = {}
    for backend in ("egl", "osmesa"):
        errors[backend] = _probe(backend)
        if not errors[backend]:
            _bind_backend(backend)
            _selected_backend = backend
            return backend
    details = "; ".join(f"{name}: {error}" for name, error in errors.items())
    raise RenderError(
        "offscreen rendering needs EGL or OSMesa (Debian/Ubuntu: apt-get install libegl1 libegl-mesa0 "
        f"libgl1-mesa-dri, or libosmesa6 with MUJOCO_GL=osmesa); {details}"
    )


GL_OFF_VALUES = ("disable", "disabled", "off", "false", "0")  # MUJOCO_GL values that switch MuJoCo's GL off


def available_gl_backend() -> tuple[str | None, str]:
    """(backend, '') if offscreen OpenGL works in this process, else (None, why not); never raises.

    Unlike `select_gl_backend`, a MUJOCO_GL the user set is probed too (in a child process), since mujoco bound
    it at import whether or not its libraries load here.
    """
    requested = os.environ.get("MUJOCO_GL", "").strip().lower()
    if requested in GL_OFF_VALUES:
        return None, f"MUJOCO_GL={requested} switches MuJoCo's OpenGL off"
    if requested:
        error = _probe(requested)
        return (requested, "") if not error else (None, f"MUJOCO_GL={requested}: {error}")
    try:
        return select_gl_backend(), ""
    except RenderError as error:
        return None, str(error).split("; ", 1)[-1]


def grid_shape(worlds: int, width: int = VIDEO_WIDTH, height: int = VIDEO_HEIGHT) -> tuple[int, int, int, int]:
    """(rows, cols, tile height, tile width) of a grid of `worlds` tiles filling about width x height; tile sides
    are multiples of 16 (so the MP4 encoder never resizes)."""
    cols = math.ceil(math.sqrt(worlds))
    rows = math.ceil(worlds / cols)
    return rows, cols, max(16, height // rows // 16 * 16), max(16, width // cols // 16 * 16)


def tile(frames: np.ndarray | torch.Tensor, rows: int, cols: int) -> np.ndarray | torch.Tensor:
    """(K, H, W, 3) frames -> one (rows * H, cols * W, 3) image, row-major, unused tiles black."""
    k, h, w, c = frames.shape
    pad = rows * cols - k
    if pad:
        blank = frames[:1] * 0
        frames = np.concatenate([frames] + [blank] * pad) if isinstance(frames, np.ndarray) else \
            torch.cat([frames, blank.expand(pad, h, w, c)])
    grid = frames.reshape(rows, cols, h, w, c).transpose(1, 2) if isinstance(frames, torch.Tensor) else \
        frames.reshape(rows, cols, h, w, c).swapaxes(1, 2)
    return grid.reshape(rows * h, cols * w, c)


def default_camera(mj_model: mujoco.MjModel) -> mujoco.MjvCamera:
    """MuJoCo's free camera framing the model; it follows the first free-joint body (a walking robot) if any."""
    camera = mujoco.MjvCamera()
    mujoco.mjv_defaultFreeCamera(mj_model, camera)
    free = np.flatnonzero(mj_model.jnt_type == mujoco.mjtJoint.mjJNT_FREE)
    if free.size:
        camera.type = mujoco.mjtCamera.mjCAMERA_TRACKING
        camera.trackbodyid = int(mj_model.jnt_bodyid[free[0]])
        camera.distance = max(3.0, 2.0 * float(mj_model.stat.extent))
        camera.elevation = -20.0
        camera.azimuth = 90.0
    return camera


class WorldMirror:
    """A host `MjData` that mirrors one world of the task's batched simulation (a host sync per `pull`)."""

    def __init__(self, task: Any, world: int = 0) -> None:
        self.task = task
        self.world = world
        self.mj_model: mujoco.MjModel = task.mj_model
        self.data = mujoco.MjData(self.mj_model)

    def pull(self) -> mujoco.MjData:
        sim = self.task.sim
        self.data.qpos[:] = sim.qpos[self.world].detach().cpu().numpy()
        self.data.qvel[:] = sim.qvel[self.world].detach().cpu().numpy()
        mujoco.mj_forward(self.mj_model, self.data)
        return self.data


def add_arrows(scene: mujoco.MjvScene, arrows: Callable[[int], list] | None, world: int) -> None:
    """The task's arrows (`task.render_arrows(world)` -> [(start, end, rgba)], m, world frame; e.g. a legged task's
    commanded velocity) drawn into a GL frame's scene."""
    for start, end, rgba in arrows(world) if arrows is not None else []:
        if scene.ngeom < scene.maxgeom:
            geom = scene.geoms[scene.ngeom]
            mujoco.mjv_initGeom(geom, mujoco.mjtGeom.mjGEOM_ARROW, np.zeros(3), np.zeros(3), np.zeros(9),
                                np.asarray(rgba, dtype=np.float32))
            mujoco.mjv_connector(geom, mujoco.mjtGeom.mjGEOM_ARROW, 0.02, np.asarray(start, float),
                                 np.asarray(end, float))
            scene.ngeom += 1


class FrameRenderer:
    """Renders worlds 0..grid-1 of a task to one (H, W, 3) uint8 frame with MuJoCo's offscreen OpenGL renderer."""

    description = "OpenGL"

    def __init__(self, task: Any, width: int = VIDEO_WIDTH, height: int = VIDEO_HEIGHT, grid: int = 1,
                 camera: str = "") -> None:
        backend = select_gl_backend()
        worlds = max(1, min(grid, task.num_envs))
        self.mirrors = [WorldMirror(task, world) for world in range(worlds)]
        model = self.mirrors[0].mj_model
        self.rows, self.cols, tile_h, tile_w = grid_shape(worlds, width, height) if worlds > 1 else \
            (1, 1, height, width)
        tile_w = min(tile_w, model.vis.global_.offwidth)
        tile_h = min(tile_h, model.vis.global_.offheight)
        self.renderer = mujoco.Renderer(model, height=tile_h, width=tile_w)
        if camera:
            object_id(model, "camera", camera, "capture_video_camera", task.cfg.name, RenderError)
        self.camera: Any = camera or default_camera(model)
        self.description = f"OpenGL ({backend}), {'camera ' + camera if camera else 'the free camera'}"

    def render(self) -> np.ndarray:
        frames = []
        for mirror in self.mirrors:
            self.renderer.update_scene(mirror.pull(), camera=self.camera)
            add_arrows(self.renderer.scene, getattr(mirror.task, "render_arrows", None), mirror.world)
            frames.append(self.renderer.render())
        return frames[0] if len(frames) == 1 else tile(np.stack(frames), self.rows, self.cols)

    def close(self) -> None:
        self.renderer.close()


class BatchedFrameRenderer:
    """Renders worlds 0..grid-1 of a task to one (H, W, 3) uint8 frame with MuJoCo Warp's batched ray tracer, on
    the simulation's device (no OpenGL); on MuJoCo C, on Warp's CPU device from the C state (its own copy of the
    model). Needs an MJCF camera: `camera`, or the model's first one."""

    def __init__(self, task: Any, width: int = VIDEO_WIDTH, height: int = VIDEO_HEIGHT, grid: int = 1,
                 camera: str = "") -> None:
        import warp as wp

        from isaacgym_envs.cameras import RENDERER_NAME, _needs_subtree_com, _unpack_rgb_uint8
        from isaacgym_envs.sim.warp import mjw

        self.task, sim, model = task, task.sim, task.mj_model
        if model.ncam == 0:
            raise RenderError(f"the batched renderer draws through an MJCF camera and the {task.cfg.name} model "
                              f"has none; add a <camera name=...> to its MJCF, or use capture_video_renderer=gl")
        cam = object_id(model, "camera", camera, "capture_video_camera", task.cfg.name, RenderError) if camera else 0
        name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_CAMERA, cam) or f"#{cam}"
        self.worlds = max(1, min(grid, task.num_envs))
        self.rows, self.cols, self.tile_h, self.tile_w = grid_shape(self.worlds, width, height) \
            if self.worlds > 1 else (1, 1, height, width)
        self.wp, self.mjw, self._unpack = wp, mjw, _unpack_rgb_uint8
        self._needs_com = _needs_subtree_com(model)
        self.wp_device = sim.wp_device if sim.engine == "warp" else wp.get_device("cpu")
        # The task's render model, whose per-world fields (camera jitter, visual randomization) MuJoCo Warp reads as
        # field[world % batch]: clip world k < K gets world k's colours, lights and camera. On MuJoCo C a camera
        # task's is its cameras' Warp mirror; a task without cameras gets a shared copy of the model.
        cameras = getattr(task, "cameras", None)
        with wp.ScopedDevice(self.wp_device):
            self.model = sim.model if sim.engine == "warp" else cameras.render_model if cameras is not None else \
                mjw.put_model(model)
            self.data = mjw.make_data(model, nworld=self.worlds, nconmax=1, njmax=1)  # poses only, no contacts
            self.rc = mjw.create_render_context(model, nworld=self.worlds, cam_res=(self.tile_w, self.tile_h),
                                                render_rgb=True, render_depth=False, cam_active=[cam],
                                                use_shadows=False)
        self.qpos = wp.to_torch(self.data.qpos)
        self.mocap = [(wp.to_torch(self.data.mocap_pos), sim.mocap_pos),
                      (wp.to_torch(self.data.mocap_quat), sim.mocap_quat)] if model.nmocap else []
        self.image = torch.zeros(self.worlds, 3, self.tile_h, self.tile_w, dtype=torch.uint8, device=sim.torch_device)
        self._image_wp = wp.from_torch(self.image)
        self._adr = int(self.rc.rgb_adr.numpy()[0])
        self.description = f"{RENDERER_NAME} on {self.wp_device}, camera {name}"

    def render(self) -> np.ndarray:
        sim, wp, mjw = self.task.sim, self.wp, self.mjw
        k = self.worlds
        self.qpos.copy_(sim.qpos[:k])
        for mine, theirs in self.mocap:
            mine.copy_(theirs[:k])
        m, d = self.model, self.data
        with wp.ScopedDevice(self.wp_device):
            mjw.kinematics(m, d)
            if self._needs_com:
                mjw.com_pos(m, d)
            mjw.camlight(m, d)
            mjw.refit_bvh(m, d, self.rc)
            mjw.render(m, d, self.rc)
            wp.launch(self._unpack, dim=(k, self.tile_w * self.tile_h), inputs=[self.rc.rgb_data, self._adr,
                      self.tile_w], outputs=[self._image_wp])
        frames = self.image.permute(0, 2, 3, 1)
        frame = frames[0] if k == 1 else tile(frames, self.rows, self.cols)
        return frame.cpu().numpy()  # the one host copy: the finished frame for the encoder

    def close(self) -> None:
        self.rc = None
        self.data = None
        self.model = None


def make_frame_renderer(task: Any, choice: str = "auto", grid: int = 1, camera: str = "",
                        width: int = VIDEO_WIDTH, height: int = VIDEO_HEIGHT) -> FrameRenderer | BatchedFrameRenderer:
    """The clip renderer for `capture_video_renderer=choice` ("auto", "gl" or "batched"); prints which it is."""
    if choice == "gl":
        renderer = FrameRenderer(task, width, height, grid, camera)
    elif choice == "batched":
        renderer = BatchedFrameRenderer(task, width, height, grid, camera)
    else:
        backend, why = available_gl_backend()
        if backend is not None:
            renderer = FrameRenderer(task, width, height, grid, camera)
        else:
            print(f"video: no offscreen OpenGL here ({why}); using the batched renderer")
            renderer = BatchedFrameRenderer(task, width, height, grid, camera)
    print(f"video: rendering with {renderer.description}" + (f", {grid} worlds per frame" if grid > 1 else ""))
    return renderer


class VideoRecorder:
    """Records `length` frames of env 0 every `every` control steps into `<folder>/<prefix>-step-<S>.mp4`.

    Call `after_step()` once per control step. A clip still open at `close()` is saved with the frames it has.
    `on_video(path, step)` is called for each finished file (the wandb upload).
    """

    def __init__(self, task: Any, folder: str, every: int, length: int, *, prefix: str = "rl-video",
                 fps: float | None = None, on_video: Callable[[str, int], None] | None = None,
                 renderer: FrameRenderer | BatchedFrameRenderer | None = None, renderer_choice: str = "auto",
                 grid: int = 1, camera: str = "") -> None:
        if every <= 0 or length <= 0:
            raise ValueError(f"capture_video_freq={every} and capture_video_len={length} must both be > 0")
        self.task = task
        self.folder = folder
        self.every = every
        self.length = length
        self.prefix = prefix
        self.fps = fps if fps is not None else max(1.0, round(1.0 / task.dt))
        self.on_video = on_video
        self.step = 0  # control steps seen
        self.paths: list[str] = []  # finished files, in order
        self.disabled = False  # set after a failure
        self._renderer = renderer
        self.renderer_choice, self.grid, self.camera = renderer_choice, grid, camera
        self._writer = None
        self._clip_start = 0
        self._frames = 0

    def after_step(self) -> None:
        """Record env 0's state after this control step if a clip is due (a host sync only then).

        A rendering or encoding failure prints one warning and turns recording off: video never stops a run.
        """
        step = self.step
        self.step += 1
        if self.disabled or (self._writer is None and step % self.every != 0):
            return
        try:
            if self._writer is None:
                self._open(step)
            self._writer.append_data(self._render())
            self._frames += 1
            if self._frames >= self.length:
                self._finish()
        except Exception as error:
            self.disabled = True
            print(f"warning: video capture failed ({type(error).__name__}: {error}); continuing without video")

    def _render(self) -> np.ndarray:
        if self._renderer is None:
            self._renderer = make_frame_renderer(self.task, self.renderer_choice, self.grid, self.camera)
        return self._renderer.render()

    def _open(self, step: int) -> None:
        import imageio

        os.makedirs(self.folder, exist_ok=True)
        self._clip_start, self._frames = step, 0
        self._path = os.path.join(self.folder, f"{self.prefix}-step-{step}.mp4")
        self._partial = os.path.join(self.folder, f".partial-{self.prefix}-step-{step}.mp4")
        self._writer = imageio.get_writer(self._partial, fps=self.fps, codec="libx264", quality=7,
                                          macro_block_size=16, ffmpeg_log_level="error")

    def _finish(self, cut_short: str = "") -> None:
        writer, self._writer = self._writer, None
        writer.close()
        os.replace(self._partial, self._path)  # a reader never sees a half-written MP4
        self.paths.append(self._path)
        short = (f" of capture_video_len={self.length}: cut short, {cut_short}"
                 if cut_short and self._frames < self.length else "")
        print(f"video: {self._path} ({self._frames} frames{short})")
        if self.on_video is not None:
            self.on_video(self._path, self._clip_start)

    def close(self, why: str = "the run ended before the clip was complete") -> None:
        """Save a clip still recording, saying that it is shorter than `length` and `why`."""
        if self._writer is not None and self._frames > 0:
            self._finish(cut_short=why)
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None


def has_display() -> bool:
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")) or sys.platform == "darwin"


class Viewer:
    """MuJoCo's passive interactive viewer on env 0, synced after each control step until its window closes."""

    def __init__(self, mirror: WorldMirror, handle: Any) -> None:
        self.mirror, self.handle = mirror, handle  # handle: mujoco.viewer.Handle; None once the window is closed

    @classmethod
    def open(cls, task: Any) -> Viewer | None:
        """The viewer, or None (after printing NO_DISPLAY_NOTE) when no window can be opened here."""
        if not has_display():
            print(NO_DISPLAY_NOTE)
            return None
        try:
            import glfw  # the viewer's window library; a failed init would hang launch_passive's thread wait

            if not glfw.init():
                raise RuntimeError("glfw.init() failed")
            import mujoco.viewer

            mirror = WorldMirror(task)
            handle = mujoco.viewer.launch_passive(mirror.mj_model, mirror.data)
        except Exception as error:
            print(f"{NO_DISPLAY_NOTE} ({type(error).__name__}: {error})")
            return None
        return cls(mirror, handle)

    def after_step(self) -> None:
        if self.handle is None:
            return
        if not self.handle.is_running():  # window closed: keep training, stop syncing
            self.handle = None
            return
        with self.handle.lock():
            self.mirror.pull()
        self.handle.sync()

    def close(self) -> None:
        if self.handle is not None:
            self.handle.close()
            self.handle = None


def step_hook(*hooks: Any) -> Callable[[], None] | None:
    """One callable running each non-None hook's `after_step()`, or None when there are none (no per-step cost)."""
    active = [hook.after_step for hook in hooks if hook is not None]
    if not active:
        return None
    if len(active) == 1:
        return active[0]

    def run_all() -> None:
        for hook in active:
            hook()

    return run_all


class RunDisplays:
    """What a run shows: a `VideoRecorder` (`capture_video=True`) and/or a `Viewer` (`headless=False`) or the
    `viewer=web` BrowserViewer. `on_step` goes to `RlGamesVecEnv`; None when none is on (no per-step cost)."""

    def __init__(self, recorder: VideoRecorder | None, viewer: Viewer | None) -> None:
        self.recorder = recorder
        self.viewer = viewer
        self.on_step = step_hook(recorder, viewer)

    @classmethod
    def open(cls, task: Any, top: Any, run_dir: str, wandb: Any = None) -> RunDisplays:
        """From the top-level config: `capture_video*`, `headless`, `test` (clips named play-video-* then)."""
        from isaacgym_envs.rl.wandb_logger import is_main_process

        main = is_main_process()
        recorder = None
        if top.capture_video and main:
            key = "videos/play" if top.test else "videos/train"
            on_video = None
            if wandb is not None:  # training clips go at the current env-step row; playback clips at their step
                on_video = (lambda path, step: wandb.log_video(path, key, step)) if top.test else \
                    (lambda path, step: wandb.log_video(path, key))
            recorder = VideoRecorder(task, os.path.join(run_dir, "videos"), top.capture_video_freq,
                                     top.capture_video_len, prefix="play-video" if top.test else "rl-video",
                                     on_video=on_video, renderer_choice=top.capture_video_renderer,
                                     grid=top.capture_video_grid, camera=top.capture_video_camera)
        if top.viewer.kind == "web" and main:  # MuJoCo Studio's browser client instead of the window
            from isaacgym_envs.viewer_web import BrowserViewer

            viewer = BrowserViewer(task, top.viewer, playback=top.test)
        else:
            viewer = Viewer.open(task) if not top.headless and main else None
        return cls(recorder, viewer)

    def close(self) -> None:
        for part in (self.recorder, self.viewer):
            if part is not None:
                part.close()
