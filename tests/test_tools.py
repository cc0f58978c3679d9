"""Run tooling on the CPU: progress lines, offline wandb, MP4 capture (training and playback), viewer fallback,
summary plot and the `check` pre-flight."""

from __future__ import annotations

import glob
import io
import json
import os
import struct
import subprocess
import sys
import time

import imageio
import pytest

from conftest import ROOT, run_train

TRAIN_EPOCHS = 3
VIDEO_FREQ, VIDEO_LEN = 20, 8  # training clips: 8 frames every 20 control steps (horizon 16: one per epoch)


def count_frames(path: str) -> int:
    """Decode the MP4 and count its frames."""
    reader = imageio.get_reader(path)
    try:
        return sum(1 for _ in reader)
    finally:
        reader.close()


def wandb_records(run_file: str) -> list:
    """The protobuf records of an offline `.wandb` file (LevelDB log format after a 7-byte W&B header)."""
    from wandb.proto import wandb_internal_pb2

    data = open(run_file, "rb").read()
    assert data[:4] == b":W&B", data[:8]
    block, pos, pending, records = 32768, 7, b"", []
    while pos + 7 <= len(data):
        if block - pos % block < 7:  # a block's tail too short for a header is padding
            pos += block - pos % block
            continue
        length, kind = struct.unpack_from("<HB", data, pos + 4)
        chunk = data[pos + 7:pos + 7 + length]
        pos += 7 + length
        if kind in (1, 2):  # FULL, FIRST
            pending = chunk
        elif kind in (3, 4):  # MIDDLE, LAST
            pending += chunk
        if kind in (1, 4):
            record = wandb_internal_pb2.Record()
            record.ParseFromString(pending)
            records.append(record)
    return records


def wandb_history(run_dir, rows_expected: int = 0, timeout_s: float = 20.0) -> list[dict]:
    """The history rows of the run's offline `.wandb` file. wandb's service process may still be flushing the file
    after `finish()` returns, so this re-reads it until `rows_expected` rows are there (or `timeout_s` passes)."""
    deadline = time.monotonic() + timeout_s
    while True:
        rows = _wandb_history_once(run_dir)
        if len(rows) >= rows_expected or time.monotonic() > deadline:
            return rows
        time.sleep(0.5)


def _wandb_history_once(run_dir) -> list[dict]:
    runs = glob.glob(str(run_dir / "wandb" / "offline-run-*" / "run-*.wandb"))
    assert len(runs) == 1, runs
    rows = []
    for record in wandb_records(runs[0]):
        if record.WhichOneof("record_type") != "history":
            continue
        row: dict = {}
        for item in record.history.item:
            keys, value = ([item.key] if item.key else list(item.nested_key)), json.loads(item.value_json)
            if len(keys) == 1:
                row[keys[0]] = value
            else:  # media: (key, field)
                row.setdefault(keys[0], {})[keys[-1]] = value
        rows.append(row)
    return rows


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    """One short Cartpole run with offline wandb and video capture; (run dir, finished process)."""
    run_dir = tmp_path_factory.mktemp("tools") / "train"
    with pytest.MonkeyPatch.context() as env:
        env.setenv("WANDB_MODE", "offline")
        env.delenv("WANDB_API_KEY", raising=False)
        proc = run_train("task=Cartpole", "num_envs=16", f"max_iterations={TRAIN_EPOCHS}",
                         "train.params.config.save_best_after=1", "wandb_activate=True", "wandb_project=ci",
                         "capture_video=True", f"capture_video_freq={VIDEO_FREQ}", f"capture_video_len={VIDEO_LEN}",
                         f"hydra.run.dir={run_dir}", timeout=600)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    return run_dir, proc


def test_progress_line_in_non_tty_output(trained):
    _, proc = trained
    lines = [line for line in proc.stdout.splitlines() if line.startswith("epoch ") and " steps/s | " in line]
    assert [line.split(" | ")[0] for line in lines] == [f"epoch {e}/{TRAIN_EPOCHS}" for e in range(1, 4)], lines
    assert "| reward " in lines[-1] and "| length " in lines[-1] and "| ETA 0:00:00" in lines[-1]
    assert not any(line.startswith("fps step:") for line in proc.stdout.splitlines())  # rl_games': verbose=True


def test_summary_png_written(trained):
    run_dir, _ = trained
    png = run_dir / "summary.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert imageio.v3.imread(png).ndim == 3


