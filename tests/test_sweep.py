"""Multiruns: per-job records and the sweep summary, the basic launcher, the Ray launcher and the Optuna sweeper.

The end-to-end tests run `train.py -m` on the CPU with a tiny Cartpole (16-32 envs, 2 epochs). The Ray and Optuna
tests need the `sweep` extra (`pip install -e .[sweep]`) and are skipped without it.
"""

from __future__ import annotations

import csv
import importlib.util
import json
import math
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
from pathlib import Path
from types import SimpleNamespace

import pytest
import torch
from omegaconf import OmegaConf

from isaacgym_envs import sweep
from isaacgym_envs.utils.errors import ConfigError

from conftest import ROOT, run_train

TINY_CARTPOLE = ("task=Cartpole", "max_iterations=2", "train.params.config.save_best_after=1")
ON_CPU = ("sim_device=cpu", "rl_device=cpu", "headless=True")
HAS_MATPLOTLIB = importlib.util.find_spec("matplotlib") is not None


def run_train_with(flags: list[str], *overrides: str, timeout: float = 600) -> subprocess.CompletedProcess:
    """`python train.py FLAGS <cpu overrides> OVERRIDES` (Hydra's flags such as -m must come before overrides)."""
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    return subprocess.run([sys.executable, "train.py", *flags, *ON_CPU, *overrides], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=timeout)


def job_dirs(sweep_dir: Path) -> list[Path]:
    return sorted(p.parent for p in sweep_dir.rglob(sweep.JOB_RESULT))


def csv_rows(path: Path) -> list[dict]:
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


@pytest.fixture
def fresh_sweep_state():
    """The module keeps the last multirun's outcome for train.py's exit status; isolate tests from each other."""
    sweep._failed_jobs, sweep._open_sweep = None, None
    yield
    sweep._failed_jobs, sweep._open_sweep = None, None


# ---- in-process: records, summary, exit status -------------------------------------------------------------------


def test_failed_job_is_recorded_with_its_traceback_and_does_not_raise(tmp_path, capsys):
    def crash(cfg):
        raise RuntimeError("simulation exploded\nsecond line")

    job = sweep.JobInfo(num=3, overrides=["seed=7"], output_dir=str(tmp_path / "3_seed=7"), sweep_dir=str(tmp_path))
    assert sweep.run_job(OmegaConf.create({}), crash, job) is None  # None: the Optuna sweeper marks the trial FAIL
    record = json.loads((tmp_path / "3_seed=7" / sweep.JOB_RESULT).read_text())
    assert record["status"] == "failed" and record["job"] == 3 and record["overrides"] == ["seed=7"]
    assert record["error"] == "RuntimeError: simulation exploded"
    assert record["wall_time_s"] >= 0
    trace = (tmp_path / "3_seed=7" / sweep.TRACEBACK).read_text()
    assert "Traceback" in trace and "simulation exploded" in trace
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: job 3 failed: RuntimeError: simulation exploded")


def test_config_error_job_has_one_line_and_no_traceback(tmp_path, capsys):
    def bad_value(cfg):
        raise ConfigError("num_envs=-1 is not allowed: it must be > 0")

    job = sweep.JobInfo(num=0, overrides=["num_envs=-1"], output_dir=str(tmp_path / "0"), sweep_dir=str(tmp_path))
    assert sweep.run_job(OmegaConf.create({}), bad_value, job) is None
    record = json.loads((tmp_path / "0" / sweep.JOB_RESULT).read_text())
    assert record["error"] == "num_envs=-1 is not allowed: it must be > 0" and record["traceback_file"] is None
    assert not (tmp_path / "0" / sweep.TRACEBACK).exists()
    assert len(capsys.readouterr().err.strip().splitlines()) == 1


