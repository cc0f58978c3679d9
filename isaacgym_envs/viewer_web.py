"""`viewer=web`: the batched worlds in MuJoCo Studio's browser client (docs/viewer.md).

MuJoCo Studio (`mujoco.studio`, MuJoCo 4.2) serves a WebAssembly client over one HTTP port; the browser draws the
model itself (WebGL), so the machine that trains needs no display and no GPU for it. Studio's server streams its UI
at 60 frames/s while a page is open, so it runs in a child process (viewer_studio.py), never holding this process's
interpreter lock. `BrowserViewer` sends it, after control steps, only what the page draws: the qpos and mocap poses
of the worlds it shows, their per-world visual model fields (geom colours, lights, textures, camera poses that
randomization batches), and the active world's panel lines (reward terms, velocity commands) and arrows. The child
answers with the worlds the page shows and the one it selected; the training never waits for it.

Training sends at most `viewer.fps` updates a second (a wall-clock check per step otherwise); playback (test=True)
sends every control step, held to the task's dt when `viewer.realtime`. An update the child has not drawn yet when
the next is due makes that next one dropped.
"""

from __future__ import annotations

import os
import socket
import subprocess
import sys
import time
from multiprocessing.connection import Connection
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
import torch

from isaacgym_envs.config.viewer import ViewerConfig
from isaacgym_envs.utils.errors import ConfigError

try:  # this module is imported only for viewer=web: a missing MuJoCo Studio is that setting's one-line error
    from mujoco.studio import batch_fields
except ImportError as error:
    raise ConfigError(f"viewer=web needs MuJoCo Studio ({error}); install it with pip install "
                      f"'mujoco-studio=={mujoco.__version__}' (the mujoco package brings it), or use viewer=gl"
                      ) from None

ROOT = Path(__file__).resolve().parent.parent  # where `python -m isaacgym_envs.viewer_studio` finds the package
START_S = 120.0  # the longest the server process may take to import Studio, load the model and listen
STOP_S = 10.0  # the longest close() waits for it to exit before terminating it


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


class TaskRows:
    """What the page needs of a task's worlds, read from its simulation (the device on MuJoCo Warp, the host views on
    MuJoCo C: both engines fill the same `Simulation` views): their qpos + mocap rows and per-world model fields."""

    def __init__(self, task: Any) -> None:
        self.sim, self.nmocap = task.sim, task.mj_model.nmocap
        self.fields = per_world_fields(task, batch_fields.SUPPORTED_MODEL_FIELDS)
        self._bases = {name: getattr(task.mj_model, name) for name in self.fields}

    def rows(self, ids: np.ndarray) -> np.ndarray:
        """(len(ids), nq + 7 nmocap) qpos and mocap poses of worlds `ids`: one device-to-host copy."""
        sim = self.sim
        index = torch.as_tensor(ids, dtype=torch.long, device=sim.qpos.device)
        parts = [sim.qpos[index]]
        if self.nmocap:
            parts += [sim.mocap_pos[index].flatten(1), sim.mocap_quat[index].flatten(1)]
        return torch.cat(parts, dim=1).to("cpu", torch.float64).numpy()

    def model_fields(self, ids: np.ndarray) -> dict[str, np.ndarray]:
        """Name -> (len(ids), ...) per-world field values, in the model's dtype and shape."""
        index = torch.as_tensor(ids, dtype=torch.long)
        return {name: view[index.to(view.device)].cpu().numpy().astype(self._bases[name].dtype).reshape(
            (len(ids),) + self._bases[name].shape) for name, view in self.fields.items()}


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


def start_server(setup: dict) -> tuple[subprocess.Popen, Connection]:
    """`python -m isaacgym_envs.viewer_studio FD` (not multiprocessing: its spawn would re-import the training's
    main module), talking over one end of a socket pair; `setup` (the model and settings) is its first message."""
    ours, theirs = socket.socketpair()
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(filter(None, [str(ROOT), os.environ.get("PYTHONPATH")])),
               PYTHONUNBUFFERED="1")  # Studio's own lines (the port it picked) before the run's next ones
    with theirs:
        process = subprocess.Popen([sys.executable, "-m", "isaacgym_envs.viewer_studio", str(theirs.fileno())],
                                   pass_fds=(theirs.fileno(),), env=env, stdin=subprocess.DEVNULL)
    conn = Connection(ours.detach())
    try:
        conn.send(setup)
    except OSError:  # it ended already: started() reports it
        pass
    return process, conn


def model_bytes(model: mujoco.MjModel) -> bytes:
    """The compiled model as MJB (a task's model may be built from a spec, with no file to load again)."""
    buffer = np.empty(mujoco.mj_sizeModel(model), np.uint8)
    mujoco.mj_saveModel(model, None, buffer)
    return buffer.tobytes()


