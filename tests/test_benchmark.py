"""The benchmarks run end to end on the CPU at tiny sizes through `python -m benchmarks` (a check that they work,
not a timing), and benchmarks/RESULTS.md matches the committed JSON."""

from __future__ import annotations

import importlib
import json
import subprocess
import sys

import pytest

from benchmarks import table
from benchmarks.__main__ import COMMANDS
from benchmarks.suite import FULL, PARTS, plan

from conftest import ROOT


def bench(*args: str, timeout: float = 600) -> subprocess.CompletedProcess:
    """`python -m benchmarks <args>` from the project root."""
    return subprocess.run([sys.executable, "-m", "benchmarks", *args], cwd=ROOT, capture_output=True, text=True,
                          timeout=timeout)


def test_results_page_is_up_to_date_with_the_json():
    """benchmarks/RESULTS.md is what `python -m benchmarks table` makes of benchmarks/results/ now."""
    page = (ROOT / "benchmarks" / "RESULTS.md").read_text()
    assert page == table.render(), "benchmarks/RESULTS.md is out of date: run python -m benchmarks table"
    for path in [*(ROOT / "benchmarks" / "results").glob("*.json"), *(ROOT / "benchmarks" / "results").glob("runs/*")]:
        assert f"[{path.name}](" in page  # every committed file is rendered or listed, none dropped
    assert "date not recorded" in page  # the committed files predate the date field


def test_results_page_renders_new_json_with_its_date(tmp_path):
    (tmp_path / "runs").mkdir()
    result = {"task": "Cartpole", "num_envs": 8, "card": "CPU (x86_64, 2 threads)", "date": "2026-12-15 02:00 UTC",
              "commit": "abc1234", "versions": {"torch": "2.13.0"}, "epochs": 2,
              "rows": [{"variant": "default", "overrides": [], "fps_total": 1000.0, "fps_step": 5000.0, "epochs": 2},
                       {"variant": "fused_adam", "overrides": ["+train.params.config.fused_adam=true"],
                        "fps_total": 1100.0, "fps_step": 5000.0, "epochs": 2}]}
    (tmp_path / "Cartpole_CPU_train_variants.json").write_text(json.dumps(result))
    page = table.render(tmp_path, tmp_path / "RESULTS.md")
    assert ("| Cartpole | CPU (x86_64, 2 threads) | 8 | fused_adam | +train.params.config.fused_adam=true | 1,100 "
            "| 110.0% | 5,000 | 2 | 2026-12-15 02:00 UTC | abc1234 |") in page
    assert "[Cartpole_CPU_train_variants.json](Cartpole_CPU_train_variants.json): CPU (x86_64, 2 threads), " \
        "2026-12-15 02:00 UTC, commit abc1234, versions torch 2.13.0" in page
    out = tmp_path / "RESULTS.md"
    assert bench("table", f"results={tmp_path}", f"out={out}", "check=1", timeout=60).returncode == 1
    assert bench("table", f"results={tmp_path}", f"out={out}", timeout=60).returncode == 0
    assert out.read_text() == page
    assert bench("table", f"results={tmp_path}", f"out={out}", "check=1", timeout=60).returncode == 0


