"""`python -m benchmarks peer mjlab` without mjlab: the driver's per-iteration recording on a stand-in env, the parsing
of its JSON lines and of train.py's metrics, the reuse of an existing venv, and the RESULTS.md section."""

from __future__ import annotations

import json
import subprocess
import sys
from types import SimpleNamespace

import pytest
import torch

from benchmarks import peer, peer_mjlab, table

from conftest import ROOT


class StandInEnv:
    """What the driver reads of mjlab's env and wrapper: step(), num_envs, the twist command, the base velocities."""

    def __init__(self, num_envs: int = 4) -> None:
        self.num_envs, self.num_actions, self.device = num_envs, 2, "cpu"
        self.calls = 0
        command = torch.tensor([[1.0, 0.0, 0.5]] * num_envs)
        self.command_manager = SimpleNamespace(get_command=lambda name: command)
        self.data = SimpleNamespace(root_link_lin_vel_b=torch.tensor([[0.7, 0.4, 9.0]] * num_envs),
                                    root_link_ang_vel_b=torch.tensor([[9.0, 9.0, 0.25]] * num_envs))
        self.scene = {"robot": SimpleNamespace(data=self.data)}
        self.unwrapped = self

    def step(self, actions):
        self.calls += 1
        log = {"Metrics/twist/error_vel_xy": 2.0 * self.calls} if self.calls % 2 == 0 else {}
        return None, None, None, {"log": log}


def test_driver_records_one_row_per_iteration_and_stops_past_the_budget(tmp_path):
    env = StandInEnv()
    out = tmp_path / "rows.jsonl"
    recorder = peer_mjlab.Recorder(env, num_steps_per_env=3, budget_s=0.0, out=str(out))
    for _ in range(3):
        env.step(None)  # the wrapper's step is the recorder's now
    with pytest.raises(peer_mjlab.BudgetReached):
        env.step(None)  # the first step of iteration 2 closes iteration 1, past a budget of 0 s
    (row,) = [json.loads(line) for line in out.read_text().splitlines()]
    assert row["iteration"] == 1 and row["frame"] == 3 * 4 and row["time"] >= 0
    assert row["lin_vel_error"] == pytest.approx(0.5)  # |(1, 0) - (0.7, 0.4)|
    assert row["yaw_rate_error"] == pytest.approx(0.25)
    assert row["Metrics/twist/error_vel_xy"] == 4.0  # mjlab's own metric, from the one reset step it logged
    assert recorder.steps == 3 and env.calls == 3


def test_driver_bare_step_stops_early_past_its_time_limit():
    env = StandInEnv()
    assert peer_mjlab.bare_step(env, warmup=2, steps=5, limit_s=60.0)["steps"] == 5 and env.calls == 7
    row = peer_mjlab.bare_step(env, warmup=0, steps=5, limit_s=0.0)  # one step, then past the limit
    assert row["steps"] == 1 and row["env_steps_per_s"] > 0 and env.calls == 8


def recorded_driver_lines() -> list[dict]:
    curve = [{"phase": "train", "iteration": i, "frame": 24 * 8 * i, "time": 10.0 * i, "lin_vel_error": 1.0 / i,
              "yaw_rate_error": 0.5 / i, "Metrics/twist/error_vel_xy": 2.0 / i,
              "Metrics/twist/error_vel_yaw": float("nan")} for i in range(1, 5)]
    return [{"phase": "start", "task": "Mjlab-Velocity-Flat-Unitree-Go1", "num_envs": 8, "device": "cpu",
             "versions": {"mjlab": "1.6.0", "mujoco": "3.11.0"}, "imports_s": 3.0},
            {"phase": "built", "build_s": 40.0},
            {"phase": "step", "env_steps_per_s": 1234.5, "steps": 200, "warmup": 20, "warmup_s": 9.0},
            {"phase": "train_start", "num_steps_per_env": 24, "log_dir": "/tmp/x", "startup_s": 60.0},
            *curve, {"phase": "done", "iterations": 4}]


def test_mjlab_side_is_parsed_from_the_drivers_lines():
    side = peer.mjlab_side(recorded_driver_lines(), 0, "")
    assert side["task"] == "Mjlab-Velocity-Flat-Unitree-Go1" and side["versions"]["mjlab"] == "1.6.0"
    assert side["step"]["env_steps_per_s"] == 1234.5 and "error" not in side
    # Process start to the first iteration's end, the bare step's warm-up and steps left out.
    assert side["startup_s"] == pytest.approx(60.0 - (9.0 + 200 * 8 / 1234.5) + 10.0)
    train = side["train"]
    # The rate leaves the first iteration out: (768 - 192) env steps over (40 - 10) s.
    assert train["env_steps_per_s"] == pytest.approx(576 / 30)
    assert (train["iterations"], train["frames"], train["train_time_s"]) == (4, 768, 40.0)
    assert train["lin_vel_error"] == 0.25 and len(train["curve"]) == 4
    crashed = peer.mjlab_side(recorded_driver_lines()[:1], 1, "RuntimeError: Warp CPU device not available")
    assert crashed["error"] == "exit 1: RuntimeError: Warp CPU device not available" and "train" not in crashed


