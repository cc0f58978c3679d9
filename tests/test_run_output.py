"""What a run writes and prints: run dirs and the runs/<experiment> link, storage mishaps (a file in the way, a
read-only or full disk) as one line with no litter, one console line per epoch, progress, checkpoint names."""

from __future__ import annotations

import errno
import io
import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest
import torch
from omegaconf import OmegaConf

from conftest import ROOT

TRAIN = str(ROOT / "train.py")
CPU = ("sim_device=cpu", "rl_device=cpu", "headless=True")
NEVER_ENDS = ("task.env.maxPoleAngle=100", "task.env.resetDist=1000")  # Cartpole episodes last the full 500 steps
RL_GAMES_NOISE = ("fps step:", "self.seed = ", "seq_length:", "saving next best rewards", "=> saved checkpoint",
                  "Started to train", "build mlp", "RunningMeanStd", "MAX EPOCHS NUM")


def train(cwd: Path, *overrides: str, prelude: str = "", timeout: float = 300) -> subprocess.CompletedProcess:
    """`python <checkout>/train.py task=Cartpole <overrides>` run from `cwd` (so `runs/` is `cwd/runs`); `prelude`
    is Python run first in the same process (to fake a full disk or a read-only mount)."""
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    command = [sys.executable, TRAIN, "task=Cartpole", *CPU, *overrides]
    if prelude:
        launcher = (f"import os, runpy, sys\n{prelude}\nsys.argv = sys.argv[1:]\n"
                    "sys.path.insert(0, os.path.dirname(sys.argv[0]))  # as `python train.py` would\n"
                    "runpy.run_path(sys.argv[0], run_name='__main__')")
        command = [sys.executable, "-c", launcher, *command[1:]]
    return subprocess.run(command, cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)


def assert_one_line_error(proc: subprocess.CompletedProcess, code: int, *expected: str) -> str:
    assert proc.returncode == code, proc.stdout[-2000:] + proc.stderr[-2000:]
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    assert "Traceback" not in proc.stdout + proc.stderr
    for text in expected:
        assert text in lines[0], lines[0]
    return lines[0]


# Item 4 (and 7, 11): a run where no episode finishes, then its playback through runs/<experiment>.

@pytest.fixture(scope="module")
def unfinished(tmp_path_factory):
    """3 epochs x 16 steps of Cartpole whose episodes last 500 steps: none finishes (as ShadowHand's 5 epochs)."""
    cwd = tmp_path_factory.mktemp("unfinished")
    proc = train(cwd, "num_envs=16", "max_iterations=3", *NEVER_ENDS)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    return cwd, proc


def test_run_with_no_finished_episode_labels_running_returns(unfinished):
    cwd, proc = unfinished
    out = proc.stdout
    assert "n/a" not in out and "inf" not in out, out
    epochs = [line for line in out.splitlines() if line.startswith("epoch ")]
    assert len(epochs) == 3 and all("| no episode finished yet: running reward " in line for line in epochs), epochs
    assert "training finished: 3 epochs, 768 env steps" in out
    assert "no episode finished yet, so no episode reward: mean running reward " in out
    (run_dir,) = [p for p in (cwd / "runs").iterdir() if not p.is_symlink()]
    assert sorted(p.name for p in (run_dir / "nn").iterdir()) == ["last_Cartpole_ep_3.pth"]  # no _rew_-inf
    assert (run_dir / "summary.png").stat().st_size > 0  # plotted although no episode finished


def test_default_output_is_one_line_per_epoch_without_rl_games_noise(unfinished):
    _, proc = unfinished
    for noise in RL_GAMES_NOISE:
        assert noise not in proc.stdout, noise
    assert proc.stderr == ""
    lines = proc.stdout.strip().splitlines()
    # physics=auto (the default) names the engine it picked on the CPU in one line first.
    assert lines.pop(0).startswith("note: physics=auto on the CPU: MuJoCo C"), lines
    assert [line.split(" | ")[0] for line in lines[:3]] == ["epoch 1/3", "epoch 2/3", "epoch 3/3"], lines
    assert lines[0].endswith("ETA ? (first epoch compiles kernels)")  # item 8: no ETA from the compiling epoch
    assert len(lines) <= 3 + 5, lines  # the epochs, then the end-of-run summary (finished, checkpoints, link, ...)


