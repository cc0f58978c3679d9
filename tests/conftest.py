"""Shared fixtures: one compiled model per task per session (Warp compiles kernels per model)."""

from __future__ import annotations

import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
# Runs that a test does not place itself go here, never into the checkout's runs/.
RUNS_DIR = Path(tempfile.mkdtemp(prefix="isaacgym_envs_test_runs_"))


def run_train(*overrides: str, flags: tuple[str, ...] = (), timeout: float = 900) -> subprocess.CompletedProcess:
    """Run `python train.py <flags> <overrides>` on the CPU from the project root; returns the finished process.

    Without a `hydra.run.dir` / `hydra.sweep.dir` override the run dir is a fresh folder under RUNS_DIR.
    """
    placed = any(o.startswith(("hydra.run.dir=", "hydra.sweep.dir=")) for o in overrides)
    where = [] if placed else [f"hydra.run.dir={tempfile.mkdtemp(dir=RUNS_DIR)}"]
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    return subprocess.run(
        [sys.executable, "train.py", *flags, "sim_device=cpu", "rl_device=cpu", "headless=True", *overrides, *where],
        cwd=ROOT, env=env, capture_output=True, text=True, timeout=timeout,
    )


def play_shipped_policy(task: str, *overrides: str) -> tuple[dict[str, float], str]:
    """Play assets/policies/<task>.pth back on the CPU (train.py test=True); returns playback's summary figures
    ({"tracking/lin_vel_error": ..., ...}: every `name value` pair after the first `;`) and the whole output."""
    played = run_train(f"task={task}", "test=True", f"checkpoint={ROOT / 'assets' / 'policies' / f'{task}.pth'}",
                       *overrides)
    assert played.returncode == 0, (played.stdout + played.stderr)[-4000:]
    line = next(line for line in played.stdout.splitlines() if line.startswith("playback:"))
    figures = {name: float(value) for name, value in re.findall(r"; ([\w/]+) ([\d.]+)", line)}
    return figures, played.stdout


def make_task(name: str, num_envs: int, *overrides: str, **env_overrides):
    """`isaacgym_envs.make` on the CPU, seed 0: the shipped `cfg/task/<name>.yaml` with `task.env` overrides."""
    from isaacgym_envs import make

    env = [f"task.env.{key}={value}" for key, value in env_overrides.items()]
    return make(task=name, num_envs=num_envs, sim_device="cpu", rl_device="cpu", seed=0, overrides=[*env, *overrides])


@pytest.fixture(scope="session")
def ant():
    task = make_task("Ant", 8)
    yield task
    task.close()


@pytest.fixture(scope="session")
def cartpole():
    task = make_task("Cartpole", 8)
    yield task
    task.close()


@pytest.fixture(scope="session")
def humanoid():
    task = make_task("Humanoid", 4)
    yield task
    task.close()