def test_offline_wandb_run_has_the_scalars_and_videos(trained):
    run_dir, proc = trained
    assert "wandb sync " in proc.stdout
    rows = wandb_history(run_dir)
    logged = {key for row in rows for key in row}
    for key in ("episode/reward_mean", "episode/length_mean", "losses/a_loss", "performance/step_fps",
                "reward_terms/alive", "videos/train"):
        assert key in logged, sorted(logged)
    steps = [row["_step"] for row in rows]
    assert steps == sorted(steps) and len(set(steps)) == len(steps)
    assert [row["_step"] for row in rows if "losses/a_loss" in row] == [0, 256, 512]  # env steps, 16 envs x 16
    videos = [row["videos/train"] for row in rows if "videos/train" in row]
    assert len(videos) == TRAIN_EPOCHS and all(video["_type"] == "video-file" for video in videos)
    run_file = glob.glob(str(run_dir / "wandb" / "offline-run-*" / "run-*.wandb"))[0]
    run_record = next(r.run for r in wandb_records(run_file) if r.WhichOneof("record_type") == "run")
    config = {item.key: json.loads(item.value_json) for item in run_record.config.update}
    assert config["num_envs"] == 16 and config["task"]["name"] == "Cartpole"  # the resolved run config
    media = glob.glob(str(run_dir / "wandb" / "offline-run-*" / "files" / "media" / "videos" / "**" / "*.mp4"),
                      recursive=True)
    assert len(media) == len(glob.glob(str(run_dir / "videos" / "*.mp4"))) > 0


def test_training_videos_have_the_configured_length(trained):
    run_dir, _ = trained
    videos = sorted(glob.glob(str(run_dir / "videos" / "rl-video-step-*.mp4")))
    total_steps = TRAIN_EPOCHS * 16  # horizon_length 16 control steps per epoch
    expected_starts = list(range(0, total_steps, VIDEO_FREQ))
    assert sorted(int(v.rsplit("-", 1)[1][:-4]) for v in videos) == expected_starts
    for video in videos:
        assert count_frames(video) == VIDEO_LEN, video


def test_playback_capture_video_writes_mp4_with_expected_frames(trained, tmp_path):
    run_dir, _ = trained
    proc = run_train("task=Cartpole", "test=True", f"checkpoint={run_dir / 'nn' / 'Cartpole.pth'}", "num_envs=4",
                     "test_steps=30", "capture_video=True", "capture_video_freq=20", "capture_video_len=12",
                     f"hydra.run.dir={tmp_path / 'play'}", timeout=600)
    assert proc.returncode == 0, proc.stderr[-3000:]
    videos = tmp_path / "play" / "videos"
    # clips start at steps 0 and 20; the second is cut at the end of the 30-step playback
    assert count_frames(str(videos / "play-video-step-0.mp4")) == 12
    assert count_frames(str(videos / "play-video-step-20.mp4")) == 10
    assert sorted(os.listdir(videos)) == ["play-video-step-0.mp4", "play-video-step-20.mp4"]


