"""`hydra/launcher=population`: every job of a multirun at once, each in its own process, on this machine.

A PBT population must run concurrently (its learners compare themselves with each other as they train), which
Hydra's basic launcher cannot do: it runs jobs one after another in its own process. This launcher forks one
process per job (at most `max_parallel` at a time), sends each job's output to `<job dir>/train.log`, and waits.
A job that dies (killed, out of memory, a crash in native code) is only that job's loss: the others go on, and it
gets a failed `job_result.json` naming the signal, which the sweep summary reports; with `restarts: N` it is
started again up to N times (a PBT learner started again resumes from its newest workspace checkpoint).
`cfg/pbt/pbt_default.yaml` selects it; placement on several GPUs or nodes stays with the Ray and SLURM launchers.
"""


import logging
import os
import signal
import socket
import sys
import traceback
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Optional, Sequence

from hydra.core.config_store import ConfigStore
from hydra.core.hydra_config import HydraConfig
from hydra.core.utils import JobReturn, JobStatus, configure_log, filter_overrides, run_job, setup_globals
from hydra.plugins.launcher import Launcher
from hydra.types import HydraContext, TaskFunction
from omegaconf import DictConfig, open_dict, read_write

log = logging.getLogger(__name__)
LOG_FILE = "train.log"
MAX_NAME = 255  # bytes in one file name (ext4, xfs, NFS)


@dataclass
class PopulationLauncherConf:
    _target_: str = "hydra_plugins.isaacgym_envs_launcher.parallel_launcher.PopulationLauncher"
    max_parallel: Optional[int] = None  # jobs running at once; null: all of them (a population must run together)
    restarts: int = 0  # times a job that died (no record of its own) is started again


ConfigStore.instance().store(group="hydra/launcher", name="population", node=PopulationLauncherConf)


@dataclass
class _Job:
    idx: int
    overrides: list[str]
    config: DictConfig
    output_dir: str
    attempts: int = 0
    pid: int = 0
    status: str = "pending"  # pending, running, ok, failed, died


def describe_exit(code: int) -> str:
    """`os.waitstatus_to_exitcode`'s value in words: 'killed by SIGKILL' or 'exit status 3'."""
    if code < 0:
        try:
            return f"killed by {signal.Signals(-code).name}"
        except ValueError:
            return f"killed by signal {-code}"
    return f"exit status {code}"


