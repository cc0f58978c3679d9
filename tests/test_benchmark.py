"""The benchmark scripts run end to end on the CPU at tiny sizes (a check that they work, not a timing)."""

from __future__ import annotations

import json
import subprocess
import sys

from conftest import ROOT


def run_script(script: str, *args: str, timeout: float = 600) -> subprocess.CompletedProcess:
    """`python benchmarks/<script> <args>` from the project root."""
    return subprocess.run([sys.executable, f"benchmarks/{script}", *args], cwd=ROOT, capture_output=True, text=True,
                          timeout=timeout)


def test_throughput_benchmark_writes_its_table_and_json(tmp_path):
    proc = run_script("throughput.py", "task=Cartpole", "num_envs=4,8", "epochs=2", "steps=5", "cpu_steps=5",
                      "device=cpu", f"out={tmp_path}")
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "raw mjw" in proc.stdout and "MuJoCo C rollout" in proc.stdout
    (path,) = tmp_path.glob("Cartpole_*.json")
    result = json.loads(path.read_text())
    assert [row["num_envs"] for row in result["rows"]] == [4, 8]
    for row in result["rows"]:
        assert row["raw_env_steps_per_s"] > 0 and row["vectask_steps_per_s"] > 0
        assert row["train"]["fps_total"] > 0
    assert result["mujoco_c"]["env_steps_per_s"] > 0
    assert {"mujoco", "mujoco_warp", "warp", "torch"} <= set(result["versions"])


def test_step_variants_benchmark_runs_each_variant(tmp_path):
    proc = run_script("step_variants.py", "task=Cartpole", "num_envs=8", "steps=5", "repeat_steps=5",
                      "variants=default,randomize,deterministic", "device=cpu", f"out={tmp_path}")
    assert proc.returncode == 0, proc.stderr[-3000:]
    (path,) = tmp_path.glob("Cartpole_*_variants.json")
    rows = json.loads(path.read_text())["rows"]
    assert [r["variant"] for r in rows] == ["default", "randomize", "deterministic"]
    assert all(r["env_steps_per_s"] > 0 for r in rows)
    assert all(r["repeatable"] for r in rows)  # Warp's CPU device is deterministic
    bad = run_script("step_variants.py", "variants=default,fast", timeout=120)
    assert bad.returncode != 0 and "unknown variant(s) ['fast']" in bad.stderr


def test_summarize_run_finds_threshold_epochs(tmp_path):
    rows = [{"epoch": e, "frame": 100 * e, "time": 2.0 * e, "episode/length_mean": 300.0 * e,
             "tracking/vx_abs_error": 1.0 / e, "health/nonfinite_worlds": float(e == 2)} for e in range(1, 6)]
    metrics = tmp_path / "metrics.jsonl"
    metrics.write_text("".join(json.dumps(r) + "\n" for r in rows))
    (tmp_path / "train.log").write_text("fps total: 10 epoch: 1\nfps total: 30 epoch: 2\nfps total: 50 epoch: 3\n")
    proc = run_script("summarize_run.py", str(metrics), "episode/length_mean>=900", "tracking/vx_abs_error<0.3",
                      "--log", str(tmp_path / "train.log"), timeout=60)
    assert proc.returncode == 0, proc.stderr
    summary = json.loads(proc.stdout)
    assert summary["first_each"]["episode/length_mean>=900"]["epoch"] == 3
    assert summary["first_all"] == {"epoch": 4, "time_s": 8.0, "frame": 400}
    assert summary["health_totals"]["health/nonfinite_worlds"] == 1.0
    assert summary["fps_total_median"] == 40.0  # the first epoch (capture, compilation) is left out


def test_refresh_cost_benchmark_times_every_refresh_mode():
    proc = run_script("refresh_cost.py", "task=Cartpole", "num_envs=4", "steps=3", "device=cpu")
    assert proc.returncode == 0, proc.stderr[-3000:]
    for mode in ("none", "kinematics", "forward"):
        assert f"Cartpole refresh={mode}: " in proc.stdout


def test_count_step_ops_reports_each_task():
    proc = run_script("count_step_ops.py", "tasks=Cartpole", "num_envs=4")
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "Cartpole (randomize=0): 2 ops before the physics," in proc.stdout


def test_profile_training_reports_rollout_and_update_time(tmp_path):
    proc = run_script("profile_training.py", "task=Cartpole", "num_envs=8", "warmup=1", "epochs=2", "device=cpu",
                      f"out={tmp_path}")
    assert proc.returncode == 0, proc.stderr[-3000:]
    (path,) = tmp_path.glob("Cartpole_*_profile.json")
    result = json.loads(path.read_text())
    assert [row["epoch"] for row in result["epochs"]] == [2, 3]  # the warm-up epoch is not profiled
    for row in result["epochs"]:
        assert 0 < row["play_s"] < row["epoch_s"] and row["update_s"] > 0
        assert row["play_syncs"] is None  # counted on CUDA only
    assert any(op["op"] == "aten::addmm" for op in result["top_host_ops"])  # the policy's layers were profiled
    assert list(tmp_path.glob("Cartpole_*_trace.json"))
