"""Runs survive kills and give the same numbers twice: atomic checkpoints and seeded CPU reproducibility."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import torch

from isaacgym_envs.rl.checkpoints import atomic_torch_save, load_checkpoint

from conftest import ROOT, run_train

KILLED_SAVE = r"""
import os, signal, sys, torch
from isaacgym_envs.rl.checkpoints import atomic_torch_save
path = sys.argv[1]
atomic_torch_save({"model": {"w": torch.ones(3)}, "epoch": 1}, path)
real_save = torch.save
def dying_save(obj, f, *args, **kwargs):
    f.write(b"\x80\x02partial checkpoint bytes")  # part of the file is on disk...
    f.flush()
    os.kill(os.getpid(), signal.SIGKILL)  # ...when the process is killed -9
torch.save = dying_save
atomic_torch_save({"model": {"w": torch.zeros(3)}, "epoch": 2}, path)
"""


def test_kill_during_save_leaves_previous_checkpoint_loadable(tmp_path):
    path = tmp_path / "nn" / "Ant.pth"
    proc = subprocess.run([sys.executable, "-c", KILLED_SAVE, str(path)], cwd=ROOT)
    assert proc.returncode == -9
    state = torch.load(path, weights_only=False)
    assert state["epoch"] == 1 and torch.equal(state["model"]["w"], torch.ones(3))
    assert load_checkpoint(str(path)).identity is None  # readable, and an rl_games-shaped dict


def test_atomic_save_replaces_whole_file(tmp_path):
    path = tmp_path / "ck.pth"
    atomic_torch_save({"model": {}, "epoch": 1}, str(path))
    atomic_torch_save({"model": {}, "epoch": 2}, str(path))
    assert torch.load(path, weights_only=False)["epoch"] == 2
    assert [p.name for p in tmp_path.iterdir()] == ["ck.pth"]  # no temporary files left behind


def test_same_seed_cpu_runs_match_exactly(tmp_path):
    curves = []
    for name in ("a", "b"):
        run_dir = tmp_path / name
        proc = run_train("task=Cartpole", "num_envs=32", "max_iterations=5", "seed=7", f"hydra.run.dir={run_dir}")
        assert proc.returncode == 0, proc.stderr[-3000:]
        rows = [json.loads(line) for line in (run_dir / "metrics.jsonl").read_text().splitlines()]
        curves.append([(row.get("episode/reward_mean"), row["reward_terms/pole_angle"]) for row in rows])
    assert len(curves[0]) == 5
    assert curves[0] == curves[1]


def test_sigint_saves_a_checkpoint_and_exits_0(tmp_path):
    import os
    import signal

    run_dir = tmp_path / "interrupted"
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    proc = subprocess.Popen(
        [sys.executable, "train.py", "task=Cartpole", "num_envs=16", "max_iterations=100000", "sim_device=cpu",
         "rl_device=cpu", "headless=True", f"hydra.run.dir={run_dir}"],
        cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
    )
    lines = []
    for line in proc.stdout:  # wait until training is under way (the CPU note comes after the second epoch)
        lines.append(line)
        if line.startswith("note: on the CPU this run needs about"):
            proc.send_signal(signal.SIGINT)
            break
    out, _ = proc.communicate(timeout=120)
    output = "".join(lines) + out
    assert proc.returncode == 0, output[-3000:]
    saved = [line for line in output.splitlines() if line.startswith("interrupted: saved checkpoint ")]
    assert saved, output[-3000:]
    path = saved[0].removeprefix("interrupted: saved checkpoint ")
    state = torch.load(path, weights_only=False)
    assert state["epoch"] >= 2 and "model" in state


def test_checkpoint_auto_resumes_the_newest_run_of_the_experiment(tmp_path):
    runs = tmp_path / "runs"
    first = run_train("task=Cartpole", "num_envs=16", "max_iterations=2", "experiment=preempted",
                      f"hydra.run.dir={runs / 'preempted_1'}")
    assert first.returncode == 0, first.stderr[-3000:]
    again = run_train("task=Cartpole", "num_envs=16", "max_iterations=4", "experiment=preempted", "checkpoint=auto",
                      f"hydra.run.dir={runs / 'preempted_2'}")
    assert again.returncode == 0, again.stderr[-3000:]
    assert f"checkpoint=auto: resuming {runs / 'preempted_1' / 'nn'}" in again.stdout
    assert "epoch 3/4 |" in again.stdout and "epoch 1/4 |" not in again.stdout


def test_rl_games_loads_checkpoints_onto_the_cpu(tmp_path, monkeypatch):
    """A checkpoint saved from a GPU must play back on a CPU-only machine: rl_games' loader maps tensors to CPU."""
    from rl_games.algos_torch import torch_ext

    import isaacgym_envs.rl.rlgames  # noqa: F401  (installs the loader)

    path = tmp_path / "policy.pth"
    torch.save({"model": {"w": torch.ones(2)}, "epoch": np.int64(3)}, path)
    seen = {}
    real_load = torch.load

    def spy(*args, **kwargs):
        seen.update(kwargs)
        return real_load(*args, **kwargs)

    monkeypatch.setattr(torch, "load", spy)
    state = torch_ext.load_checkpoint(str(path))
    assert seen["map_location"] == "cpu"
    assert torch.equal(state["model"]["w"], torch.ones(2)) and state["epoch"] == 3
