"""Multirun sweeps: a record per job, a summary of the whole sweep, and the process exit status.

In a multirun (`python train.py -m ...`) each job goes through `run_job`, which never raises: a job that fails (a
bad value, NaN, a crash in the simulator) writes its error to `<job dir>/job_result.json` (its traceback to
`traceback.txt`) and the sweep goes on to the next job. When the multirun ends, the Hydra callback `SweepSummary`
reads the records back from the sweep dir and writes `summary.md`, `summary.csv` and `rewards.png` there. The
records on disk are the source of truth, so jobs run in this process (basic launcher), in Ray workers or as SLURM
jobs are summarised alike, and `exit_status()` tells train.py whether any job failed.

`python -m isaacgym_envs.sweep SWEEP_DIR` rebuilds the summary of a sweep that was cut short.
"""

from __future__ import annotations

import csv
import gc
import json
import math
import os
import socket
import sys
import tempfile
import time
import traceback
import uuid
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from hydra.core.hydra_config import HydraConfig
from hydra.experimental.callback import Callback
from hydra.types import RunMode
from omegaconf import DictConfig, OmegaConf

from isaacgym_envs.run_dirs import write_atomic, write_text_atomic
from isaacgym_envs.utils.errors import ConfigError

JOB_RESULT = "job_result.json"  # per job, in its output dir
TRACEBACK = "traceback.txt"  # per failed job (not for ConfigError: a user mistake needs no traceback)
SWEEP_ID = ".sweep_id"  # in the sweep dir: tells this sweep's records from those of an earlier one in the same dir
SUMMARY_MD, SUMMARY_CSV, REWARD_PLOT = "summary.md", "summary.csv", "rewards.png"
REWARD_KEY = "episode/reward_mean"  # the metrics.csv column that is plotted

# This process's last multirun, for train.py: its failed job count once summarised, and, while it runs, its sweep
# dir and id (so that a sweep cut short by an exception or Ctrl-C still gets a summary).
_failed_jobs: int | None = None
_open_sweep: tuple[str, str] | None = None


@dataclass
class JobInfo:
    """Who a job is: its number and overrides within the sweep, and where it writes."""

    num: int
    overrides: list[str]
    output_dir: str  # absolute: Hydra's sweep dir / subdir; also the rl_games run dir
    sweep_dir: str

    @classmethod
    def from_hydra(cls) -> JobInfo:
        hydra_cfg = HydraConfig.get()
        return cls(num=int(hydra_cfg.job.num), overrides=[str(o) for o in hydra_cfg.overrides.task],
                   output_dir=str(hydra_cfg.runtime.output_dir), sweep_dir=os.path.abspath(str(hydra_cfg.sweep.dir)))


@dataclass
class JobRecord:
    """What `job_result.json` holds. Rewards are mean episode returns; None where there is no value."""

    job: int
    overrides: list[str]
    status: str  # "ok" or "failed"
    error: str | None = None  # one line: the exception's message (with its type unless a ConfigError)
    final_reward: float | None = None  # last epoch's mean episode reward (playback: mean episode reward)
    best_reward: float | None = None
    env_steps_per_s: float | None = None  # frames / training time, as rl_games' 'fps total'
    wall_time_s: float | None = None
    run_dir: str = ""
    host: str = ""
    pid: int = 0
    sweep_id: str | None = None
    traceback_file: str | None = None

    @property
    def ok(self) -> bool:
        return self.status == "ok"


@dataclass
class SummaryResult:
    """A sweep's records, in job order, its markdown table and the files written."""

    records: list[JobRecord]
    markdown: str
    files: list[str] = field(default_factory=list)

    @property
    def failed(self) -> int:
        return sum(not r.ok for r in self.records)


JOB_DIR_EXCLUDES = "hydra.job.config.override_dirname.exclude_keys"


def name_jobs_by_what_varies(argv: list[str]) -> list[str]:
    """`argv` of a multirun plus an override that names each job dir `<num>_<the swept values>` only: the keys
    given one value (num_envs=16, rl_device=cpu, ...) are left out of `hydra.job.override_dirname`, as task and
    train are unless they are swept. Unchanged if not a multirun, or if it sets that list itself."""
    from hydra.core.override_parser.overrides_parser import OverridesParser
    from hydra.errors import HydraException

    if not any(arg in ("-m", "--multirun") for arg in argv) or any(a.startswith(JOB_DIR_EXCLUDES) for a in argv):
        return argv
    candidates = [arg for arg in argv if "=" in arg and not arg.startswith("-")]
    try:
        overrides = OverridesParser.create().parse_overrides(candidates)
    except HydraException:
        return argv  # Hydra reports the bad override itself
    swept = {o.key_or_group for o in overrides if o.is_sweep_override()}
    fixed = {o.key_or_group for o in overrides if not o.key_or_group.startswith("hydra")} - swept
    excluded = sorted(fixed | ({"task", "train"} - swept))
    return [*argv, f"{JOB_DIR_EXCLUDES}=[{','.join(excluded)}]"]