def test_job_whose_dir_cannot_be_written_warns_and_does_not_raise(tmp_path, capsys):
    def crash(cfg):
        raise RuntimeError("simulation exploded")

    (tmp_path / "blocker").write_text("a file where the job dir should go")
    job = sweep.JobInfo(num=1, overrides=["seed=1"], output_dir=str(tmp_path / "blocker" / "1"),
                        sweep_dir=str(tmp_path))
    assert sweep.run_job(OmegaConf.create({}), crash, job) is None  # the sweep's next job still runs
    err = capsys.readouterr().err.strip().splitlines()
    assert err[0].startswith("error: job 1 failed: RuntimeError: simulation exploded (job dir: ")
    assert err[1].startswith("warning: job 1: its record was not written: cannot write ")
    assert "is a file, not a directory" in err[1] and len(err) == 2
    assert not list(tmp_path.rglob(".tmp_*"))


def test_finished_job_returns_its_final_reward(tmp_path):
    result = SimpleNamespace(final_reward=12.5, best_reward=20.0, env_steps_per_s=1000.0, wall_time_s=3.0)
    job = sweep.JobInfo(num=0, overrides=[], output_dir=str(tmp_path / "0"), sweep_dir=str(tmp_path))
    assert sweep.run_job(OmegaConf.create({}), lambda cfg: result, job) == 12.5
    record = json.loads((tmp_path / "0" / sweep.JOB_RESULT).read_text())
    assert (record["status"], record["best_reward"], record["env_steps_per_s"], record["wall_time_s"]) == (
        "ok", 20.0, 1000.0, 3.0)

    no_episode = SimpleNamespace(final_reward=math.nan, best_reward=math.nan, env_steps_per_s=10.0, wall_time_s=1.0)
    assert sweep.run_job(OmegaConf.create({}), lambda cfg: no_episode, job) is None
    record = json.loads((tmp_path / "0" / sweep.JOB_RESULT).read_text())
    assert record["status"] == "ok" and record["final_reward"] is None  # JSON null, not NaN


def write_job(sweep_dir: Path, num: int, overrides: list[str], status: str, sweep_id: str, rewards=()) -> None:
    run_dir = sweep_dir / f"{num}_{','.join(overrides)}"
    record = sweep.JobRecord(job=num, overrides=overrides, status=status, run_dir=str(run_dir), sweep_id=sweep_id,
                             final_reward=rewards[-1] if rewards else None, wall_time_s=1.0,
                             error=None if status == "ok" else "boom")
    sweep.write_record(str(run_dir), record)
    if rewards:
        with open(run_dir / "metrics.csv", "w") as f:
            f.write("epoch,frame,time,episode/reward_mean\n")
            f.writelines(f"{i + 1},{i * 256},{i * 0.1},{r}\n" for i, r in enumerate(rewards))


def test_summary_reads_this_sweeps_records_from_disk(tmp_path, fresh_sweep_state, capsys):
    callback = sweep.SweepSummary()
    config = OmegaConf.create({"hydra": {"sweep": {"dir": str(tmp_path)}}})
    callback.on_multirun_start(config)
    write_job(tmp_path, 0, ["task=Cartpole", "seed=1"], "ok", callback.sweep_id, rewards=[1.0, 5.0, 9.0])
    write_job(tmp_path, 1, ["task=Cartpole", "seed=2"], "failed", callback.sweep_id)
    write_job(tmp_path, 0, ["task=Cartpole", "seed=99"], "ok", "an-earlier-sweep", rewards=[3.0])  # stale record
    callback.on_multirun_end(config)

    rows = csv_rows(tmp_path / sweep.SUMMARY_CSV)
    assert [(r["job"], r["overrides"], r["status"]) for r in rows] == [
        ("0", "task=Cartpole seed=1", "ok"), ("1", "task=Cartpole seed=2", "failed")]
    assert float(rows[0]["final_reward"]) == 9.0 and rows[1]["final_reward"] == "" and rows[1]["error"] == "boom"
    markdown = (tmp_path / sweep.SUMMARY_MD).read_text()
    assert "2 jobs: 1 ok, 1 failed." in markdown and "Overrides of every job: `task=Cartpole`" in markdown
    assert "| 0 | seed=1 | ok | 9.00 |" in markdown and "| 1 | seed=2 | failed |" in markdown
    assert "seed=99" not in markdown
    assert (tmp_path / sweep.REWARD_PLOT).exists() == HAS_MATPLOTLIB
    assert "| 0 | seed=1 | ok" in capsys.readouterr().out
    assert sweep.exit_status() == 1


