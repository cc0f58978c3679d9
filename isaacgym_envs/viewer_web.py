"""`viewer=web`: the batched worlds in MuJoCo Studio's browser client (docs/viewer.md).

MuJoCo Studio (`mujoco.studio`, MuJoCo 4.2) serves a WebAssembly client over one HTTP port; the browser draws the
model itself (WebGL), so the machine that trains needs no display and no GPU for it. `TaskWorlds` is the Studio
`BatchSource` that feeds it: on each send it copies only the shown worlds' qpos and mocap poses from the simulation
(the device on MuJoCo Warp, the host views on MuJoCo C: both engines fill the same `Simulation` views), and their
per-world visual model fields (geom colours, lights, textures, camera poses that randomization batches). The page's
Batch panel picks which worlds are shown and which one is active; `WorldPanel` shows the active world's reward
terms and velocity commands, and its commanded-velocity arrows.

Training sends at most `viewer.fps` updates a second (a wall-clock check per step otherwise); playback (test=True)
sends every control step, held to the task's dt when `viewer.realtime`.
"""

from __future__ import annotations

import copy
import dataclasses
import os
import socket
import time
from typing import Any

import mujoco
import numpy as np
import torch

from isaacgym_envs.config.viewer import ViewerConfig
from isaacgym_envs.utils.errors import ConfigError

try:  # this module is imported only for viewer=web: a missing MuJoCo Studio is that setting's one-line error
    from mujoco.studio import app, batch_fields, launch_web, messages, plugin, ux, viewer_protocol
    from mujoco.studio.dear_imgui import dear_imgui as imgui
except ImportError as error:
    raise ConfigError(f"viewer=web needs MuJoCo Studio ({error}); install it with pip install "
                      f"'mujoco-studio=={mujoco.__version__}' (the mujoco package brings it), or use viewer=gl"
                      ) from None

PANEL = "World###isaacgym_envs_world"  # WorldPanel's window (a stable ImGui id under a changing title)


def check_port(cfg: ViewerConfig) -> None:
    """One line if `viewer.port` cannot be listened on (another viewer or server holds it)."""
    if cfg.port == 0:
        return
    host = "127.0.0.1" if cfg.private else "0.0.0.0"
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)  # as Studio binds: a closed port's TIME_WAIT is free
        try:
            sock.bind((host, cfg.port))
        except OSError as error:
            raise ConfigError(f"viewer.port={cfg.port} is in use on {host} ({error.strerror}): another viewer or "
                              f"server holds it; pass another viewer.port, or viewer.port=0 for the first free one "
                              f"from 8080") from None


def per_world_fields(task: Any, names: frozenset[str]) -> dict[str, torch.Tensor]:
    """Model fields among `names` (Studio's drawable ones) that this task holds per world: name -> (N, ...) view, from
    the simulation's model (physics and camera randomization) or the cameras' render model (visual jitter)."""
    sources = [task.sim.model_field]
    if getattr(task, "cameras", None) is not None:
        sources.append(task.cameras.model_field)
    found = {}
    for name in sorted(names):
        base = getattr(task.mj_model, name, None)
        if not isinstance(base, np.ndarray) or base.size == 0:
            continue
        for source in sources:
            try:
                view = source(name)
            except (AttributeError, ConfigError):  # not a field of this engine's model
                continue
            if task.num_envs > 1 and view.shape[0] == task.num_envs and view[0].numel() == base.size:
                found[name] = view
                break
    return found


