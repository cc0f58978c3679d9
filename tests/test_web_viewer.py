"""viewer=web: MuJoCo Studio's browser client fed by a task's worlds (isaacgym_envs/viewer_web.py, docs/viewer.md).

The browser test plays the shipped Ant policy back with viewer=web and loads the page in headless Chromium
(tests/chromium.py): the scene must show the model, and a click on the World panel's "next world" must reach the
run (which prints the selection) and change what the page draws. Set WRITE_DOC_IMAGES=1 to save its screenshot as
docs/images/web_viewer.png (the one docs/viewer.md shows).
"""

from __future__ import annotations

import io
import os
import socket
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

from benchmarks.viewer import free_port, model_pixels
from isaacgym_envs.utils.errors import ConfigError

from conftest import ROOT, make_task

CHROMIUM_MISSING = ("headless Chromium is needed for the web viewer's browser test: apt-get install -y chromium "
                    "(Debian's package; .ci/run installs it), or set CHROMIUM=<path of a chromium binary>")
NEXT_WORLD = (137, 83)  # the World panel's "next world" button, where Studio places the panel (12, 40)


def image(png: bytes) -> np.ndarray:
    from PIL import Image

    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), dtype=np.int16)


def thread_niceness(pid: int) -> dict[int, int]:
    """Thread id -> niceness of process `pid`'s threads (field 19 of /proc/PID/task/TID/stat)."""
    nice = {}
    for tid in os.listdir(f"/proc/{pid}/task"):
        with open(f"/proc/{pid}/task/{tid}/stat") as f:
            nice[int(tid)] = int(f.read().rsplit(")", 1)[1].split()[16])
    return nice


def listeners(port: int, pids: list[int]) -> set[int]:
    """Those of `pids` that hold a socket listening on TCP `port` (/proc/net/tcp*: state 0A, inode in column 10)."""
    inodes = set()
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        with open(table) as f:
            for row in f.readlines()[1:]:
                fields = row.split()
                if fields[1].endswith(f":{port:04X}") and fields[3] == "0A":
                    inodes.add(f"socket:[{fields[9]}]")
    held = set()
    for pid in pids:
        for fd in os.listdir(f"/proc/{pid}/fd"):
            try:
                if os.readlink(f"/proc/{pid}/fd/{fd}") in inodes:
                    held.add(pid)
            except OSError:  # closed meanwhile
                pass
    return held


def server_pid(lines: list[str]) -> int:
    """The Studio server's process id, as the start-up banner names it."""
    banner = next(line for line in lines if line.startswith("viewer: MuJoCo Studio at"))
    return int(banner.rsplit("server process ", 1)[1].rstrip(")\n"))


class Playback:
    """`train.py test=True viewer=web` in a child process, its output collected line by line."""

    def __init__(self, port: int, run_dir: str) -> None:
        self.lines: list[str] = []
        self.process = subprocess.Popen(
            [sys.executable, "train.py", "task=Ant", "test=True", "checkpoint=assets/policies/Ant.pth", "num_envs=8",
             "viewer=web", f"viewer.port={port}", "test_steps=100000", "sim_device=cpu", "rl_device=cpu",
             "headless=True", f"hydra.run.dir={run_dir}"],
            cwd=ROOT, env=dict(os.environ, PYTHONUNBUFFERED="1"), stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT, text=True)
        threading.Thread(target=lambda: self.lines.extend(self.process.stdout), daemon=True).start()

    def wait_for(self, text: str, timeout: float) -> None:
        deadline = time.monotonic() + timeout
        while not any(text in line for line in self.lines):
            if self.process.poll() is not None or time.monotonic() > deadline:
                raise AssertionError(f"no {text!r} from the playback:\n{''.join(self.lines[-30:])}")
            time.sleep(0.2)

    def stop(self) -> None:
        self.process.terminate()
        self.process.wait(timeout=60)


