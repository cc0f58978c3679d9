"""Runs survive kills and give the same numbers twice: atomic checkpoints and seeded CPU reproducibility."""

from __future__ import annotations

import json
import subprocess
import sys

import torch

from isaacgym_envs.rl.checkpoints import atomic_torch_save, read_checkpoint_info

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
    assert read_checkpoint_info(str(path)) is None  # readable, and an rl_games-shaped dict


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