class TaskWorlds:
    """Studio's `BatchSource` over a task's worlds (the protocol's methods; ViewerHandle calls only these)."""

    def __init__(self, task: Any, shown: int) -> None:
        self.task, self.sim = task, task.sim
        self.nq, self.nmocap = task.mj_model.nq, task.mj_model.nmocap
        self.fields = per_world_fields(task, batch_fields.SUPPORTED_MODEL_FIELDS)
        self._dtypes = {name: getattr(task.mj_model, name).dtype for name in self.fields}
        self._shown = max(1, min(shown, task.num_envs))
        self._active = 0
        self.selected: list[int] = []  # active worlds the page selected, in order (printed, and read by tests)

    @property
    def nsim(self) -> int:
        return self.task.num_envs

    @property
    def active_sim(self) -> int:
        return self._active

    @property
    def default_shown_nsim(self) -> int:
        return self._shown

    def matches(self, model: mujoco.MjModel) -> bool:
        return model.nq == self.nq and model.nmocap == self.nmocap

    def _rows(self, ids: np.ndarray) -> torch.Tensor:
        """(len(ids), nq + 7 nmocap) qpos and mocap poses of worlds `ids`, on the simulation's device."""
        sim = self.sim
        index = torch.as_tensor(ids, dtype=torch.long, device=sim.qpos.device)
        parts = [sim.qpos[index]]
        if self.nmocap:
            parts += [sim.mocap_pos[index].flatten(1), sim.mocap_quat[index].flatten(1)]
        return torch.cat(parts, dim=1)

    def states(self, model: mujoco.MjModel, ids: np.ndarray) -> tuple[np.ndarray, int]:
        """The shown worlds' poses: one device-to-host copy of len(ids) rows."""
        return self._rows(ids).to("cpu", torch.float64).numpy(), messages.BATCH_STATE_SIG

    def model_fields(self, model: mujoco.MjModel, ids: np.ndarray) -> dict[str, np.ndarray]:
        index = torch.as_tensor(ids, dtype=torch.long)
        return {name: view[index.to(view.device)].cpu().numpy().astype(self._dtypes[name]).reshape(
            (len(ids),) + getattr(model, name).shape) for name, view in self.fields.items()}

    def status(self, ids: np.ndarray) -> None:
        return None

    def set_active_sim(self, sim: int | None, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        if sim is None or not 0 <= sim < self.nsim or sim == self._active:
            return
        self._active = int(sim)
        self.selected.append(self._active)
        print(f"viewer: world {self._active} selected", flush=True)
        self.sync_active(model, data)

    def sync_active(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        row = self._rows(np.array([self._active]))[0].to("cpu", torch.float64).numpy()
        data.qpos[:] = row[:self.nq]
        if self.nmocap:
            data.mocap_pos[:] = row[self.nq:self.nq + 3 * self.nmocap].reshape(-1, 3)
            data.mocap_quat[:] = row[self.nq + 3 * self.nmocap:].reshape(-1, 4)
        mujoco.mj_kinematics(model, data)

    # The viewer's edits (dragging a body, reset, physics options, keyframes) do not reach a training's worlds.
    def apply_state(self, *args: Any) -> None:
        return None

    def reset(self, *args: Any, **kwargs: Any) -> None:
        return None

    def apply_opt(self, *args: Any) -> None:
        return None

    def set_keyframe(self, *args: Any) -> None:
        return None


def world_lines(task: Any, world: int) -> tuple[list[str], list]:
    """The active world's panel text (episode step, reward and its terms, commands) and arrows, one host read."""
    terms = dict(getattr(task, "reward_terms", {}) or {})
    named = {"reward": task.rew_buf, **terms}
    commands = getattr(task, "commands", None)
    command = getattr(commands, "command", None)
    values = torch.stack([v[world].float() for v in named.values()]).tolist()
    lines = [f"world {world}, step {int(task.progress_buf[world])}"]
    lines += [f"{name:<24} {value:+.4f}" for name, value in zip(named, values)]
    if isinstance(command, torch.Tensor):  # VelocityCommands: lin_vel_x, lin_vel_y (m/s), yaw_rate (rad/s)
        lines.append("command " + " ".join(f"{value:+.2f}" for value in command[world].tolist()))
    arrows = task.render_arrows(world) if hasattr(task, "render_arrows") else []
    return lines, arrows


@dataclasses.dataclass(frozen=True, eq=False)
class WorldInfo(messages.Snapshot):
    """Sim to viewer: the active world's panel lines and arrows ([(start, end, rgba)], m, world frame)."""

    world: int
    lines: tuple
    arrows: tuple


class WorldPanel(plugin.ViewerPlugin):
    """The active world's reward terms and commands in an ImGui window, its arrows in the scene, and buttons that
    select the previous or next world."""

    def __init__(self, studio_app: Any = None) -> None:
        super().__init__()
        self.studio_app = studio_app  # Studio's App, whose camera mode the tracking camera sets
        self.info: WorldInfo | None = None
        self._geoms: list = []
        self._tracked: int | None = None  # id of the model the camera was set up for

    def _track(self, model: mujoco.MjModel) -> None:
        """Follow a walking robot (the first free-joint body), as the GL viewer's clips do."""
        free = np.flatnonzero(model.jnt_type == mujoco.mjtJoint.mjJNT_FREE)
        if not free.size:
            return
        camera = self.viewer.camera
        camera.type, camera.fixedcamid = mujoco.mjtCamera.mjCAMERA_TRACKING, -1
        camera.trackbodyid = int(model.jnt_bodyid[free[0]])
        camera.distance, camera.elevation, camera.azimuth = max(3.0, 2.0 * float(model.stat.extent)), -20.0, 90.0
        if self.studio_app is not None and hasattr(self.studio_app, "ux_state"):
            self.studio_app.ux_state.camera_index = ux.TRACKING_CAMERA_IDX

    @messages.handler
    def on_world_info(self, info: WorldInfo) -> None:
        self.info = info

    @messages.handler
    def on_update(self, _: messages.UpdateEvent) -> None:
        viewer = self.viewer
        viewer.extra_geoms[:] = [geom for geom in viewer.extra_geoms if all(geom is not g for g in self._geoms)]
        self._geoms = []
        if self.info is None or viewer.model is None:
            return
        if self._tracked != id(viewer.model):
            self._tracked = id(viewer.model)
            self._track(viewer.model)
            if viewer.model.nhfield:  # terrain: the worlds share one ground, each already at its own spot on it
                viewer.batch.layout.spacing = 0.0
        offset = viewer.batch.active_offset(viewer.model)
        offset = np.zeros(3) if offset is None else np.asarray(offset, dtype=float)
        for start, end, rgba in self.info.arrows:
            geom = mujoco.MjvGeom()
            mujoco.mjv_initGeom(geom, mujoco.mjtGeom.mjGEOM_ARROW, np.zeros(3), np.zeros(3), np.zeros(9),
                                np.asarray(rgba, dtype=np.float32))
            mujoco.mjv_connector(geom, mujoco.mjtGeom.mjGEOM_ARROW, 0.02, np.asarray(start) + offset,
                                 np.asarray(end) + offset)
            self._geoms.append(geom)
        viewer.extra_geoms.extend(self._geoms)

    @messages.handler
    def on_build_gui(self, _: messages.BuildGuiEvent) -> None:
        if imgui.Begin(PANEL if self.info is None else f"World {self.info.world}{PANEL[5:]}")[0]:
            batch = self.viewer.batch  # the buttons first: they stay where they are (tests/test_web_viewer.py)
            if batch.nsim > 1 and batch.active_sim is not None:
                if imgui.Button("previous world"):
                    self._select(batch.active_sim - 1)
                imgui.SameLine()
                if imgui.Button("next world"):
                    self._select(batch.active_sim + 1)
            for line in self.info.lines if self.info is not None else ["waiting for the run's first update"]:
                imgui.TextUnformatted(line)
        imgui.End()

    def _select(self, world: int) -> None:
        viewer = self.viewer
        with viewer.send_if_changes(lambda: viewer.batch.select_snapshot()):
            viewer.batch.set_active_sim(world % viewer.batch.nsim, viewer.model, viewer.data)


# Studio's server streams its UI at 60 frames/s while a browser is connected (about 13% of a core on the 2-core CPU):
# its threads run at this niceness, so that on a CPU the training's threads fill every core, the page updating later.
VIEWER_NICENESS = 10


def _thread_ids() -> set[int]:
    try:
        return {int(tid) for tid in os.listdir("/proc/self/task")}
    except OSError:  # not Linux: no per-thread priorities to set
        return set()


def _lower_priority(thread_ids: set[int]) -> None:
    """Raise the niceness of Studio's server threads (threads they start inherit it)."""
    for tid in thread_ids:
        try:
            os.setpriority(os.PRIO_PROCESS, tid, max(os.getpriority(os.PRIO_PROCESS, tid), VIEWER_NICENESS))
        except OSError:  # the thread ended already
            pass


class BrowserViewer:
    """`viewer=web`: MuJoCo Studio's server in a thread of this process, fed after control steps (`after_step`)."""

    def __init__(self, task: Any, cfg: ViewerConfig, playback: bool) -> None:
        check_port(cfg)
        self.task, self.cfg = task, cfg
        self.worlds = TaskWorlds(task, cfg.worlds)
        self.period = 0.0 if playback else 1.0 / cfg.fps  # s between sends
        self.hold = task.dt if playback and cfg.realtime else 0.0  # s each playback step lasts at least
        self.model = copy.copy(task.mj_model)  # the viewer's edits (physics options, resets) land on this copy
        self.data = mujoco.MjData(self.model)
        config = viewer_protocol.ViewerConfig(title=f"isaacgym_envs {task.cfg.name}", gfx="web",
                                              http_port=cfg.port, private=cfg.private)
        studio_app = app.App()
        before = _thread_ids()
        self.handle = launch_web.launch(config, plugins=[studio_app, WorldPanel(studio_app)])
        _lower_priority(_thread_ids() - before)
        self.handle.batch = self.worlds
        self.sends, self.send_seconds, self.opened = 0, 0.0, time.perf_counter()  # what the updates cost the run
        self._last = 0.0
        self._send()
        shown = self.worlds.default_shown_nsim
        print(f"viewer: MuJoCo Studio at http://localhost:{cfg.port or '<port above>'}/ ({task.num_envs} worlds, "
              f"{shown} shown; " + ("every control step" if playback else f"{cfg.fps:g} updates/s") +
              (", per-world fields " + ", ".join(self.worlds.fields) if self.worlds.fields else "") + ")", flush=True)

    def _send(self) -> None:
        start = time.perf_counter()
        lines, arrows = world_lines(self.task, self.worlds.active_sim)
        self.handle.send_to_viewer(WorldInfo(self.worlds.active_sim, tuple(lines), tuple(arrows)))
        self.model, self.data = self.handle.sync(self.model, self.data)
        self.sends += 1
        self.send_seconds += time.perf_counter() - start

    def after_step(self) -> None:
        if self.handle is None:
            return
        now = time.perf_counter()
        if now - self._last < self.period:
            return
        if self.hold and now - self._last < self.hold:
            time.sleep(self.hold - (now - self._last))
        if not self.handle.is_running():
            self.close()
            return
        self._send()
        self._last = time.perf_counter()

    def close(self) -> None:
        handle, self.handle = self.handle, None
        if handle is None:
            return
        share = self.send_seconds / max(time.perf_counter() - self.opened, 1e-9)
        print(f"viewer: {self.sends} updates sent, {1e3 * self.send_seconds / max(self.sends, 1):.2f} ms each, "
              f"{share:.2%} of the run's time since the viewer opened", flush=True)
        try:
            handle.close()
        except Exception as error:  # the viewer thread's own failure, re-raised here: never stops the run
            print(f"warning: the web viewer stopped ({type(error).__name__}: {error})")