def test_viewer_without_display_prints_note_and_exits_normally(trained, tmp_path):
    run_dir, _ = trained
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    proc = subprocess.run(
        [sys.executable, "train.py", "task=Cartpole", "test=True", f"checkpoint={run_dir / 'nn' / 'Cartpole.pth'}",
         "num_envs=4", "test_steps=10", "headless=False", "sim_device=cpu", "rl_device=cpu",
         f"hydra.run.dir={tmp_path / 'viewer'}"],
        cwd=ROOT, env=env, capture_output=True, text=True, timeout=600,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert proc.stdout.count("note: no display available for the viewer; running headless") == 1
    assert "playback:" in proc.stdout


def test_viewer_open_without_display_returns_none(cartpole, monkeypatch, capsys):
    from isaacgym_envs.render import NO_DISPLAY_NOTE, Viewer

    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    assert Viewer.open(cartpole) is None
    assert capsys.readouterr().out.strip() == NO_DISPLAY_NOTE


def test_progress_formats_and_counts_from_a_resumed_epoch():
    from isaacgym_envs.rl.progress import TrainingProgress

    out = io.StringIO()
    progress = TrainingProgress(max_epochs=10, stream=out, every=5)
    assert not progress.live  # StringIO is not a terminal
    stats = progress.update(epoch=4, frames=4000, epoch_frames=1000, elapsed_s=2.0, reward=-3.21, length=40.0,
                            running=True)
    assert stats.steps_per_s == pytest.approx(500.0) and stats.warming_up  # no ETA from the compiling epoch
    progress.update(epoch=5, frames=5000, epoch_frames=1000, elapsed_s=3.0, reward=12.34, length=56.0)
    progress.update(epoch=6, frames=6000, epoch_frames=1000, elapsed_s=4.0, reward=12.34, length=56.0)
    assert out.getvalue().splitlines() == [
        # first epoch of this process (a resumed run: epoch 4); no episode had finished yet
        "epoch 4/10 | 500 steps/s | no episode finished yet: running reward -3.2, length 40 | "
        "ETA ? (first epoch compiles kernels)",
        "epoch 5/10 | 1,000 steps/s | reward 12.3 | length 56 | ETA 0:00:05",  # every 5th; 5 epochs x 1 s
    ]


def test_progress_live_bar_renders_on_a_terminal():
    from isaacgym_envs.rl.progress import TrainingProgress

    out = io.StringIO()
    progress = TrainingProgress(max_epochs=3, stream=out, live=True)
    progress.start()
    for epoch in (1, 2, 3):
        progress.update(epoch=epoch, frames=100 * epoch, epoch_frames=100, elapsed_s=0.1 * epoch, reward=1.0,
                        length=2.0)
    progress.close()
    assert "3/3" in out.getvalue() and "steps/s" in out.getvalue()


def test_wandb_without_api_key_goes_offline(tmp_path, monkeypatch, capsys):
    from isaacgym_envs.rl.wandb_logger import WandbLogger

    for name in ("WANDB_MODE", "WANDB_API_KEY"):
        monkeypatch.delenv(name, raising=False)
    (tmp_path / "netrc").write_text("")
    monkeypatch.setenv("NETRC", str(tmp_path / "netrc"))
    monkeypatch.setenv("WANDB_CONFIG_DIR", str(tmp_path / "wandb_config"))
    logger = WandbLogger.start(run_dir=str(tmp_path), config={"seed": 1}, project="ci")
    assert logger is not None and logger.offline
    logger.log({"a": 1.0}, step=0)
    logger.log({"a": 2.0, "b/iter": 5.0}, step=10)
    logger.finish()
    out = capsys.readouterr().out
    assert "no API key" in out and "wandb sync " in out
    rows = wandb_history(tmp_path, rows_expected=2)
    assert [(row["_step"], row["a"]) for row in rows] == [(0, 1.0), (10, 2.0)]
    assert all("b/iter" not in row for row in rows)


def test_wandb_failures_never_raise(capsys):
    from isaacgym_envs.rl.wandb_logger import WandbLogger

    class BrokenRun:
        def log(self, *args, **kwargs):
            raise ConnectionError("network gone")

        def finish(self):
            raise ConnectionError("network gone")

    logger = WandbLogger(BrokenRun(), offline=False)
    logger.log({"a": 1.0}, step=0)
    logger.log({"a": 2.0}, step=1)  # flushes step 0: the failure turns the logger off
    logger.log_video("missing.mp4")
    logger.finish()
    assert logger.run is None
    assert capsys.readouterr().out.count("continuing without wandb") == 1


@pytest.mark.parametrize(("physics", "engine_lines"), [
    ("warp", ("physics: MuJoCo Warp", "contacts: peak", "constraint rows: peak")),
    ("mujoco", ("physics: MuJoCo C, ", "MuJoCo C grows its arena")),
])
def test_check_reports_ok_with_measured_throughput(capsys, physics, engine_lines):
    from isaacgym_envs.check import main

    code = main(["task=Cartpole", "num_envs=8", "sim_device=cpu", "rl_device=cpu", "check_seconds=0.5",
                 f"physics={physics}"])
    out = capsys.readouterr().out
    assert code == 0, out
    assert out.rstrip().endswith("OK")
    for text in ("dt: physics", "env steps/s measured", "GPU memory: n/a", *engine_lines,
                 "buffer overflow: 0 world resets"):
        assert text in out, out


def test_check_lists_problems(capsys):
    from isaacgym_envs.check import main

    assert main(["task=Cartpole", "num_envs=0", "sim_device=cpu"]) == 1
    out = capsys.readouterr().out
    assert "PROBLEMS (1):" in out and "num_envs=0 is not allowed" in out


def test_check_reports_buffer_overflow(capsys):
    """njmax=4 is far below what a falling humanoid needs: rows are dropped and the overflow bits get set."""
    from isaacgym_envs.check import main

    code = main(["task=Humanoid", "num_envs=4", "sim_device=cpu", "rl_device=cpu", "task.sim.njmax=4",
                 "check_seconds=0.3", "physics=warp"])  # MuJoCo Warp's fixed buffers
    out = capsys.readouterr().out
    assert code == 1, out
    assert "PROBLEMS" in out and "constraint rows exceeded njmax=4" in out
    assert "contact/constraint buffer" in out.split("PROBLEMS")[1]


def test_wandb_without_network_falls_back_to_offline(tmp_path, monkeypatch, capsys):
    """An API key but no reachable server (a refused port): the online start gives up and the run logs offline."""
    from isaacgym_envs.rl.wandb_logger import WandbLogger

    monkeypatch.delenv("WANDB_MODE", raising=False)
    monkeypatch.setenv("WANDB_API_KEY", "x" * 40)
    monkeypatch.setenv("WANDB_BASE_URL", "http://127.0.0.1:9")
    monkeypatch.setenv("WANDB_CONFIG_DIR", str(tmp_path / "wandb_config"))
    logger = WandbLogger.start(run_dir=str(tmp_path), config={"seed": 1}, project="ci", init_timeout_s=3)
    assert logger is not None and logger.offline
    logger.log({"a": 1.0}, step=0)
    logger.finish()
    out = capsys.readouterr().out
    assert "wandb could not start online" in out and "wandb sync " in out
    assert [row["a"] for row in wandb_history(tmp_path, rows_expected=1)] == [1.0]