def test_sweep_cut_short_still_gets_a_summary(tmp_path, fresh_sweep_state):
    callback = sweep.SweepSummary()
    callback.on_multirun_start(OmegaConf.create({"hydra": {"sweep": {"dir": str(tmp_path)}}}))
    write_job(tmp_path, 0, ["seed=1"], "ok", callback.sweep_id, rewards=[1.0])
    sweep.summarize_if_cut_short()  # what train.py does after main() when the sweeper raised before its end
    assert "did not finish" in (tmp_path / sweep.SUMMARY_MD).read_text()
    assert len(csv_rows(tmp_path / sweep.SUMMARY_CSV)) == 1
    assert sweep.exit_status() == 1


def test_all_ok_sweep_exits_zero(tmp_path, fresh_sweep_state):
    callback = sweep.SweepSummary()
    config = OmegaConf.create({"hydra": {"sweep": {"dir": str(tmp_path)}}})
    callback.on_multirun_start(config)
    write_job(tmp_path, 0, ["seed=1"], "ok", callback.sweep_id, rewards=[1.0])
    callback.on_multirun_end(config)
    sweep.summarize_if_cut_short()  # nothing to do: the sweep ended
    assert sweep.exit_status() == 0


def open_event_files() -> list[str]:
    paths = []
    for fd in os.listdir("/proc/self/fd"):
        try:
            paths.append(os.readlink(f"/proc/self/fd/{fd}"))
        except OSError:
            pass
    return [p for p in paths if "tfevents" in p]


def test_sequential_jobs_in_one_process_leave_nothing_behind(tmp_path):
    """What the basic launcher does: two jobs in one process, the second must not inherit the first's state."""
    from rl_games.common import env_configurations, vecenv

    from isaacgym_envs import compose
    from isaacgym_envs.launch import run
    from isaacgym_envs.rl.rlgames import ENV_NAME

    def job(*overrides: str):
        config = compose([*TINY_CARTPOLE, *ON_CPU, "num_envs=16", *overrides])
        return run(config, str(tmp_path / overrides[0].replace("=", "_")))

    saved = (torch.are_deterministic_algorithms_enabled(), torch.backends.cudnn.benchmark,
             torch.backends.cudnn.deterministic)
    try:
        first = job("torch_deterministic=True")
        assert open_event_files() == []  # rl_games' tensorboard writer was closed
        assert not [t for t in threading.enumerate() if type(t).__name__ == "_EventLoggerThread"]
        assert ENV_NAME not in env_configurations.configurations and "MJWARP" not in vecenv.vecenv_config
        second = job("torch_deterministic=False")
        assert not torch.are_deterministic_algorithms_enabled()  # job 1's setting did not leak into job 2
        assert open_event_files() == []
    finally:
        torch.use_deterministic_algorithms(saved[0])
        torch.backends.cudnn.benchmark, torch.backends.cudnn.deterministic = saved[1:]
    assert first.run_dir != second.run_dir
    for result in (first, second):
        assert list(Path(result.run_dir, "summaries").glob("events.out.tfevents.*"))
        assert Path(result.run_dir, "nn", "Cartpole.pth").exists()


# ---- end to end: train.py -m -----------------------------------------------------------------------------------