def test_latest_link_and_playback_of_zero_finished_episodes(unfinished):
    cwd, _ = unfinished
    link = cwd / "runs" / "Cartpole"
    assert link.is_symlink() and os.readlink(link).startswith("Cartpole_")  # relative, to this run's dir
    play = train(cwd, "test=True", "checkpoint=runs/Cartpole/nn/last_Cartpole_ep_3.pth", "num_envs=16",
                 "test_steps=5", *NEVER_ENDS)
    assert play.returncode == 0, play.stdout[-3000:] + play.stderr[-3000:]
    (line,) = [line for line in play.stdout.splitlines() if line.startswith("playback:")]
    assert line.startswith("playback: 0 episodes finished in 5 steps x 16 envs; no episode finished, so these are "
                           "running returns of unfinished episodes: mean running reward "), line
    assert "mean episode reward" not in line
    for noise in RL_GAMES_NOISE + ("=> loading checkpoint",):
        assert noise not in play.stdout, noise


# Item 11: runs/<experiment> always names the newest run, replaced atomically.

def test_latest_link_moves_to_the_newest_run_atomically(tmp_path):
    from isaacgym_envs.run_dirs import update_latest_link

    runs = tmp_path / "runs"
    for name in ("Humanoid_2026-01-01_10-00-00", "Humanoid_2026-01-02_10-00-00"):
        (runs / name / "nn").mkdir(parents=True)
        (runs / name / "nn" / "Humanoid.pth").write_text(name)
        assert update_latest_link(str(runs / name), "Humanoid") == str(runs / "Humanoid")
        assert (runs / "Humanoid" / "nn" / "Humanoid.pth").read_text() == name  # the textbook path
    assert sorted(p.name for p in runs.iterdir()) == ["Humanoid", "Humanoid_2026-01-01_10-00-00",
                                                      "Humanoid_2026-01-02_10-00-00"]  # no temporary link left
    assert update_latest_link(str(tmp_path / "my_dir"), "Humanoid") is None  # hydra.run.dir=...: no link made
    (runs / "Ant").mkdir()
    assert update_latest_link(str(runs / "Ant_2026"), "Ant") is None and not (runs / "Ant").is_symlink()


# Item 5: run-dir and disk failures.

def test_run_dir_under_a_file_is_one_line(tmp_path):
    blocker = tmp_path / "notes.txt"
    blocker.write_text("mine")
    proc = train(tmp_path, f"hydra.run.dir={blocker}/run")
    assert_one_line_error(proc, 2, f"cannot create the run dir '{blocker}/run'", f"'{blocker}' is a file")
    assert blocker.read_text() == "mine" and sorted(os.listdir(tmp_path)) == ["notes.txt"]


def test_read_only_run_dir_is_one_line(tmp_path, monkeypatch):
    from isaacgym_envs.run_dirs import OutputError, RunDirCheck, make_run_dir

    runs = tmp_path / "runs"
    runs.mkdir()
    if os.geteuid() != 0:  # a plain user: a folder without write permission
        runs.chmod(0o555)
        cause = f"'{runs}' is not writable (permission denied)"
    else:  # root writes through permissions: a file system mounted read-only it is
        real_statvfs = os.statvfs

        def statvfs(path):
            result = real_statvfs(path)
            if os.path.abspath(path).startswith(str(runs)):
                fields = list(result)
                fields[8] |= os.ST_RDONLY  # f_flag
                return os.statvfs_result(fields)
            return result

        monkeypatch.setattr(os, "statvfs", statvfs)
        cause = f"'{runs}' is on a read-only file system"
    run_dir = runs / "Cartpole_2026-01-01_10-00-00"
    try:
        with pytest.raises(OutputError, match=f"^cannot create the run dir '{run_dir}': {cause}$"):
            make_run_dir(str(run_dir))
        config = OmegaConf.create({"hydra": {"run": {"dir": str(run_dir)}}})
        with pytest.raises(SystemExit) as exit_status:  # what train.py's Hydra callback does before its mkdir
            RunDirCheck().on_run_start(config)
    finally:
        runs.chmod(0o755)
    assert exit_status.value.code == 2
    assert list(runs.iterdir()) == []


