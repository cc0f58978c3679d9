"""Seeing env 0: MP4 clips rendered offscreen (`capture_video=True`) and MuJoCo's interactive viewer (`headless=False`).

Both copy world 0's qpos/qvel from the batched MuJoCo Warp state into one host `mujoco.MjData`, run `mj_forward`
and draw it. That copy is a host sync, so it happens only while a clip records or a viewer is open, never in a
plain training step.

Offscreen OpenGL: MuJoCo binds its GL backend from `MUJOCO_GL` when it is first imported. If the user set it, that
is used. Otherwise `select_gl_backend` picks EGL (NVIDIA's driver on GPU machines, Mesa's software rasteriser on
CPU-only ones; Debian packages libegl1, libegl-mesa0, libgl1-mesa-dri) and falls back to OSMesa (libosmesa6), each
tried once in a child process so a missing library can't leave this process with a half-loaded GL.
"""

from __future__ import annotations

import logging
import os
import subprocess
import sys
from collections.abc import Callable
from typing import Any

import mujoco
import numpy as np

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


class FrameRenderer:
    """Renders world 0 of a task to (H, W, 3) uint8 frames with MuJoCo's offscreen renderer."""

    def __init__(self, task: Any, width: int = VIDEO_WIDTH, height: int = VIDEO_HEIGHT) -> None:
        select_gl_backend()
        self.mirror = WorldMirror(task)
        model = self.mirror.mj_model
        width = min(width, model.vis.global_.offwidth)
        height = min(height, model.vis.global_.offheight)
        self.renderer = mujoco.Renderer(model, height=height, width=width)
        self.camera = default_camera(model)

    def render(self) -> np.ndarray:
        self.renderer.update_scene(self.mirror.pull(), camera=self.camera)
        return self.renderer.render()

    def close(self) -> None:
        self.renderer.close()


class VideoRecorder:
    """Records `length` frames of env 0 every `every` control steps into `<folder>/<prefix>-step-<S>.mp4`.

    Call `after_step()` once per control step. A clip still open at `close()` is saved with the frames it has.
    `on_video(path, step)` is called for each finished file (the wandb upload).
    """

    def __init__(self, task: Any, folder: str, every: int, length: int, *, prefix: str = "rl-video",
                 fps: float | None = None, on_video: Callable[[str, int], None] | None = None,
                 renderer: FrameRenderer | None = None) -> None:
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
            self._renderer = FrameRenderer(self.task)
        return self._renderer.render()

    def _open(self, step: int) -> None:
        import imageio

        os.makedirs(self.folder, exist_ok=True)
        self._clip_start, self._frames = step, 0
        self._path = os.path.join(self.folder, f"{self.prefix}-step-{step}.mp4")
        self._partial = os.path.join(self.folder, f".partial-{self.prefix}-step-{step}.mp4")
        self._writer = imageio.get_writer(self._partial, fps=self.fps, codec="libx264", quality=7,
                                          macro_block_size=16, ffmpeg_log_level="error")

    def _finish(self) -> None:
        writer, self._writer = self._writer, None
        writer.close()
        os.replace(self._partial, self._path)  # a reader never sees a half-written MP4
        self.paths.append(self._path)
        print(f"video: {self._path} ({self._frames} frames)")
        if self.on_video is not None:
            self.on_video(self._path, self._clip_start)

    def close(self) -> None:
        if self._writer is not None and self._frames > 0:
            self._finish()
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None


def has_display() -> bool:
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")) or sys.platform == "darwin"


class Viewer:
    """MuJoCo's passive interactive viewer on env 0, synced after each control step until its window closes."""

    def __init__(self, mirror: WorldMirror, handle: Any) -> None:
        self.mirror = mirror
        self.handle = handle  # mujoco.viewer.Handle; None once the window is closed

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
    """What a run shows of env 0: a `VideoRecorder` (`capture_video=True`) and/or a `Viewer` (`headless=False`).

    `on_step` goes to `RlGamesVecEnv`; it is None when neither is on, so a plain run pays nothing per step.
    """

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
                                     on_video=on_video)
        viewer = Viewer.open(task) if not top.headless and main else None
        return cls(recorder, viewer)

    def close(self) -> None:
        for part in (self.recorder, self.viewer):
            if part is not None:
                part.close()