def test_basic_launcher_runs_every_job_and_reports_the_bad_one(tmp_path):
    """A 2x2 grid in one process; task.env.numActions=2 does not match Cartpole's one actuator, which only the
    built model shows (the command line itself is valid), so jobs 1 and 3 fail and the sweep goes on."""
    sweep_dir = tmp_path / "grid"
    proc = run_train_with(["-m"], *TINY_CARTPOLE, "num_envs=16,32", "task.env.numActions=1,2",
                          f"hydra.sweep.dir={sweep_dir}")
    assert proc.returncode == 1, proc.stderr[-3000:]  # 1: a job failed; the sweep itself went on
    errors = [line for line in proc.stderr.splitlines() if line.startswith("error: job")]
    assert len(errors) == 2 and errors[0].startswith("error: job 1 failed: task.env.numActions=2 does not match")
    assert "Traceback" not in proc.stderr

    dirs = job_dirs(sweep_dir)
    assert len(dirs) == 4 and len({d.name for d in dirs}) == 4
    records = {r.job: r for r in sweep.read_records(str(sweep_dir))}
    assert sorted(records) == [0, 1, 2, 3]
    assert [records[n].status for n in range(4)] == ["ok", "failed", "ok", "failed"]
    event_files = set()
    for n in (0, 2):
        run_dir = Path(records[n].run_dir)
        assert run_dir.parent == sweep_dir and run_dir.name.startswith(f"{n}_")
        assert (run_dir / "nn" / "Cartpole.pth").exists() and (run_dir / "metrics.csv").exists()
        own = list((run_dir / "summaries").glob("events.out.tfevents.*"))
        assert own, run_dir  # each job writes its own tensorboard file into its own dir
        event_files |= {p.resolve() for p in own}
        assert records[n].final_reward is not None and records[n].env_steps_per_s > 0
    assert len(event_files) >= 2  # one per job, none shared (names alone may repeat: they carry the second it began)
    assert not list(Path(records[1].run_dir).glob("nn/*.pth"))

    rows = csv_rows(sweep_dir / sweep.SUMMARY_CSV)
    assert [r["status"] for r in rows] == ["ok", "failed", "ok", "failed"]
    assert "does not match the 1 actuators of the Cartpole model" in rows[1]["error"]
    assert "num_envs=16 task.env.numActions=2" in rows[1]["overrides"]
    markdown = (sweep_dir / sweep.SUMMARY_MD).read_text()
    assert "4 jobs: 2 ok, 2 failed." in markdown and markdown.count("\n| ") == 5  # header + 4 jobs
    assert (sweep_dir / sweep.REWARD_PLOT).exists() == HAS_MATPLOTLIB


def test_sweep_points_are_the_jobs_hydra_launches():
    from isaacgym_envs.sweep_points import sweep_points

    assert sweep_points(["task=Cartpole", "seed=1,2", "+train.params.config.mini_epochs=range(4,6)"]) == [
        ["task=Cartpole", "seed=1", "+train.params.config.mini_epochs=4"],
        ["task=Cartpole", "seed=1", "+train.params.config.mini_epochs=5"],
        ["task=Cartpole", "seed=2", "+train.params.config.mini_epochs=4"],
        ["task=Cartpole", "seed=2", "+train.params.config.mini_epochs=5"]]
    assert sweep_points(["num_envs=16"]) == [["num_envs=16"]]
    # Optuna picks its points as it goes: its base overrides are what is known; a glob is Hydra's to expand
    assert sweep_points(["hydra/sweeper=optuna_ppo", "seed=1,2", "num_envs=8"]) == [
        ["hydra/sweeper=optuna_ppo", "num_envs=8"]]
    assert sweep_points(["task=glob(Cart*)", "seed=1,2"]) == [["seed=1"], ["seed=2"]]
    with pytest.raises(ConfigError, match="does not support sweep type : INTERVAL_SWEEP"):
        sweep_points(["seed=interval(1,2)"])