DISK_FULL = """
import errno, os, torch
def full_disk_save(obj, f, *args, **kwargs):
    f.write(b"half a checkpoint")  # some bytes reach the disk, then it is full
    raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
torch.save = full_disk_save
"""


def test_disk_full_mid_run_is_one_line_and_leaves_no_partial_checkpoint(tmp_path):
    run_dir = tmp_path / "run"
    proc = train(tmp_path, "num_envs=16", "max_iterations=1", f"hydra.run.dir={run_dir}", prelude=DISK_FULL)
    line = assert_one_line_error(proc, 2, f"cannot write '{run_dir}/nn/", ".pth': no space left on device")
    assert line.startswith("error: ")
    assert list((run_dir / "nn").iterdir()) == []  # neither the checkpoint nor its temporary file


def test_append_line_cuts_a_failed_write_back(tmp_path, monkeypatch):
    import builtins

    from isaacgym_envs.run_dirs import OutputError, append_line

    path = tmp_path / "metrics.jsonl"
    append_line(str(path), '{"epoch": 1}')
    real_open = builtins.open

    class FillsTheDisk:
        def __init__(self, f):
            self.f = f

        def __enter__(self):
            return self

        def __exit__(self, *exc):
            self.f.close()

        def __getattr__(self, name):
            return getattr(self.f, name)

        def write(self, text):
            self.f.write(text[:5])  # part of the line reaches the disk, then it is full
            self.f.flush()
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    with monkeypatch.context() as patch:
        patch.setattr(builtins, "open", lambda *args, **kwargs: FillsTheDisk(real_open(*args, **kwargs)))
        with pytest.raises(OutputError, match="cannot write .*metrics.jsonl': no space left on device"):
            append_line(str(path), '{"epoch": 2}')
    assert path.read_text() == '{"epoch": 1}\n'


# Items 6 and 9: a long CPU run says so once; a second Ctrl-C is one line and exit 130.

def test_long_cpu_run_note_and_second_ctrl_c(tmp_path):
    for attempt in range(3):  # the epoch may end between the two Ctrl-Cs (then it saves and exits 0): try again
        output, code = _interrupt_twice(tmp_path / f"run{attempt}")
        if code != 0:
            break
    assert code == 130, output[-3000:]
    assert "Traceback" not in output and "KeyboardInterrupt" not in output, output[-3000:]
    assert output.strip().splitlines()[-1].startswith("aborted (Ctrl-C) during epoch "), output[-3000:]
    (note,) = [line for line in output.splitlines() if line.startswith("note: on the CPU this run needs about ")]
    assert "of 64 envs x 64 steps" in note and "; max_iterations=" in note, note


