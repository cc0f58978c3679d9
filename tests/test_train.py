"""End-to-end training and playback through train.py, on the CPU."""

from __future__ import annotations

import glob
import math
import os
import subprocess
import sys

import torch
from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

from conftest import ROOT, run_train

BALANCED_REWARD = 400.0  # Cartpole episodes last 500 steps with reward <= 1 per step: 400 means it stays up


def scalars(run_dir: str) -> dict[str, list[float]]:
    events = EventAccumulator(os.path.join(run_dir, "summaries"))
    events.Reload()
    return {tag: [e.value for e in events.Scalars(tag)] for tag in events.Tags()["scalars"]}


def train_in(cwd, *overrides: str) -> subprocess.CompletedProcess:
    """`python <checkout>/train.py <overrides>` on the CPU from `cwd`: its default run dirs go to `cwd/runs/`."""
    return subprocess.run([sys.executable, str(ROOT / "train.py"), "sim_device=cpu", "rl_device=cpu", "headless=True",
                           *overrides], cwd=cwd, env=dict(os.environ, PYTHONUNBUFFERED="1"), capture_output=True,
                          text=True, timeout=900)


def test_cartpole_readme_command_balances_and_plays_back(tmp_path):
    proc = train_in(tmp_path, "task=Cartpole")  # the README quick start, on the CPU, in runs/Cartpole_<date>_<time>
    assert proc.returncode == 0, proc.stderr[-3000:]
    (run_dir,) = [p for p in (tmp_path / "runs").iterdir() if not p.is_symlink()]
    best = run_dir / "nn" / "Cartpole.pth"
    state = torch.load(best, weights_only=False)
    assert state["last_mean_rewards"] >= BALANCED_REWARD
    assert state["task_info"] == {"name": "Cartpole", "num_obs": 4, "num_actions": 1,
                                  "observation_config": {"observations": ["state"]}}
    assert (run_dir / "config.yaml").exists()
    final = [p.name for p in (run_dir / "nn").iterdir() if p.name.startswith("last_Cartpole_ep_100_")]
    assert len(final) == 1 and "__" not in final[0], final  # one final checkpoint, not two identical ones
    assert f"checkpoints: {best} (best), {run_dir / 'nn' / final[0]} (last)" in proc.stdout

    # The textbook's playback path: runs/<experiment> links to the newest run of the experiment.
    play = train_in(tmp_path, "task=Cartpole", "test=True", "checkpoint=runs/Cartpole/nn/Cartpole.pth",
                    "num_envs=16", "test_steps=600")
    assert play.returncode == 0, play.stderr[-3000:]
    line = next(line for line in play.stdout.splitlines() if line.startswith("playback:"))
    mean_reward = float(line.split("mean episode reward ")[1].split(",")[0])
    assert mean_reward >= BALANCED_REWARD, line


def test_short_ant_run_writes_checkpoint_and_reward_terms(tmp_path):
    run_dir = tmp_path / "ant"
    proc = run_train("task=Ant", "num_envs=64", "max_iterations=4", "train.params.config.save_best_after=1",
                     "train.params.config.horizon_length=32", f"hydra.run.dir={run_dir}")
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert glob.glob(str(run_dir / "nn" / "*.pth"))
    logged = scalars(str(run_dir))
    for term in ("progress", "alive", "upright", "heading", "action_cost", "energy_cost", "joints_at_limit_cost",
                 "death"):
        values = logged[f"reward_terms/{term}"]
        assert len(values) == 4 and all(math.isfinite(v) for v in values)
    for tag in ("losses/a_loss", "losses/c_loss"):
        assert all(math.isfinite(v) for v in logged[tag]), tag
    assert "nan" not in proc.stdout.lower()


def test_resume_continues_epochs(tmp_path):
    first = tmp_path / "first"
    proc = run_train("task=Cartpole", "num_envs=32", "max_iterations=3", "train.params.config.save_best_after=1",
                     f"hydra.run.dir={first}")
    assert proc.returncode == 0, proc.stderr[-3000:]
    checkpoint = glob.glob(str(first / "nn" / "last_Cartpole_ep_3_*.pth"))[0]
    assert torch.load(checkpoint, weights_only=False)["epoch"] == 3
    second = tmp_path / "second"
    proc = run_train("task=Cartpole", "num_envs=32", "max_iterations=5", f"checkpoint={checkpoint}",
                     f"hydra.run.dir={second}")
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "epoch 4/5 |" in proc.stdout and "epoch 1/5 |" not in proc.stdout
    assert glob.glob(str(second / "nn" / "last_Cartpole_ep_5_*.pth"))