def is_multirun() -> bool:
    return HydraConfig.initialized() and HydraConfig.get().mode == RunMode.MULTIRUN


def _finite_or_none(value: Any) -> float | None:
    if value is None:
        return None
    value = float(value)
    return value if math.isfinite(value) else None


def _first_line(error: BaseException) -> str:
    lines = str(error).strip().splitlines()
    return lines[0] if lines else ""


def release_memory() -> None:
    """Collect the finished job's objects and hand cached GPU memory back, so the next job starts clean."""
    gc.collect()
    torch = sys.modules.get("torch")
    if torch is not None and torch.cuda.is_available() and torch.cuda.is_initialized():
        torch.cuda.empty_cache()


def run_job(cfg: DictConfig, run: Callable[[DictConfig], Any], job: JobInfo | None = None) -> float | None:
    """Run one multirun job without letting it raise; record how it went in its output dir.

    Returns the final mean reward (the value Optuna optimizes), or None when the job failed or finished no episode:
    the Optuna sweeper cannot convert None to a float, so it marks that trial FAIL and goes on. (NaN would not do:
    hydra-optuna-sweeper 1.3.0 then passes the NaN along with state FAIL and optuna rejects the call.)
    """
    job = job or JobInfo.from_hydra()
    start = time.perf_counter()
    record = JobRecord(job=job.num, overrides=job.overrides, status="ok", run_dir=job.output_dir,
                       host=socket.gethostname(), pid=os.getpid(), sweep_id=_read_sweep_id(job.sweep_dir))
    try:
        _record_result(record, run(cfg))
    except Exception as error:  # every failure of one job is that job's, never the sweep's
        _record_failure(record, error, job.output_dir)
        where = f"traceback: {record.traceback_file}" if record.traceback_file else f"job dir: {job.output_dir}"
        print(f"error: job {job.num} failed: {record.error} ({where})", file=sys.stderr, flush=True)
    finally:
        release_memory()
    if record.wall_time_s is None:
        record.wall_time_s = time.perf_counter() - start
    try:
        write_record(job.output_dir, record)
    except ConfigError as error:  # a full disk loses this job's record, not the sweep's other jobs
        print(f"warning: job {job.num}: its record was not written: {error}", file=sys.stderr, flush=True)
    return record.final_reward if record.ok else None


def _record_result(record: JobRecord, result: Any) -> None:
    """Copy a TrainResult's (or a test=True PlaybackResult's) numbers into the record."""
    if hasattr(result, "final_reward"):
        record.final_reward = _finite_or_none(result.final_reward)
        record.best_reward = _finite_or_none(result.best_reward)
        record.env_steps_per_s = _finite_or_none(result.env_steps_per_s)
        record.wall_time_s = _finite_or_none(result.wall_time_s)
    elif hasattr(result, "mean_reward"):
        record.final_reward = record.best_reward = _finite_or_none(result.mean_reward)


def _record_failure(record: JobRecord, error: Exception, output_dir: str) -> None:
    """One line for the record; the traceback goes to a file unless the error is a user mistake (ConfigError)."""
    record.status = "failed"
    if isinstance(error, ConfigError):
        record.error = _first_line(error)
        return
    record.error = f"{type(error).__name__}: {_first_line(error)}"
    record.traceback_file = os.path.join(output_dir, TRACEBACK)
    try:
        write_text_atomic(record.traceback_file, traceback.format_exc())
    except ConfigError:  # could not be written (disk full): the record says so instead
        record.traceback_file = None


def write_record(output_dir: str, record: JobRecord) -> None:
    write_text_atomic(os.path.join(output_dir, JOB_RESULT), json.dumps(asdict(record), indent=2) + "\n")


def _read_sweep_id(sweep_dir: str) -> str | None:
    try:
        return Path(sweep_dir, SWEEP_ID).read_text().strip() or None
    except OSError:
        return None