@pytest.mark.slow
def test_memory_benchmark_measures_a_slope_the_check_reads(tmp_path, monkeypatch):
    """`python -m benchmarks memory` at two tiny sizes, for one's own task (examples/pendulum, `config_dir=`): a
    positive per-world slope, in a file memory.py reads for train.py's pre-flight and RESULTS.md tabulates."""
    from isaacgym_envs import memory

    config_dir = ROOT / "examples" / "pendulum" / "cfg"
    proc = bench("memory", "tasks=Pendulum", "sizes=16,512", f"out={tmp_path}", f"config_dir={config_dir}",
                 timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    (path,) = tmp_path.glob("memory_*_mujoco.json")
    row = json.loads(path.read_text())["rows"][0]
    assert row["task"] == "Pendulum" and row["sizes"] == [16, 512] and row["cpu_bytes_per_world"] != 0
    monkeypatch.setattr(memory, "RESULTS", tmp_path)
    memory.recorded_cpu_training_bytes_per_world.cache_clear()
    try:
        assert memory.recorded_cpu_training_bytes_per_world().get(("Pendulum", "mujoco")) in (
            None, row["cpu_bytes_per_world"])  # a negative slope (RSS noise at tiny sizes) is not a figure
    finally:
        memory.recorded_cpu_training_bytes_per_world.cache_clear()
    assert "| Pendulum | MuJoCo C |" in table.render(tmp_path, tmp_path / "RESULTS.md")


def test_memory_benchmark_keeps_the_rows_of_tasks_it_did_not_measure(tmp_path):
    """`tasks=ShadowHand` adds ShadowHand's row: the others stay, with the commit and date they were measured at."""
    from benchmarks.memory import kept_rows

    path = tmp_path / "memory_cpu_mujoco.json"
    path.write_text(json.dumps({"commit": "abc1234", "date": "2026-12-17 12:54 UTC", "rows": [
        {"task": "Ant", "cpu_bytes_per_world": 62042.4}, {"task": "ShadowHand", "cpu_bytes_per_world": 1.0}]}))
    assert kept_rows(path, {"ShadowHand"}) == [
        {"commit": "abc1234", "date": "2026-12-17 12:54 UTC", "task": "Ant", "cpu_bytes_per_world": 62042.4}]
    assert kept_rows(tmp_path / "none.json", {"Ant"}) == []


@pytest.mark.parametrize("part", [*PARTS, "full"])
def test_every_suite_step_names_a_command_and_its_arguments(part):
    """A typo in a suite step (command, key, variant) fails here, not on a leased GPU."""
    steps = plan([part], "/tmp/out")
    assert len(steps) == (sum(len(PARTS[p]) for p in FULL) if part == "full" else len(PARTS[part]))
    for command, args, _ in steps:
        module = importlib.import_module(f"benchmarks.{COMMANDS[command][0]}")
        values = dict(arg.split("=", 1) for arg in args)
        assert set(values) <= set(module.DEFAULTS), (command, args)
        assert values["out"].startswith("/tmp/out") if "out" in module.DEFAULTS else "out" not in values
        for key, table_name in (("variants", "VARIANTS"), ("libraries", "LIBRARIES")):
            if key in values:
                assert set(values[key].split(",")) <= set(getattr(module, table_name)), (command, values[key])


def test_front_door_names_bad_commands_parts_and_arguments():
    assert "steps" in bench("help", timeout=60).stdout
    bad = bench("stepz", timeout=60)
    assert bad.returncode == 1 and "unknown command 'stepz'; allowed: run, table," in bad.stderr
    bad = bench("run", "quik", "dry=1", timeout=60)
    assert "unknown part(s) ['quik']; allowed: full, quick, ant," in bad.stderr
    dry = bench("run", "quick", "dry=1", "out=/tmp/x", timeout=60)
    assert dry.returncode == 0 and "python -m benchmarks steps task=Ant" in dry.stdout and "out=/tmp/x" in dry.stdout
    bad = bench("steps", "variants=default,fast", timeout=120)
    assert bad.returncode != 0 and "unknown variant(s) ['fast']" in bad.stderr
    bad = bench("ops", "num_env=4", timeout=120)
    assert bad.returncode != 0 and "unknown argument 'num_env=4'; allowed: tasks=, randomize=" in bad.stderr


@pytest.mark.slow
def test_throughput_benchmark_writes_its_table_and_json(tmp_path):
    proc = bench("throughput", "task=Cartpole", "num_envs=4,8", "epochs=2", "steps=5", "cpu_steps=5", "device=cpu",
                 f"out={tmp_path}")
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "raw engine" in proc.stdout and "MuJoCo C rollout" in proc.stdout
    (path,) = tmp_path.glob("Cartpole_*.json")
    result = json.loads(path.read_text())
    # On the CPU both engines, side by side: MuJoCo Warp (Warp's CPU device) and MuJoCo C.
    assert [(row["num_envs"], row["physics"]) for row in result["rows"]] == [
        (4, "warp"), (4, "mujoco"), (8, "warp"), (8, "mujoco")]
    for row in result["rows"]:
        assert row["raw_env_steps_per_s"] > 0 and row["vectask_steps_per_s"] > 0
        assert row["train"]["fps_total"] > 0
    assert result["mujoco_c"]["env_steps_per_s"] > 0
    assert {"mujoco", "mujoco_warp", "warp", "torch"} <= set(result["versions"])
    assert result["date"].endswith("UTC") and result["commit"]


def test_step_variants_benchmark_runs_each_variant_and_checks_against_eager(tmp_path):
    proc = bench("steps", "task=Cartpole", "num_envs=8", "steps=5", "repeat_steps=5", "check_steps=3",
                 "variants=default,randomize,deterministic", "device=cpu", f"out={tmp_path}")
    assert proc.returncode == 0, proc.stderr[-3000:]
    (path,) = tmp_path.glob("Cartpole_*_variants.json")
    result = json.loads(path.read_text())
    rows = result["rows"]
    assert [r["variant"] for r in rows] == ["default", "randomize", "deterministic"]
    assert all(r["env_steps_per_s"] > 0 for r in rows)
    assert all(r["repeatable"] for r in rows)  # Warp's CPU device is deterministic
    assert rows[0]["vs_eager"] == {"1": 0.0, "3": 0.0}  # on the CPU the default step is the eager one
    assert result["date"] and result["versions"]


def test_summarize_run_finds_threshold_epochs(tmp_path):
    rows = [{"epoch": e, "frame": 100 * e, "time": 2.0 * e, "episode/length_mean": 300.0 * e,
             "tracking/vx_abs_error": 1.0 / e, "health/nonfinite_worlds": float(e == 2)} for e in range(1, 6)]
    metrics = tmp_path / "metrics.jsonl"
    metrics.write_text("".join(json.dumps(r) + "\n" for r in rows))
    (tmp_path / "train.log").write_text("fps total: 10 epoch: 1\nfps total: 30 epoch: 2\nfps total: 50 epoch: 3\n")
    proc = bench("summarize", str(metrics), "episode/length_mean>=900", "tracking/vx_abs_error<0.3",
                 "--log", str(tmp_path / "train.log"), timeout=60)
    assert proc.returncode == 0, proc.stderr
    summary = json.loads(proc.stdout)
    assert summary["first_each"]["episode/length_mean>=900"]["epoch"] == 3
    assert summary["first_all"] == {"epoch": 4, "time_s": 8.0, "frame": 400}
    assert summary["health_totals"]["health/nonfinite_worlds"] == 1.0
    assert summary["fps_total_median"] == 40.0  # the first epoch (capture, compilation) is left out


def test_refresh_cost_benchmark_times_every_refresh_mode():
    proc = bench("refresh", "task=Cartpole", "num_envs=4", "steps=3", "device=cpu")
    assert proc.returncode == 0, proc.stderr[-3000:]
    for mode in ("none", "kinematics", "forward"):
        assert f"Cartpole refresh={mode}: " in proc.stdout


def test_count_step_ops_reports_each_task():
    proc = bench("ops", "tasks=Cartpole", "num_envs=4")
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "Cartpole (randomize=0): 2 ops before the physics," in proc.stdout


@pytest.mark.slow
def test_profile_training_reports_rollout_and_update_time(tmp_path):
    # On MuJoCo Warp: its rollout has few torch ops, so the policy's layers rank among the top ones.
    proc = bench("profile", "task=Cartpole", "num_envs=8", "warmup=1", "epochs=2", "device=cpu",
                 "overrides=physics=warp", f"out={tmp_path}")
    assert proc.returncode == 0, proc.stderr[-3000:]
    (path,) = tmp_path.glob("Cartpole_*_profile.json")
    result = json.loads(path.read_text())
    assert [row["epoch"] for row in result["epochs"]] == [2, 3]  # the warm-up epoch is not profiled
    for row in result["epochs"]:
        assert 0 < row["play_s"] < row["epoch_s"] and row["update_s"] > 0
        assert row["play_syncs"] is None  # counted on CUDA only
    assert any(op["op"] == "aten::addmm" for op in result["top_host_ops"])  # the policy's layers were profiled
    assert list(tmp_path.glob("Cartpole_*_trace.json"))


@pytest.mark.slow
def test_parallel_runs_stop_at_their_budget_and_are_summarised(tmp_path):
    job = "task=Cartpole num_envs=8 sim_device=cpu rl_device=cpu"
    proc = bench("parallel", str(tmp_path), "15", job, "--thresholds", "episode/length_mean>=1", "--stagger-s", "0",
                 timeout=400)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-3000:]
    assert (tmp_path / "job1" / "rc").read_text() == "job1 rc=124\n"  # stopped by SIGINT at the budget
    summary = json.loads((tmp_path / "job1" / "summary.json").read_text())
    assert summary["overrides"] == job and summary["epochs"] >= 1 and summary["date"].endswith("UTC")
    assert summary["first_all"]["epoch"] >= 1  # every episode lasts at least a step
    assert list((tmp_path / "job1" / "run").rglob("nn/*.pth"))  # its SIGINT checkpoint


def test_viewer_benchmark_finds_the_drawn_model_and_splits_the_cpus(monkeypatch):
    """`python -m benchmarks viewer`: a blank page counts no model pixels, one with the Ant's orange does; the CPUs
    split into a training half and a browser half, and one CPU is a one-line error."""
    import io

    import numpy as np
    from PIL import Image

    from benchmarks import viewer

    def png(colour):
        shot = np.zeros((800, 1280, 3), np.uint8)
        shot[200:300, 400:500] = colour
        buffer = io.BytesIO()
        Image.fromarray(shot).save(buffer, format="PNG")
        return buffer.getvalue()

    assert viewer.page_drawn(png((40, 40, 40))) == 0
    assert viewer.page_drawn(png((247, 97, 15))) == 100 * 100
    monkeypatch.setattr(viewer.os, "sched_getaffinity", lambda _: {0, 1, 2, 3})
    assert viewer.cpu_halves() == ([0, 1], [2, 3])
    monkeypatch.setattr(viewer.os, "sched_getaffinity", lambda _: {0})
    with pytest.raises(SystemExit, match="needs 2 or more CPUs"):
        viewer.cpu_halves()
