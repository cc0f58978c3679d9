"""The end-of-run lines (isaacgym_envs/rl/results.py): what they claim matches what the run saved."""

from __future__ import annotations

from types import SimpleNamespace

from isaacgym_envs.rl.results import TrainResult, print_training_summary


def _result() -> TrainResult:
    history = [{"epoch": 1, "frame": 64, "time": 1.0, "episode/reward_mean": 32.36},
               {"epoch": 2, "frame": 128, "time": 2.0, "episode/reward_mean": 20.5}]
    return TrainResult(run_dir="runs/x", final_reward=20.5, best_reward=32.36, env_steps_per_s=64.0, wall_time_s=2.0,
                       history=history)


def _observer(**checkpoints: str) -> SimpleNamespace:
    return SimpleNamespace(frames=128, checkpoints=checkpoints, latest_link=None, experiment="Ant")


def test_the_end_line_names_a_best_reward_only_when_a_best_checkpoint_was_saved(capsys):
    print_training_summary(_result(), _observer(last="runs/x/nn/last_Ant_ep_2.pth"))
    line = capsys.readouterr().out.splitlines()[0]
    assert line.endswith("mean episode reward 20.50 (highest epoch mean 32.36; no best checkpoint saved yet)"), line
    print_training_summary(_result(), _observer(best="runs/x/nn/Ant.pth"))
    assert capsys.readouterr().out.splitlines()[0].endswith("mean episode reward 20.50 (best 32.36)")