def read_records(sweep_dir: str, sweep_id: str | None = None) -> list[JobRecord]:
    """Every job record under `sweep_dir` (of sweep `sweep_id` only, when given), in job order."""
    records = []
    for path in sorted(Path(sweep_dir).rglob(JOB_RESULT)):
        try:
            data = json.loads(path.read_text())
            record = JobRecord(**data)
        except (OSError, ValueError, TypeError) as error:
            print(f"warning: skipping unreadable job record {path}: {error}", file=sys.stderr)
            continue
        if sweep_id is None or record.sweep_id == sweep_id:
            records.append(record)
    return sorted(records, key=lambda r: r.job)


def _varying_overrides(records: list[JobRecord]) -> tuple[list[str], dict[int, list[str]]]:
    """Overrides every job shares, and for each job the ones that tell it apart."""
    if not records:
        return [], {}
    common = set(records[0].overrides).intersection(*(r.overrides for r in records[1:]))
    shared = [o for o in records[0].overrides if o in common]
    return shared, {r.job: [o for o in r.overrides if o not in common] for r in records}


def _fmt(value: float | None, digits: int = 2) -> str:
    return "n/a" if value is None else f"{value:,.{digits}f}"


def _md_cell(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


def markdown_table(records: list[JobRecord], sweep_dir: str, finished: bool = True) -> str:
    shared, varying = _varying_overrides(records)
    failed = sum(not r.ok for r in records)
    lines = [f"# Sweep summary: {sweep_dir}", ""]
    if not finished:
        lines.append("**The sweep did not finish** (an error in the sweeper or launcher, or an interrupt): "
                     "jobs that had not finished are missing.")
    lines.append(f"{len(records)} jobs: {len(records) - failed} ok, {failed} failed.")
    if shared:
        lines.append(f"Overrides of every job: `{' '.join(shared)}`")
    lines += ["", "| job | overrides | status | final reward | best reward | env steps/s | wall time (s) | error |",
              "|---:|---|---|---:|---:|---:|---:|---|"]
    for r in records:
        lines.append("| " + " | ".join([
            str(r.job), _md_cell(" ".join(varying[r.job]) or "-"), r.status, _fmt(r.final_reward),
            _fmt(r.best_reward), _fmt(r.env_steps_per_s, 0), _fmt(r.wall_time_s, 1), _md_cell(r.error or ""),
        ]) + " |")
    return "\n".join(lines) + "\n"


CSV_COLUMNS = ["job", "overrides", "status", "final_reward", "best_reward", "env_steps_per_s", "wall_time_s", "error",
               "run_dir", "host"]


def write_csv(records: list[JobRecord], path: str) -> None:
    rows = []
    for r in records:
        row = {key: getattr(r, key) for key in CSV_COLUMNS if key != "overrides"}
        row["overrides"] = " ".join(r.overrides)
        rows.append({key: "" if row[key] is None else row[key] for key in CSV_COLUMNS})
    folder = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(prefix=".tmp_", dir=folder)
    with os.fdopen(fd, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=CSV_COLUMNS)
        writer.writeheader()
        writer.writerows(rows)
    os.replace(tmp, path)


def reward_curve(run_dir: str) -> tuple[list[float], list[float]]:
    """(frames, mean episode reward) per epoch from a job's metrics.csv; empty when it has none."""
    frames, rewards = [], []
    try:
        with open(os.path.join(run_dir, "metrics.csv"), newline="") as f:
            for row in csv.DictReader(f):
                if row.get(REWARD_KEY) not in (None, ""):
                    frames.append(float(row["frame"]))
                    rewards.append(float(row[REWARD_KEY]))
    except OSError:
        pass
    return frames, rewards


def plot_rewards(records: list[JobRecord], path: str, title: str) -> bool:
    """One PNG with every job's reward curve; False (and a note) when matplotlib is not installed."""
    try:
        from matplotlib.figure import Figure  # no pyplot: no global backend or figure state
    except ImportError:
        print("note: no reward plot: matplotlib is not installed (pip install -e .[sweep])")
        return False
    _, varying = _varying_overrides(records)
    fig = Figure(figsize=(9, 5), dpi=100, layout="constrained")
    ax = fig.subplots()
    for r in records:
        frames, rewards = reward_curve(r.run_dir)
        if frames:
            label = f"{r.job}: {' '.join(varying[r.job])}"
            ax.plot(frames, rewards, marker="." if len(frames) < 20 else None,
                    label=label if len(label) <= 80 else label[:77] + "...")
    save_curves(fig, ax, path, "mean episode reward", title, "no job logged an episode reward")
    return True


def save_curves(fig, ax, path: str, ylabel: str, title: str, empty: str) -> None:
    """Label a plot of curves against env steps (a legend, or `empty` when it has none) and save it as a PNG
    through a temporary file beside `path` and a rename: a reader never sees half a plot."""
    ax.set_xlabel("env steps")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(alpha=0.3)
    if ax.lines:
        ax.legend(fontsize="small", loc="best")
    else:
        ax.text(0.5, 0.5, empty, ha="center", va="center", transform=ax.transAxes)
    write_atomic(path, lambda tmp: fig.savefig(tmp, format="png"))


def write_summary(sweep_dir: str, records: list[JobRecord], finished: bool = True) -> SummaryResult:
    """summary.md, summary.csv and rewards.png in `sweep_dir`."""
    os.makedirs(sweep_dir, exist_ok=True)
    markdown = markdown_table(records, sweep_dir, finished)
    md_path, csv_path, png_path = (os.path.join(sweep_dir, n) for n in (SUMMARY_MD, SUMMARY_CSV, REWARD_PLOT))
    write_text_atomic(md_path, markdown)
    write_csv(records, csv_path)
    files = [md_path, csv_path]
    if plot_rewards(records, png_path, title=os.path.basename(os.path.normpath(sweep_dir))):
        files.append(png_path)
    return SummaryResult(records=records, markdown=markdown, files=files)


def summarize(sweep_dir: str, sweep_id: str | None = None, finished: bool = True) -> SummaryResult:
    """Read the records of sweep `sweep_id` (default: the one named in the dir) and write and print the summary."""
    sweep_id = sweep_id or _read_sweep_id(sweep_dir)
    records = read_records(sweep_dir, sweep_id)
    summary = write_summary(sweep_dir, records, finished)
    print(summary.markdown)
    print("summary: " + ", ".join(summary.files))
    if not records:
        print(f"error: no job of this sweep left a {JOB_RESULT} under {sweep_dir}", file=sys.stderr)
    elif summary.failed:
        print(f"error: {summary.failed} of {len(records)} jobs failed (see {SUMMARY_MD})", file=sys.stderr)
    return summary


class SweepSummary(Callback):
    """Hydra callback (`hydra.callbacks` in cfg/config.yaml): tags the sweep dir, then summarises the sweep's jobs.

    It runs in the process that launched the sweep; the jobs' records come from disk, so any launcher works as long
    as the jobs write to a file system this process sees (for Ray or SLURM across machines: a shared one).
    """

    def __init__(self) -> None:
        self.sweep_id: str | None = None

    def on_multirun_start(self, config: DictConfig, **kwargs: Any) -> None:
        global _failed_jobs, _open_sweep
        sweep_dir = str(config.hydra.sweep.dir)
        self.sweep_id = uuid.uuid4().hex
        write_text_atomic(os.path.join(sweep_dir, SWEEP_ID), self.sweep_id + "\n")
        _failed_jobs, _open_sweep = None, (sweep_dir, self.sweep_id)

    def on_multirun_end(self, config: DictConfig, **kwargs: Any) -> None:
        global _failed_jobs, _open_sweep
        summary = summarize(str(config.hydra.sweep.dir), self.sweep_id)
        _failed_jobs, _open_sweep = (summary.failed if summary.records else 1), None


def summarize_if_cut_short() -> None:
    """After `main()`: summarise a multirun that started but never reached its end (its sweep or launcher raised)."""
    global _failed_jobs, _open_sweep
    if _open_sweep is not None:
        sweep_dir, sweep_id = _open_sweep
        _open_sweep, _failed_jobs = None, 1
        summarize(sweep_dir, sweep_id, finished=False)


def exit_status() -> int:
    """1 if the last multirun of this process had a failed job (or no job record, or did not finish), else 0."""
    return 1 if _failed_jobs else 0


def _ray_gpus_per_job(gpus: float = 1) -> float:
    """`${ray_gpus_per_job:N}`: N GPUs per Ray job when the cluster has GPUs, else 0 (the job then runs on its CPU).

    Resolved by the Ray launcher after `ray.init`, so it sees the whole cluster, not just this machine.
    """
    ray = sys.modules.get("ray")
    if ray is not None and ray.is_initialized():
        has_gpu = ray.cluster_resources().get("GPU", 0) > 0
    else:
        import torch

        has_gpu = torch.cuda.is_available()
    return gpus if has_gpu else 0


OmegaConf.register_new_resolver("ray_gpus_per_job", _ray_gpus_per_job, replace=True)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        print("usage: python -m isaacgym_envs.sweep SWEEP_DIR", file=sys.stderr)
        sys.exit(2)
    result = summarize(sys.argv[1])
    sys.exit(1 if result.failed or not result.records else 0)