def test_web_viewer_page_draws_the_worlds_and_selects_another(tmp_path):
    from chromium import CHROMIUM, Chromium

    if not os.path.exists(CHROMIUM):
        pytest.fail(CHROMIUM_MISSING)
    port = free_port()
    playback = Playback(port, str(tmp_path / "run"))
    try:
        playback.wait_for(f"viewer: MuJoCo Studio at http://localhost:{port}/", timeout=300)
        with Chromium() as browser:
            browser.open(f"http://localhost:{port}/")
            deadline, shot = time.monotonic() + 180, None
            while time.monotonic() < deadline:  # the WASM client loads, fetches the model and draws (SwiftShader)
                time.sleep(2)
                shot = image(browser.screenshot())
                if browser.evaluate("document.title") == "MuJoCo Web Viewer" and model_pixels(shot) > 2000:
                    break
            assert shot is not None and model_pixels(shot) > 2000, (
                f"the page shows no Ant ({model_pixels(shot)} body-coloured pixels; title "
                f"{browser.evaluate('document.title')!r})")
            assert shot.std() > 20  # a drawn scene and panels, not a blank or one-colour error page
            server = server_pid(playback.lines)  # Studio runs in a child process that yields the cores to training
            assert set(thread_niceness(playback.process.pid).values()) == {0}
            assert set(thread_niceness(server).values()) == {10}
            assert listeners(port, [playback.process.pid, server]) == {server}
            png = browser.screenshot()
            (tmp_path / "web_viewer.png").write_bytes(png)
            if os.environ.get("WRITE_DOC_IMAGES") == "1":
                (ROOT / "docs" / "images" / "web_viewer.png").write_bytes(png)
            before = image(png)
            browser.click(*NEXT_WORLD)
            playback.wait_for("viewer: world 1 selected", timeout=30)
            time.sleep(3)
            after = image(browser.screenshot())
            (tmp_path / "web_viewer_world1.png").write_bytes(browser.screenshot())
        panel = (slice(44, 62), slice(12, 190))  # the World panel's title: "World 0" -> "World 1"
        assert np.abs(after[panel] - before[panel]).sum() > 0
        assert model_pixels(after) > 2000
    finally:
        playback.stop()


def test_task_rows_copy_the_shown_worlds_on_either_engine():
    """TaskRows are the Simulation's qpos of the asked worlds, on MuJoCo C and MuJoCo Warp alike."""
    import torch

    from isaacgym_envs.viewer_web import TaskRows

    for physics in ("mujoco", "warp"):
        task = make_task("Cartpole", 4, f"physics={physics}")
        try:
            task.reset()
            task.step(torch.rand(4, task.num_actions) * 2 - 1)
            np.testing.assert_array_equal(TaskRows(task).rows([1, 3]), task.sim.qpos[[1, 3]].double().cpu().numpy())
        finally:
            task.close()


def test_the_server_answers_studio_from_the_rows_received(ant):
    """ReceivedWorlds (the server's BatchSource) gives Studio the rows last sent, the model's pose for worlds never
    sent, mirrors the active world into the viewer's MjData, and tells the training which world the page selected."""
    import mujoco

    from isaacgym_envs.viewer_studio import ReceivedWorlds, load_model
    from isaacgym_envs.viewer_web import TaskRows, model_bytes

    sent: list = []
    model = load_model(model_bytes(ant.mj_model))
    worlds = ReceivedWorlds(model, nsim=8, shown=2, fields=[], conn=type("Conn", (), {"send": sent.append})())
    assert (worlds.nsim, worlds.default_shown_nsim, worlds.active_sim) == (8, 2, 0)
    rows = TaskRows(ant).rows([2, 5])
    worlds.receive({"rows": {2: rows[0], 5: rows[1]}, "fields": {}})
    states, _ = worlds.states(model, np.array([5, 6]))
    np.testing.assert_array_equal(states, [rows[1], model.qpos0])
    data = mujoco.MjData(model)
    worlds.set_active_sim(2, model, data)
    np.testing.assert_array_equal(data.qpos, rows[0])
    assert worlds.active_sim == 2 and sent == [("selected", 2)] and worlds.shown_ids.tolist() == [5, 6]


def test_a_training_holds_the_pages_frames_to_viewer_fps(monkeypatch):
    """In a training the server draws the page's UI frames and streams the scene state at viewer.fps, not Studio's
    60 a second (what a page that controls the UI cost the training's core); playback keeps Studio's rate."""
    from mujoco.studio import web_viewer

    from isaacgym_envs.config.viewer import ViewerConfig
    from isaacgym_envs.viewer_studio import WorldPanel, pace_state_stream

    def frames_per_second(panel: WorldPanel, frames: int = 6) -> float:
        start = time.monotonic()
        for _ in range(frames):
            panel._pace()
        return (frames - 1) / (time.monotonic() - start)

    assert frames_per_second(WorldPanel(frame_s=1.0 / ViewerConfig(fps=20).fps)) < 21
    assert frames_per_second(WorldPanel(frame_s=0.0)) > 1000
    studio_period = web_viewer._STATE_FRAME_PERIOD
    monkeypatch.setattr(web_viewer, "_STATE_FRAME_PERIOD", studio_period)
    pace_state_stream(0.0)
    assert web_viewer._STATE_FRAME_PERIOD == studio_period
    pace_state_stream(0.1)
    assert web_viewer._STATE_FRAME_PERIOD == 0.1