def test_bad_checkpoints_give_one_line_errors(tmp_path):
    truncated = tmp_path / "truncated.pth"
    truncated.write_bytes(b"PK\x03\x04 not a whole file")
    foreign = tmp_path / "foreign.pth"
    torch.save({"hello": 1}, foreign)
    other_task = tmp_path / "ant.pth"
    torch.save({"model": {}, "task_info": {"name": "Ant", "num_obs": 60, "num_actions": 8}}, other_task)
    other_size = tmp_path / "bigger.pth"
    torch.save({"model": {}, "task_info": {"name": "Cartpole", "num_obs": 5, "num_actions": 1}}, other_size)
    cases = {
        str(other_task): "was made for task Ant, not Cartpole",
        str(other_size): "expects 5 observations and 1 actions; task Cartpole has 4 and 1",
        str(tmp_path / "missing.pth"): "not found",
        str(truncated): "is not a readable checkpoint",
        str(foreign): "is not an rl_games checkpoint",
    }
    for path, expected in cases.items():
        proc = run_train("task=Cartpole", "num_envs=4", "test=True", f"checkpoint={path}",
                         f"hydra.run.dir={tmp_path / 'run'}")
        assert proc.returncode == 2
        assert len(proc.stderr.strip().splitlines()) == 1 and expected in proc.stderr, proc.stderr


def test_resuming_a_finished_run_says_so_and_changes_nothing(tmp_path):
    """The same `checkpoint=auto` command again after the run ended (a pre-empted job's restart) must not train an
    epoch more (`epoch 3/2`) into a new run dir, nor point runs/Cartpole at a run without a best checkpoint."""
    first = train_in(tmp_path, "task=Cartpole", "num_envs=8", "max_iterations=2", "checkpoint=auto",
                     "train.params.config.save_best_after=1")
    assert first.returncode == 0, first.stderr[-3000:]
    runs = tmp_path / "runs"
    before = sorted(os.listdir(runs)), os.readlink(runs / "Cartpole")
    (last,) = glob.glob(str(runs / "Cartpole_*" / "nn" / "last_Cartpole_ep_2_*.pth"))
    for overrides, limit in ((["checkpoint=auto"], 2), ([f"checkpoint={last}"], 1)):
        again = train_in(tmp_path, "task=Cartpole", "num_envs=8", f"max_iterations={limit}", *overrides)
        assert again.returncode == 0, again.stderr[-3000:]
        assert again.stdout.splitlines() == [
            f"training is finished: {last} is at epoch 2 of max_iterations={limit}; nothing to do (raise "
            f"max_iterations to train on)"], again.stdout
        assert (sorted(os.listdir(runs)), os.readlink(runs / "Cartpole")) == before


def test_ctrl_c_during_start_up_is_one_line_and_leaves_no_run_dir(tmp_path):
    """A Ctrl-C while the task is built: Hydra's files and config.yaml are all the run dir holds, so it goes."""
    run_dir = tmp_path / "run"
    # A terminal's Ctrl-C: the default handler, also where the tests run as a background job (which ignores SIGINT).
    code = ("import os, runpy, signal, sys, time\nimport isaacgym_envs.api as api\n"
            "signal.signal(signal.SIGINT, signal.default_int_handler)\n"
            "def interrupted(*args, **kwargs):\n    os.kill(os.getpid(), signal.SIGINT)\n    time.sleep(30)\n"
            "api.build_task = interrupted\n"
            f"sys.argv = ['train.py', 'task=Cartpole', 'num_envs=4', 'sim_device=cpu', 'rl_device=cpu', "
            f"'headless=True', 'hydra.run.dir={run_dir}']\nrunpy.run_path('train.py', run_name='__main__')")
    proc = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 130, proc.stderr[-3000:]
    assert proc.stderr.strip().splitlines()[-1] == (
        "aborted (Ctrl-C) before the first epoch ended; no checkpoint was saved"), proc.stderr[-3000:]
    assert "Traceback" not in proc.stderr
    assert not run_dir.exists(), sorted(str(p.relative_to(run_dir)) for p in run_dir.rglob("*"))


def test_a_missing_config_dir_is_one_line(tmp_path):
    proc = train_in(tmp_path, "-cd", "my_project/cfg", "task=Cartpole")
    assert (proc.returncode, proc.stderr) == (2, "error: config dir 'my_project/cfg' (-cd) not found\n")
    assert not (tmp_path / "runs").exists()
