"""`viewer=web`'s server process: MuJoCo Studio fed by the rows the training process sends (viewer_web.py).

Studio renders and streams its UI at 60 frames/s while a browser is connected; in the training process that loop
shared the Python interpreter's lock with training. Here it has its own process (`python -m
isaacgym_envs.viewer_studio FD`, FD one end of a socket pair): it loads the model once, answers Studio's batch calls
from the latest rows received, and tells the training process which worlds the page shows and which one it selected.

The setup message (the first) may ask for fewer UI frames than Studio's 60 a second (`frame_s`, a training's).
Parent to child: {"rows": {world: qpos+mocap row}, "fields": {name: {world: value}}, "info": (world, lines,
arrows)}, or None to stop. Child to parent: ("started",) once the server listens, ("shown", ids, active) after each
update it drew, ("selected", world) when the page picks another active world.
"""

from __future__ import annotations

import dataclasses
import os
import signal
import sys
import time
from multiprocessing.connection import Connection
from typing import Any

import mujoco
import numpy as np
from mujoco.studio import app, launch_web, messages, plugin, ux, viewer_protocol, web_viewer
from mujoco.studio.dear_imgui import dear_imgui as imgui

PANEL = "World###isaacgym_envs_world"  # WorldPanel's window (a stable ImGui id under a changing title)
# On a CPU the training fills every core; the server's process yields them, the page updating later.
VIEWER_NICENESS = 10
POLL_S = 0.1  # the longest the server goes without a sync (so page selections reach the training while it is idle)


def load_model(mjb: bytes) -> mujoco.MjModel:
    """The training's compiled model from its `mj_saveModel` bytes (a spec-built model has no XML to reload)."""
    return mujoco.MjModel.from_binary_path("model.mjb", {"model.mjb": mjb})


