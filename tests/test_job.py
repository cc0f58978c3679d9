"""`isaacgym_envs.job.TrainingJob`: what a job opens is closed again however it ends, and a Ctrl-C outside training
is one line and exit status 130 (a Ctrl-C during training is tests/test_robustness.py's and test_run_output.py's);
`launch.run` resumes no finished run."""

from __future__ import annotations

import pytest
import torch
from rl_games.common import env_configurations

from isaacgym_envs import compose, job, launch
from isaacgym_envs.checkpoints import TrainingFinished
from isaacgym_envs.rl.rlgames import ENV_NAME, TrainingInterrupted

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
    assert capsys.readouterr().err.strip().splitlines()[-1] == "aborted (Ctrl-C) during playback"  # saves nothing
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


def test_ctrl_c_before_a_playback_opens_is_one_line_of_playback(tmp_path, monkeypatch, capsys):
    path = tmp_path / "cartpole.pth"
    torch.save({"model": {}, "task_info": {"name": "Cartpole", "num_obs": 4, "num_actions": 1}}, path)

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(launch, "TrainingJob", interrupted)
    with pytest.raises(SystemExit) as exit_status:
        launch.run(compose([*TINY, "test=True", f"checkpoint={path}"]), str(tmp_path / "play"))
    assert exit_status.value.code == 130
    assert capsys.readouterr().err.strip().splitlines()[-1] == "aborted (Ctrl-C) before playback began"


def test_second_ctrl_c_after_the_first_ones_checkpoint_names_it(tmp_path, monkeypatch, capsys):
    """The first Ctrl-C saved epoch 3 and training stopped; a second one while the run closes (its summary, here)
    says that epoch is saved, not "no checkpoint was saved"."""
    saved = str(tmp_path / "run" / "nn" / "Cartpole_interrupted_ep_3.pth")

    class StopsAtEpoch3:
        def __init__(self, observer):
            self.observer = observer

        def run(self, args):
            self.observer.history.append({"epoch": 3, "frame": 48})
            self.observer.checkpoint_saved(saved)
            raise TrainingInterrupted(saved)

    def summary(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(job, "make_runner", lambda params, observer, verbose: StopsAtEpoch3(observer))
    monkeypatch.setattr(job, "print_training_summary", summary)
    with pytest.raises(SystemExit) as exit_status:
        launch.run(compose(TINY), str(tmp_path / "run"))
    assert exit_status.value.code == 130
    captured = capsys.readouterr()
    assert f"interrupted: saved checkpoint {saved}" in captured.out
    assert captured.err.strip().splitlines()[-1] == (
        f"aborted (Ctrl-C) after training stopped; epoch 3 is saved: {saved}")


def test_resuming_a_finished_run_opens_no_job(tmp_path, monkeypatch):
    """A checkpoint at or past the last epoch (read once torch loaded it: a sweep's job, `launch.run` from Python)
    is a finished run: no task, no run dir, not one epoch more."""
    path = tmp_path / "last_Cartpole_ep_2.pth"
    torch.save({"model": {}, "epoch": 2, "task_info": {"name": "Cartpole", "num_obs": 4, "num_actions": 1}}, path)
    monkeypatch.setattr(job, "build_task", lambda *args, **kwargs: pytest.fail("a task was built"))
    with pytest.raises(TrainingFinished, match=r"is at epoch 2 of max_iterations=2; nothing to do"):
        launch.run(compose([*TINY, f"checkpoint={path}", "max_iterations=2"]), str(tmp_path / "run"))
    assert not (tmp_path / "run").exists()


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
