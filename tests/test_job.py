"""`isaacgym_envs.job.TrainingJob`: what a job opens is closed again however it ends, and a Ctrl-C outside training
is one line and exit status 130 (a Ctrl-C during training is tests/test_robustness.py's and test_run_output.py's)."""

from __future__ import annotations

import pytest
import torch
from rl_games.common import env_configurations

from isaacgym_envs import compose, job, launch
from isaacgym_envs.rl.rlgames import ENV_NAME

TINY = ["task=Cartpole", "num_envs=4", "sim_device=cpu", "rl_device=cpu", "headless=True"]


def test_ctrl_c_in_playback_closes_the_job_and_is_one_line(tmp_path, monkeypatch, capsys):
    path = tmp_path / "cartpole.pth"
    torch.save({"model": {}, "task_info": {"name": "Cartpole", "num_obs": 4, "num_actions": 1}}, path)
    config = compose([*TINY, "test=True", f"checkpoint={path}"])
    tasks = []
    build = job.build_task
    monkeypatch.setattr(job, "build_task", lambda *args, **kwargs: tasks.append(build(*args, **kwargs)) or tasks[-1])

    def interrupted(*args, **kwargs):
        assert ENV_NAME in env_configurations.configurations  # the job is open: its task is registered
        raise KeyboardInterrupt

    monkeypatch.setattr(job.playback, "play", interrupted)
    with pytest.raises(SystemExit) as exit_status:
        launch.run(config, str(tmp_path / "play"))
    assert exit_status.value.code == 130
    assert capsys.readouterr().err.strip().splitlines()[-1] == (
        "aborted (Ctrl-C) during playback; no checkpoint was saved")
    assert len(tasks) == 1 and tasks[0].sim is None  # the task was closed
    assert ENV_NAME not in env_configurations.configurations  # and rl_games let go of it


def test_ctrl_c_before_the_job_opens_is_one_line(tmp_path, monkeypatch, capsys):
    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(launch, "TrainingJob", interrupted)
    with pytest.raises(SystemExit) as exit_status:
        launch.run(compose(TINY), str(tmp_path / "run"))
    assert exit_status.value.code == 130
    assert capsys.readouterr().err.strip().splitlines()[-1] == (
        "aborted (Ctrl-C) before the first epoch ended; no checkpoint was saved")


def test_a_failed_start_closes_what_was_opened(tmp_path, monkeypatch):
    """A mistake found once the task is built (here: a checkpoint of another observation size) leaves no task open
    and nothing registered with rl_games."""
    path = tmp_path / "bigger.pth"
    torch.save({"model": {}, "task_info": {"name": "Cartpole", "num_obs": 5, "num_actions": 1}}, path)
    config = compose([*TINY, "test=True", f"checkpoint={path}"])
    tasks = []
    build = job.build_task
    monkeypatch.setattr(job, "build_task", lambda *args, **kwargs: tasks.append(build(*args, **kwargs)) or tasks[-1])
    with pytest.raises(Exception, match="expects 5 observations and 1 actions; task Cartpole has 4 and 1"):
        launch.run(config, str(tmp_path / "play"))
    assert len(tasks) == 1 and tasks[0].sim is None
    assert ENV_NAME not in env_configurations.configurations