class BrowserViewer:
    """`viewer=web`: MuJoCo Studio's server in a child process, sent the shown worlds after control steps
    (`after_step`) without waiting for it; a server that dies leaves the run going (one warning line)."""

    def __init__(self, task: Any, cfg: ViewerConfig, playback: bool) -> None:
        check_port(cfg)
        self.task, self.cfg = task, cfg
        self.worlds = TaskRows(task)
        self.period = 0.0 if playback else 1.0 / cfg.fps  # s between sends
        self.hold = task.dt if playback and cfg.realtime else 0.0  # s each playback step lasts at least
        shown = max(1, min(cfg.worlds, task.num_envs))
        self.ids, self.active, self.pending = np.arange(shown), 0, False  # what the page shows; an update undrawn
        self.selected: list[int] = []  # active worlds the page selected, in order (printed, and read by tests)
        self.sends, self.dropped, self.send_seconds = 0, 0, 0.0  # what the updates cost the run
        self._last = 0.0
        self.process, self.conn = start_server({
            "model": model_bytes(task.mj_model), "nsim": task.num_envs, "shown": shown,
            "fields": list(self.worlds.fields), "title": f"isaacgym_envs {task.cfg.name}", "port": cfg.port,
            "private": cfg.private, "frame_s": self.period})
        self.opened = time.perf_counter()
        if not self._started():
            return
        self._send()
        print(f"viewer: MuJoCo Studio at http://localhost:{cfg.port or '<port above>'}/ ({task.num_envs} worlds, "
              f"{shown} shown; " + ("every control step" if playback else f"{cfg.fps:g} updates/s") +
              (", per-world fields " + ", ".join(self.worlds.fields) if self.worlds.fields else "") +
              f"; server process {self.process.pid})", flush=True)

    def _started(self) -> bool:
        """Wait for the server to listen; False (the warning printed, the viewer off) if it ends or hangs."""
        try:
            if self.conn.poll(START_S) and self.conn.recv() == ("started",):
                return True
        except (EOFError, OSError):
            pass
        self._lost()
        return False

    def _receive(self) -> None:
        """The server's messages so far: selections (printed) and the worlds its page shows (sent next)."""
        while self.conn is not None and self.conn.poll(0):
            kind, *rest = self.conn.recv()
            if kind == "selected":
                self.active = rest[0]
                self.selected.append(self.active)
                print(f"viewer: world {self.active} selected", flush=True)
            elif kind == "shown":
                self.ids, self.active, self.pending = np.asarray(rest[0]), rest[1], False

    def _send(self) -> None:
        start = time.perf_counter()
        ids = np.union1d(self.ids, [self.active]).tolist()
        rows, fields = self.worlds.rows(ids), self.worlds.model_fields(ids)
        lines, arrows = world_lines(self.task, self.active)
        self.conn.send({"rows": dict(zip(ids, rows)),
                        "fields": {name: dict(zip(ids, values)) for name, values in fields.items()},
                        "info": (self.active, tuple(lines), tuple(arrows))})
        self.pending = True
        self.sends += 1
        self.send_seconds += time.perf_counter() - start

    def after_step(self) -> None:
        if self.conn is None:
            return
        now = time.perf_counter()
        if now - self._last < self.period:
            return
        if self.hold and now - self._last < self.hold:
            time.sleep(self.hold - (now - self._last))
        self._last = time.perf_counter()
        try:
            self._receive()
            if self.pending:  # the server has not drawn the last update: this one is dropped
                self.dropped += 1
            else:
                self._send()
        except (EOFError, OSError):
            self._lost()

    def _lost(self) -> None:
        code = self.process.poll()
        state = "no answer" if code is None else f"exit code {code}"
        print(f"warning: the web viewer's server process stopped ({state}); the run goes on without it", flush=True)
        self.close()

    def close(self) -> None:
        conn, self.conn = self.conn, None
        if conn is None:
            return
        share = self.send_seconds / max(time.perf_counter() - self.opened, 1e-9)
        print(f"viewer: {self.sends} updates sent, {1e3 * self.send_seconds / max(self.sends, 1):.2f} ms each, "
              f"{share:.2%} of the run's time since the viewer opened ({self.dropped} dropped while the page was "
              f"behind)", flush=True)
        try:
            conn.send(None)
        except OSError:  # it ended already
            pass
        conn.close()
        self._reap()

    def _reap(self) -> None:
        """Wait for the server process to exit, then terminate (and last kill) it: no zombie, no hang."""
        for stop in (None, self.process.terminate, self.process.kill):
            if stop is not None:
                stop()
            try:
                self.process.wait(timeout=STOP_S)
                return
            except subprocess.TimeoutExpired:
                continue
