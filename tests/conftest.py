"""Shared fixtures: one compiled model per task per session (Warp compiles kernels per model)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


def run_train(*overrides: str, timeout: float = 900) -> subprocess.CompletedProcess:
    """Run `python train.py <overrides>` on the CPU from the project root; returns the finished process."""
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    return subprocess.run(
        [sys.executable, "train.py", "sim_device=cpu", "rl_device=cpu", "headless=True", *overrides],
        cwd=ROOT, env=env, capture_output=True, text=True, timeout=timeout,
    )


def make_task(name: str, num_envs: int, **env_overrides):
    """Build a task directly from its config schema, on the CPU."""
    from isaacgym_envs.config import merge_into_schema
    from isaacgym_envs.tasks import task_class

    cls = task_class(name)
    cfg = merge_into_schema(cls.config_class, {"env": {"numEnvs": num_envs, **env_overrides}}, "task", "test")
    return cls(cfg, "cpu", "cpu", headless=True, seed=0)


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
