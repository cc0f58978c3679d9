"""The throughput benchmark runs end to end on the CPU at tiny sizes (a check that it works, not a timing)."""

from __future__ import annotations

import json
import subprocess
import sys

from conftest import ROOT


def test_throughput_benchmark_writes_its_table_and_json(tmp_path):
    proc = subprocess.run(
        [sys.executable, "benchmarks/throughput.py", "task=Cartpole", "num_envs=4,8", "epochs=2", "steps=5",
         "cpu_steps=5", "device=cpu", f"out={tmp_path}"],
        cwd=ROOT, capture_output=True, text=True, timeout=600,
    )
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