def test_ours_curve_reads_train_metrics_rows():
    rows = [{"epoch": 1, "frame": 0, "time": 2.0, "tracking/lin_vel_error": 0.9, "tracking/yaw_rate_error": 0.4},
            {"epoch": 2, "frame": 100, "time": 3.0, "tracking/lin_vel_error": 0.7, "tracking/yaw_rate_error": 0.3}]
    curve = peer.ours_curve(rows)  # rl_games' frame is the count before the epoch: the row's end is one epoch on
    assert curve[1] == {"iteration": 2, "frame": 200, "time": 3.0, "lin_vel_error": 0.7, "yaw_rate_error": 0.3}
    assert peer.training_summary(curve)["env_steps_per_s"] == 100.0
    assert peer.ours_curve(rows[:1]) == []
    assert peer.training_summary([]) == {"error": "no training iteration"}


def test_an_installed_venv_is_reused_without_pip(tmp_path):
    python = tmp_path / "venv" / "bin" / "python"
    python.parent.mkdir(parents=True)
    python.write_text("#!/bin/sh\necho 1.6.0\n")  # answers the version probe as mjlab 1.6.0's venv would
    python.chmod(0o755)
    assert peer.ensure_venv(tmp_path / "venv", "mjlab") is None
    assert sorted(p.name for p in (tmp_path / "venv").iterdir()) == ["bin"]  # nothing was created or installed


def test_results_page_renders_a_peer_file(tmp_path):
    (tmp_path / "runs").mkdir()
    ours = [{"iteration": i, "frame": 24 * 8 * i, "time": 5.0 * i, "lin_vel_error": 0.8 / i, "yaw_rate_error": 0.2}
            for i in range(1, 9)]
    result = {"benchmark": "peer", "peer": "mjlab", "peer_version": "1.6.0", "task": "Go1",
              "peer_task": "Mjlab-Velocity-Flat-Unitree-Go1", "card": "CPU (x86_64, 2 threads)",
              "date": "2026-12-24 04:20 UTC", "commit": "abc1234", "versions": {"mujoco": "4.2.0"}, "num_envs": 8,
              "train_s": 40.0, "command": "python -m benchmarks peer mjlab num_envs=8",
              "sides": [{**peer.mjlab_side(recorded_driver_lines(), 0, ""), "engine": "MuJoCo Warp on Warp's CPU",
                         "command": "benchmarks/peer_mjlab.py num_envs=8", "load_1min": {"before": 2.5, "after": 3.0}},
                        {"side": "ours", "task": "Go1", "engine": "MuJoCo C", "step": {"env_steps_per_s": 5000.0},
                         "train": {**peer.training_summary(ours), "curve": ours}, "startup_s": 12.0,
                         "load_1min": {"before": 3.0, "after": 2.0}}]}
    (tmp_path / "Go1_CPU_peer_mjlab.json").write_text(json.dumps(result))
    page = table.render(tmp_path, tmp_path / "RESULTS.md")
    assert "## Side by side with mjlab" in page
    assert ("| Mjlab-Velocity-Flat-Unitree-Go1 | CPU (x86_64, 2 threads) | mjlab 1.6.0 | MuJoCo Warp on Warp's CPU "
            "| 8 | 1,234 | 19 | 4 | 768 | 40 | 0.250 | 0.125 | 60 | 2.5 -> 3.0 | 2026-12-24 04:20 UTC "
            "| abc1234 |") in page
    assert ("| Go1 | CPU (x86_64, 2 threads) | ours | MuJoCo C | 8 | 5,000 | 38 | 8 | 1,536 | 40 | 0.100 | 0.200 "
            "| 12 | 3.0 -> 2.0 |") in page
    # Against training time (up to the shorter run's 40 s) and against env steps (up to the smaller 768).
    assert "| 16 | 192 | 1.000 | 0.500 | 576 | 0.267 | 0.200 |" in page
    assert "| 768 | 40 | 0.250 | 0.125 | 20 | 0.200 | 0.200 |" in page
    assert "mjlab's venv: mjlab 1.6.0, mujoco 3.11.0" in page and "Other result files" not in page


def test_front_door_names_the_peer_and_its_arguments():
    def bench(*args):
        return subprocess.run([sys.executable, "-m", "benchmarks", "peer", *args], cwd=ROOT, capture_output=True,
                              text=True, timeout=60)

    assert "name the peer first" in bench().stderr
    assert "unknown peer ['isaaclab']; allowed: mjlab" in bench("isaaclab").stderr
    assert "unknown argument 'num_env=8'; allowed: num_envs=" in bench("mjlab", "num_env=8").stderr
    assert "unknown side(s) ['theirs']; allowed: mjlab, ours" in bench("mjlab", "sides=theirs").stderr