class ReceivedWorlds:
    """Studio's `BatchSource` answering from the rows and per-world fields the training last sent (the protocol's
    methods; ViewerHandle calls only these). Worlds never received show the model's default pose and fields."""

    def __init__(self, model: mujoco.MjModel, nsim: int, shown: int, fields: list[str], conn: Any) -> None:
        self.nq, self.nmocap, self.conn = model.nq, model.nmocap, conn
        self._nsim, self._shown, self._active = nsim, max(1, min(shown, nsim)), 0
        fresh = mujoco.MjData(model)  # qpos0 and the mocap bodies' model poses
        self.default_row = np.concatenate([fresh.qpos, fresh.mocap_pos.ravel(), fresh.mocap_quat.ravel()])
        self.base = {name: np.array(getattr(model, name)) for name in fields}
        self.rows: dict[int, np.ndarray] = {}
        self.fields: dict[str, dict[int, np.ndarray]] = {name: {} for name in fields}
        self.shown_ids = np.arange(self._shown)  # what Studio last asked for: the training sends these next
        self.selected: list[int] = []  # active worlds the page selected, in order

    @property
    def nsim(self) -> int:
        return self._nsim

    @property
    def active_sim(self) -> int:
        return self._active

    @property
    def default_shown_nsim(self) -> int:
        return self._shown

    def receive(self, update: dict) -> None:
        self.rows.update(update["rows"])
        for name, values in update["fields"].items():
            self.fields[name].update(values)

    def matches(self, model: mujoco.MjModel) -> bool:
        return model.nq == self.nq and model.nmocap == self.nmocap

    def _row(self, world: int) -> np.ndarray:
        return self.rows.get(int(world), self.default_row)

    def states(self, model: mujoco.MjModel, ids: np.ndarray) -> tuple[np.ndarray, int]:
        self.shown_ids = np.array(ids)
        return np.stack([self._row(world) for world in ids]).astype(np.float64), messages.BATCH_STATE_SIG

    def model_fields(self, model: mujoco.MjModel, ids: np.ndarray) -> dict[str, np.ndarray]:
        return {name: np.stack([values.get(int(world), self.base[name]) for world in ids])
                for name, values in self.fields.items()}

    def status(self, ids: np.ndarray) -> None:
        return None

    def set_active_sim(self, sim: int | None, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        if sim is None or not 0 <= sim < self.nsim or sim == self._active:
            return
        self._active = int(sim)
        self.selected.append(self._active)
        self.conn.send(("selected", self._active))
        self.sync_active(model, data)

    def sync_active(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        row = self._row(self._active)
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


@dataclasses.dataclass(frozen=True, eq=False)
class WorldInfo(messages.Snapshot):
    """Sim to viewer: the active world's panel lines and arrows ([(start, end, rgba)], m, world frame)."""

    world: int
    lines: tuple
    arrows: tuple


class WorldPanel(plugin.ViewerPlugin):
    """The active world's reward terms and commands in an ImGui window, its arrows in the scene, and buttons that
    select the previous or next world."""

    def __init__(self, studio_app: Any = None, frame_s: float = 0.0) -> None:
        super().__init__()
        self.studio_app = studio_app  # Studio's App, whose camera mode the tracking camera sets
        self.frame_s, self._next_frame = frame_s, 0.0  # the least time between the page's UI frames (0: Studio's)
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

    def _pace(self) -> None:
        """Hold the viewer thread to one UI frame per `frame_s`: while a page is open Studio builds, serializes and
        streams a UI frame and the scene state 60 times a second, which on a CPU takes its share of the training's
        cores (benchmarks/viewer.py); a training sends 10 updates/s (viewer.fps), so more frames show nothing new."""
        if not self.frame_s:
            return
        wait = self._next_frame - time.monotonic()
        if wait > 0:
            time.sleep(wait)
        self._next_frame = time.monotonic() + self.frame_s

    @messages.handler
    def on_update(self, _: messages.UpdateEvent) -> None:
        self._pace()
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


def pace_state_stream(frame_s: float) -> None:
    """Stream the scene state to a page that only watches at one frame per `frame_s` too (Studio's period is a
    module constant, 1/60 s; a Studio without it keeps its own)."""
    if frame_s and hasattr(web_viewer, "_STATE_FRAME_PERIOD"):
        web_viewer._STATE_FRAME_PERIOD = max(frame_s, web_viewer._STATE_FRAME_PERIOD)


def serve(conn: Connection) -> None:
    """Start Studio on the model the training sends first, then draw each update until told to stop."""
    setup = conn.recv()
    model = load_model(setup["model"])
    data = mujoco.MjData(model)
    worlds = ReceivedWorlds(model, setup["nsim"], setup["shown"], setup["fields"], conn)
    config = viewer_protocol.ViewerConfig(title=setup["title"], gfx="web", http_port=setup["port"],
                                          private=setup["private"])
    frame_s = setup.get("frame_s", 0.0)
    pace_state_stream(frame_s)
    studio_app = app.App()
    handle = launch_web.launch(config, plugins=[studio_app, WorldPanel(studio_app, frame_s)])
    handle.batch = worlds
    conn.send(("started",))
    try:
        while handle.is_running():
            update = conn.recv() if conn.poll(POLL_S) else {}
            if update is None:
                break
            if update:
                worlds.receive(update)
                handle.send_to_viewer(WorldInfo(*update["info"]))
            model, data = handle.sync(model, data)
            if update:
                conn.send(("shown", worlds.shown_ids, worlds.active_sim))
    except (EOFError, BrokenPipeError, ConnectionResetError):  # the training process ended
        pass
    finally:
        handle.close()


def lower_priority() -> None:
    """Nice every thread of this process (Linux nices threads one by one: the BLAS pool numpy started at import runs
    already); threads started later inherit the main thread's niceness."""
    try:
        threads = [int(tid) for tid in os.listdir("/proc/self/task")]
    except OSError:  # not Linux: the process is one unit
        threads = [0]
    for tid in threads:
        try:
            os.setpriority(os.PRIO_PROCESS, tid, max(os.getpriority(os.PRIO_PROCESS, tid), VIEWER_NICENESS))
        except OSError:  # the thread ended already
            pass


def main(fd: int) -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl+C stops the training, whose close() or exit ends this one
    lower_priority()
    serve(Connection(fd))


if __name__ == "__main__":
    main(int(sys.argv[1]))