def test_the_studio_server_runs_in_a_child_process_that_close_ends(ant, capsys):
    """The training process holds no Studio thread and no listening socket; close() ends the server, and a server
    that dies leaves the run going with one warning line."""
    import threading

    import torch

    from isaacgym_envs.config.viewer import ViewerConfig
    from isaacgym_envs.viewer_web import BrowserViewer

    threads, port = threading.active_count(), free_port()
    for kill in (False, True):
        viewer = BrowserViewer(ant, ViewerConfig(kind="web", port=port), playback=False)
        server = viewer.process.pid
        assert server != os.getpid() and viewer.process.poll() is None
        deadline = time.monotonic() + 60
        while not listeners(port, [os.getpid(), server]) and time.monotonic() < deadline:  # Studio binds in a thread
            time.sleep(0.2)
        assert threading.active_count() == threads and listeners(port, [os.getpid(), server]) == {server}
        assert set(thread_niceness(server).values()) == {10}
        assert viewer.period == 0.1  # the server's UI frames and state stream follow it (viewer.fps 10)
        if kill:
            viewer.process.kill()
            viewer.process.wait()
        for _ in range(20):
            ant.step(torch.zeros(8, ant.num_actions))
            viewer.after_step()
            time.sleep(0.02)
        viewer.close()
        assert viewer.process.returncode == (-9 if kill else 0)
    out = capsys.readouterr().out
    assert out.count("warning: the web viewer's server process stopped (exit code -9); the run goes on") == 1
    assert out.count("updates sent") == 2


def test_viewer_settings_are_checked_in_one_line():
    from isaacgym_envs.config.viewer import ViewerConfig

    with pytest.raises(ConfigError, match=r"^viewer='webb' is not allowed; allowed: gl, web$"):
        ViewerConfig(kind="webb")
    with pytest.raises(ConfigError, match=r"^viewer.host='10.0.0.1' is not allowed; allowed: 127.0.0.1, localhost"):
        ViewerConfig(kind="web", host="10.0.0.1")
    with pytest.raises(ConfigError, match=r"^viewer.fps=0 is not allowed: it must be > 0$"):
        ViewerConfig(kind="web", fps=0)


def test_a_web_viewer_key_without_viewer_web_names_the_option():
    """`viewer.port=9000` alone (the default viewer=gl has no port): the line says which option has the key."""
    from isaacgym_envs.api import compose

    line = (r"^Unknown config key 'viewer.port' \(cfg/viewer/gl.yaml\). 'port' is a key of viewer=web "
            r"\(cfg/viewer/web.yaml\): add viewer=web. Allowed here: kind$")
    with pytest.raises(ConfigError, match=line):
        compose(["viewer.port=9000"])
    assert compose(["viewer=web", "viewer.port=9000"]).top.viewer.port == 9000


def test_a_port_in_use_is_one_line():
    from isaacgym_envs.config.viewer import ViewerConfig
    from isaacgym_envs.viewer_web import check_port

    with socket.socket() as held:
        held.bind(("127.0.0.1", 0))
        held.listen()
        port = held.getsockname()[1]
        with pytest.raises(ConfigError, match=rf"^viewer.port={port} is in use on 127.0.0.1 .*viewer.port=0 for"):
            check_port(ViewerConfig(kind="web", port=port))
    check_port(ViewerConfig(kind="web", port=port))  # free again


def test_a_machine_without_mujoco_studio_gets_one_line():
    code = ("import sys; sys.modules['mujoco.studio'] = None\n"
            "from isaacgym_envs.utils.errors import ConfigError\n"
            "try:\n    import isaacgym_envs.viewer_web\nexcept ConfigError as error:\n    print(error)\n")
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert out.stdout.startswith("viewer=web needs MuJoCo Studio (import of mujoco.studio halted"), out
    assert "pip install 'mujoco-studio==" in out.stdout and out.stdout.count("\n") == 1