@pytest.mark.parametrize("sweep_args, single_args", [
    (["task=Cartpole", "max_iteration=2"], ["task=Cartpole", "max_iteration=2"]),
    (["task=Antt"], ["task=Antt"]),
    (["task=Cartpole", "num_envs=16,0", "seed=1,2"], ["task=Cartpole", "num_envs=0"]),
    (["hydra/sweeper=optuna_ppo", "task=Cartpole", "num_envs=0", "seed=1,2"], ["task=Cartpole", "num_envs=0"]),
])
def test_every_job_of_a_sweep_is_validated_before_the_first_starts(tmp_path, sweep_args, single_args):
    """`-m` prints the line the single run would print, exits 2 and leaves no sweep dir: no Hydra error advising
    `+max_iteration=2`, no option list, no job launched with a bad value."""
    if "hydra/sweeper=optuna_ppo" in sweep_args:
        pytest.importorskip("hydra_plugins.hydra_optuna_sweeper.optuna_sweeper")
    sweep_dir = tmp_path / "sweep"
    proc = run_train_with(["-m"], *sweep_args, f"hydra.sweep.dir={sweep_dir}", timeout=120)
    single = run_train(*single_args, f"hydra.run.dir={tmp_path / 'run'}", timeout=120)
    assert (single.returncode, len(single.stderr.splitlines())) == (2, 1), single.stderr
    assert (proc.returncode, proc.stderr) == (2, single.stderr)
    assert not sweep_dir.exists() and not (tmp_path / "run").exists()


def test_single_run_keeps_one_line_errors_and_exit_2(tmp_path):
    proc = run_train("task=Cartpole", "num_envs=-1", f"hydra.run.dir={tmp_path / 'run'}")
    assert proc.returncode == 2
    assert proc.stderr.strip() == "error: num_envs=-1 is not allowed: it must be > 0"
    assert not (tmp_path / "run" / sweep.JOB_RESULT).exists()