class PopulationLauncher(Launcher):
    def __init__(self, max_parallel: Optional[int] = None, restarts: int = 0) -> None:
        if max_parallel is not None and max_parallel < 1:
            raise ValueError(f"hydra.launcher.max_parallel={max_parallel} is not allowed: it must be >= 1 or null")
        if restarts < 0:
            raise ValueError(f"hydra.launcher.restarts={restarts} is not allowed: it must be >= 0")
        self.max_parallel = max_parallel
        self.restarts = restarts
        self.config: Optional[DictConfig] = None
        self.task_function: Optional[TaskFunction] = None
        self.hydra_context: Optional[HydraContext] = None

    def setup(self, *, hydra_context: HydraContext, task_function: TaskFunction, config: DictConfig) -> None:
        self.config = config
        self.hydra_context = hydra_context
        self.task_function = task_function

    def launch(self, job_overrides: Sequence[Sequence[str]], initial_job_idx: int) -> Sequence[JobReturn]:
        setup_globals()
        assert self.config is not None and self.hydra_context is not None and self.task_function is not None
        configure_log(self.config.hydra.hydra_logging, self.config.hydra.verbose)
        Path(str(self.config.hydra.sweep.dir)).mkdir(parents=True, exist_ok=True)
        shared = set(job_overrides[0]).intersection(*job_overrides[1:]) if job_overrides else set()
        jobs = [self._prepare(initial_job_idx + i, list(overrides), [o for o in overrides if o not in shared])
                for i, overrides in enumerate(job_overrides)]
        limit = self.max_parallel or len(jobs)
        print(f"population launcher: {len(jobs)} jobs, {min(limit, len(jobs))} at a time; each job's output goes to "
              f"<job dir>/{LOG_FILE}", flush=True)
        running: dict[int, _Job] = {}
        pending = list(jobs)
        interrupted = False
        while pending or running:
            while pending and len(running) < limit and not interrupted:
                job = pending.pop(0)
                self._start(job)
                running[job.pid] = job
            if not running:
                break
            try:
                pid, status = os.wait()
            except KeyboardInterrupt:  # the jobs got the Ctrl-C too (same process group): wait for them to stop
                interrupted = True
                pending.clear()
                continue
            except ChildProcessError:
                break
            job = running.pop(pid, None)
            if job is None:
                continue
            if self._finished(job, os.waitstatus_to_exitcode(status)) and not interrupted:
                pending.insert(0, job)  # died, restarts left: start it again first
        _summarize_populations(jobs)
        if interrupted:
            raise KeyboardInterrupt
        return [self._job_return(job) for job in jobs]

    # -- one job ------------------------------------------------------------------------------------------------
    def _prepare(self, idx: int, overrides: list[str], varying: list[str]) -> _Job:
        sweep_config = self.hydra_context.config_loader.load_sweep_config(self.config, overrides)
        with open_dict(sweep_config):
            sweep_config.hydra.job.id = idx
            sweep_config.hydra.job.num = idx
        HydraConfig.instance().set_config(sweep_config)  # resolves ${hydra:job.num} in the subdir
        sweep = sweep_config.hydra.sweep
        if len(os.path.basename(str(sweep.subdir)).encode()) > MAX_NAME:
            # A PBT command line has many overrides: name the job dir by those that differ between jobs.
            short = f"{idx}_" + ",".join(varying).replace("/", "_")
            with read_write(sweep):
                sweep.subdir = short if len(short.encode()) <= MAX_NAME else str(idx)
        output_dir = os.path.abspath(os.path.join(str(sweep.dir), str(sweep.subdir)))
        return _Job(idx=idx, overrides=overrides, config=sweep_config, output_dir=output_dir)

    def _start(self, job: _Job) -> None:
        os.makedirs(job.output_dir, exist_ok=True)
        job.attempts += 1
        sys.stdout.flush()
        sys.stderr.flush()
        pid = os.fork()
        if pid == 0:  # the job's process: never returns into the launcher
            code = 1
            try:
                signal.signal(signal.SIGINT, signal.default_int_handler)
                fd = os.open(os.path.join(job.output_dir, LOG_FILE), os.O_WRONLY | os.O_CREAT | os.O_APPEND, 0o644)
                os.dup2(fd, 1)
                os.dup2(fd, 2)
                os.close(fd)
                run_job(hydra_context=self.hydra_context, task_function=self.task_function, config=job.config,
                        job_dir_key="hydra.sweep.dir", job_subdir_key="hydra.sweep.subdir")
                code = 0
            except BaseException:
                traceback.print_exc()
            finally:
                sys.stdout.flush()
                sys.stderr.flush()
                os._exit(code)
        job.pid, job.status = pid, "running"
        again = f" (attempt {job.attempts})" if job.attempts > 1 else ""
        print(f"population launcher: job {job.idx} [{' '.join(filter_overrides(job.overrides))}] started{again}, "
              f"pid {pid}, log {os.path.join(job.output_dir, LOG_FILE)}", flush=True)

    def _finished(self, job: _Job, code: int) -> bool:
        """Record how the job ended; True if it died and is to be started again."""
        from isaacgym_envs import sweep

        record = _own_record(job)
        if record is not None:
            job.status = "ok" if record.ok else "failed"
            print(f"population launcher: job {job.idx} {job.status}"
                  + (f": {record.error}" if record.error else ""), flush=True)
            return False
        if code == 0:  # a clean exit without a record: a task function that writes none (not train.py's)
            job.status = "ok"
            print(f"population launcher: job {job.idx} ok", flush=True)
            return False
        job.status = "died"
        how = describe_exit(code)
        print(f"population launcher: job {job.idx} (pid {job.pid}) {how} without a record of its own; the others go "
              f"on", flush=True)
        sweep_id = sweep._read_sweep_id(os.path.abspath(str(job.config.hydra.sweep.dir)))
        sweep.write_record(job.output_dir, sweep.JobRecord(
            job=job.idx, overrides=job.overrides, status="failed", error=f"the job's process was {how}" if code < 0
            else f"the job's process ended with {how} and no record of its own", run_dir=job.output_dir,
            host=socket.gethostname(), pid=job.pid, sweep_id=sweep_id))
        _record_death(job, how)
        if job.attempts <= self.restarts:
            print(f"population launcher: starting job {job.idx} again ({job.attempts} of {self.restarts} restarts)",
                  flush=True)
            return True
        return False

    def _job_return(self, job: _Job) -> JobReturn:
        ret = JobReturn(overrides=job.overrides, cfg=job.config, working_dir=job.output_dir,
                        task_name=str(job.config.hydra.job.name), status=JobStatus.COMPLETED)
        record = _own_record(job)
        ret.return_value = record.final_reward if record is not None and record.ok else None
        return ret


def _own_record(job: _Job) -> Any:
    """The job_result.json this attempt's process wrote (a record left by an earlier attempt does not count)."""
    from isaacgym_envs import sweep

    path = os.path.join(job.output_dir, sweep.JOB_RESULT)
    records = [r for r in sweep.read_records(job.output_dir) if r.pid == job.pid] if os.path.exists(path) else []
    return records[0] if records else None


def _record_death(job: _Job, how: str) -> None:
    """A PBT learner that died: a 'died' event in its workspace log (the population summary marks it)."""
    pbt = job.config.get("pbt")
    if pbt is None or not pbt.get("enabled"):
        return
    from isaacgym_envs.pbt import workspace
    from isaacgym_envs.pbt.summary import objective_curve

    folder = workspace.workspace_dir(str(pbt.workspace), job.output_dir)
    _, frame = objective_curve(job.output_dir)  # its env steps when it died, from its last logged epoch
    try:
        workspace.append_event(folder, int(pbt.policy_idx), {"event": "died", "run_dir": job.output_dir,
                                                             "frame": frame, "error": how, "pid": job.pid})
    except OSError as error:
        print(f"population launcher: could not record the death in {folder}: {error}", file=sys.stderr)


def _summarize_populations(jobs: list[_Job]) -> None:
    """The population summary of each PBT workspace the jobs used (isaacgym_envs.pbt.summary)."""
    folders = []
    for job in jobs:
        pbt = job.config.get("pbt")
        if pbt is not None and pbt.get("enabled"):
            from isaacgym_envs.pbt import workspace

            folder = workspace.workspace_dir(str(pbt.workspace), job.output_dir)
            if folder not in folders:
                folders.append(folder)
    for folder in folders:
        from isaacgym_envs.pbt.summary import PLOT, SUMMARY_MD, write_summary

        try:
            write_summary(folder)
        except OSError as error:
            print(f"population launcher: no population summary in {folder}: {error}", file=sys.stderr)
            continue
        print(f"population summary: {os.path.join(folder, SUMMARY_MD)}, {os.path.join(folder, PLOT)}", flush=True)