def _interrupt_twice(run_dir: Path) -> tuple[str, int]:
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    proc = subprocess.Popen([sys.executable, TRAIN, "task=Cartpole", *CPU, "num_envs=64", "max_iterations=100000",
                             "train.params.config.horizon_length=64", f"hydra.run.dir={run_dir}"],
                            cwd=run_dir.parent, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    lines = []
    try:
        for line in proc.stdout:
            lines.append(line)
            if line.startswith("note: on the CPU"):
                proc.send_signal(signal.SIGINT)
            elif line.startswith("Ctrl-C: saving a checkpoint"):
                proc.send_signal(signal.SIGINT)
                break
        rest, _ = proc.communicate(timeout=120)
    finally:
        proc.kill()
    return "".join(lines) + rest, proc.returncode


def test_progress_eta_leaves_out_the_compiling_epoch_and_notes_long_cpu_runs():
    from isaacgym_envs.rl.progress import CpuRun, TrainingProgress

    out = io.StringIO()
    progress = TrainingProgress(max_epochs=100, stream=out, every=1, cpu=CpuRun(num_envs=4096, horizon=16))
    first = progress.update(epoch=1, frames=65536, epoch_frames=65536, elapsed_s=40.0, reward=1.0, length=9.0)
    assert first.warming_up and out.getvalue().endswith("ETA ? (first epoch compiles kernels)\n")
    second = progress.update(epoch=2, frames=131072, epoch_frames=65536, elapsed_s=56.0, reward=1.0, length=9.0)
    assert second.eta_s == pytest.approx(98 * 16.0)  # 16 s epochs, not (40 + 16) / 2
    lines = out.getvalue().splitlines()
    assert lines[-1] == ("note: on the CPU this run needs about 0:26:08 more (98 epochs of 4096 envs x 16 steps at "
                         "4,096 env steps/s); max_iterations=18 takes about 0:04:48 (Ctrl-C stops a run and saves it)")
    progress.update(epoch=3, frames=196608, epoch_frames=65536, elapsed_s=72.0, reward=1.0, length=9.0)
    assert sum(line.startswith("note:") for line in out.getvalue().splitlines()) == 1  # said once


def test_progress_live_bar_says_compiling_before_the_first_epoch():
    from isaacgym_envs.rl.progress import TrainingProgress

    out = io.StringIO()
    progress = TrainingProgress(max_epochs=3, stream=out, live=True)
    progress.start()
    progress._bar.refresh()
    assert "first epoch: compiling kernels" in out.getvalue()
    progress.close()


# Item 7: one final checkpoint, named like the periodic one of its epoch.

def test_checkpoint_names_have_no_duplicates_and_no_inf():
    from isaacgym_envs.rl.rlgames import checkpoint_file_name

    assert checkpoint_file_name("nn/last_Cartpole_ep_100_rew__491.61133_") == "nn/last_Cartpole_ep_100_rew_491.61133"
    assert checkpoint_file_name("nn/last_Cartpole_ep_100_rew_491.61133") == "nn/last_Cartpole_ep_100_rew_491.61133"
    assert checkpoint_file_name("nn/last_ShadowHand_ep_5_rew_-inf") == "nn/last_ShadowHand_ep_5"
    assert checkpoint_file_name("nn/last_Ant_frame_4096_rew_-inf") == "nn/last_Ant_frame_4096"
    assert checkpoint_file_name("nn/Cartpole") == "nn/Cartpole"
    assert checkpoint_file_name("nn/Cartpole_interrupted_ep_7") == "nn/Cartpole_interrupted_ep_7"


# Item 10: checkpoint=<a directory>, a missing runs/<experiment> path, check task=Antt.

def test_checkpoint_directory_lists_its_checkpoints(tmp_path):
    nn = tmp_path / "run" / "nn"
    nn.mkdir(parents=True)
    for name in ("Cartpole.pth", "last_Cartpole_ep_3.pth"):
        torch.save({"model": {}}, nn / name)
    from isaacgym_envs.rl.checkpoints import load_checkpoint
    from isaacgym_envs.utils.errors import ConfigError

    with pytest.raises(ConfigError) as error:  # train.py prints it as one line, exit 2 (test_train.py checks that)
        load_checkpoint(str(nn))
    message = str(error.value)
    assert message.startswith(f"checkpoint='{nn}' is a directory, not a checkpoint file; the checkpoints in it: ")
    assert f"{nn}/Cartpole.pth" in message and f"{nn}/last_Cartpole_ep_3.pth" in message and "\n" not in message
    with pytest.raises(ConfigError, match="the checkpoints in it: .*nn/Cartpole.pth"):
        load_checkpoint(str(tmp_path / "run"))  # a run dir: its nn/
    for day in (1, 2):  # runs made before runs/<experiment> was a link: the error names the newest
        older = tmp_path / "runs" / f"Cartpole_2026-01-0{day}" / "nn" / "Cartpole.pth"
        older.parent.mkdir(parents=True)
        torch.save({"model": {}}, older)
        os.utime(older, (day * 1000, day * 1000))
    missing = str(tmp_path / "runs" / "Cartpole" / "nn" / "Cartpole.pth")
    with pytest.raises(ConfigError, match="not found; the newest run of experiment 'Cartpole' has .*_2026-01-02"):
        load_checkpoint(missing)


def test_check_with_unknown_task_lists_the_tasks(capsys):
    from isaacgym_envs.check import main

    assert main(["task=Antt"]) == 1  # python -m isaacgym_envs.check task=Antt
    assert capsys.readouterr().out.splitlines() == [
        "PROBLEMS (1):",
        "  - config: Unknown task 'Antt'. Did you mean 'Ant'? Available: Ant, Anymal, AnymalTerrain, Cartpole, "
        "CartpoleCamera, FrankaCabinet, FrankaCubeStack, G1, Go1, Humanoid, ShadowHand"]