def run_in_own_session(args: list[str], env: dict, timeout: float) -> tuple[subprocess.CompletedProcess, int]:
    """Run train.py in a new process group and kill that whole group if it outlives `timeout` (Ray starts
    daemons of its own); returns the finished process and its pid."""
    proc = subprocess.Popen([sys.executable, "train.py", *args], cwd=ROOT, env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        out, err = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        out, err = proc.communicate()
        pytest.fail(f"train.py -m did not finish in {timeout} s:\n{err[-3000:]}")
    return subprocess.CompletedProcess(proc.args, proc.returncode, out, err), proc.pid


def processes_mentioning(text: str) -> list[int]:
    pids = []
    for pid in filter(str.isdigit, os.listdir("/proc")):
        try:
            if text.encode() in Path(f"/proc/{pid}/cmdline").read_bytes():
                pids.append(int(pid))
        except OSError:
            pass
    return pids


@pytest.mark.slow
def test_ray_launcher_runs_jobs_in_ray_workers(tmp_path):
    pytest.importorskip("hydra_plugins.hydra_ray_launcher.ray_launcher")
    ray_tmp = tempfile.mkdtemp(prefix="ray", dir="/tmp")  # short: Ray's socket paths must fit in 107 characters
    env = {k: v for k, v in os.environ.items() if k != "RAY_ADDRESS"}
    env.update(PYTHONUNBUFFERED="1", RAY_TMPDIR=ray_tmp, RAY_USAGE_STATS_ENABLED="0",
               RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER="0")  # single-node mode: Ray binds and talks on 127.0.0.1 only
    sweep_dir = tmp_path / "ray"
    try:
        proc, driver_pid = run_in_own_session(
            ["-m", "hydra/launcher=ray_per_gpu", "hydra.launcher.ray.init.address=local",
             "+hydra.launcher.ray.init.num_cpus=2", *ON_CPU, *TINY_CARTPOLE, "num_envs=16", "seed=1,2",
             f"hydra.sweep.dir={sweep_dir}"],
            env, timeout=300)
        assert proc.returncode == 0, proc.stderr[-3000:]
        records = sweep.read_records(str(sweep_dir))
        assert [(r.job, r.status) for r in records] == [(0, "ok"), (1, "ok")]
        assert driver_pid not in {r.pid for r in records} and len({r.pid for r in records}) == 2
        for record in records:
            assert (Path(record.run_dir) / "nn" / "Cartpole.pth").exists()
            assert list(Path(record.run_dir, "nn").glob("last_Cartpole_ep_2_*.pth"))
        assert len(csv_rows(sweep_dir / sweep.SUMMARY_CSV)) == 2
        assert processes_mentioning(ray_tmp) == []  # the driver's exit took Ray's daemons with it
    finally:
        for pid in processes_mentioning(ray_tmp):  # only Ray processes of this test's own session
            os.kill(pid, signal.SIGKILL)
        shutil.rmtree(ray_tmp, ignore_errors=True)


def test_plugin_configs_compose():
    pytest.importorskip("hydra_plugins.hydra_optuna_sweeper.optuna_sweeper")
    pytest.importorskip("hydra_plugins.hydra_submitit_launcher.submitit_launcher")
    pytest.importorskip("hydra_plugins.hydra_ray_launcher.ray_launcher")
    from isaacgym_envs.api import compose_config

    overrides = ["hydra/launcher=ray_per_gpu", "hydra/sweeper=optuna_ppo"]
    ray_cfg = compose_config(overrides, return_hydra_config=True).hydra
    slurm = compose_config(["hydra/launcher=slurm_per_gpu"], return_hydra_config=True).hydra
    assert ray_cfg.launcher._target_ == "hydra_plugins.hydra_ray_launcher.ray_launcher.RayLauncher"
    assert OmegaConf.to_container(ray_cfg.launcher.ray.remote) == {
        "num_gpus": "${ray_gpus_per_job:1}", "num_cpus": 1, "max_calls": 1}
    assert sweep._ray_gpus_per_job(1) == (1 if torch.cuda.is_available() else 0)
    assert ray_cfg.sweeper._target_.endswith("OptunaSweeper") and ray_cfg.sweeper.direction == "maximize"
    assert "train.params.config.learning_rate" in ray_cfg.sweeper.params
    assert slurm.launcher._target_.endswith("SlurmLauncher") and slurm.launcher.gpus_per_node == 1
    assert slurm.callbacks.sweep_summary._target_ == "isaacgym_envs.sweep.SweepSummary"


@pytest.mark.slow
def test_optuna_sweeper_config_composes_and_two_trials_run(tmp_path):
    pytest.importorskip("hydra_plugins.hydra_optuna_sweeper.optuna_sweeper")
    composed = run_train_with(["--cfg", "job"], "hydra/sweeper=optuna_ppo", timeout=120)
    assert composed.returncode == 0, composed.stderr[-3000:]
    assert "learning_rate" in composed.stdout and "direction" not in composed.stdout  # sweeper keys stay in hydra

    sweep_dir = tmp_path / "optuna"
    proc = run_train_with(["-m"], "hydra/sweeper=optuna_ppo", "hydra.sweeper.n_trials=2", *TINY_CARTPOLE,
                          "num_envs=16", f"hydra.sweep.dir={sweep_dir}")
    assert proc.returncode == 0, proc.stderr[-3000:]
    records = sweep.read_records(str(sweep_dir))
    assert [(r.job, r.status) for r in records] == [(0, "ok"), (1, "ok")]
    assert all(any(o.startswith("train.params.config.learning_rate=") for o in r.overrides) for r in records)
    best = OmegaConf.load(sweep_dir / "optimization_results.yaml")
    assert best.best_value == pytest.approx(max(r.final_reward for r in records))
    assert len(csv_rows(sweep_dir / sweep.SUMMARY_CSV)) == 2
