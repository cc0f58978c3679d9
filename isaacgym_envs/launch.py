"""What one `train.py` job does once Hydra has composed its config: config -> checkpoint -> job -> train or play.

`run` is the pipeline: the config's notes and seed, the devices of this rank, the checkpoint resolved and checked
(`isaacgym_envs.checkpoints`), then a `TrainingJob` (`isaacgym_envs.job`) that owns the task, the observer, wandb and
the displays while it trains or plays back. rsl_rl and skrl runs go to `isaacgym_envs.rl.libraries`; a PBT learner
runs one job per segment (`run_pbt_learner`).
"""

from __future__ import annotations

import time
from dataclasses import replace

from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig

from isaacgym_envs.api import resolve_devices
from isaacgym_envs.checkpoints import Checkpoint, epoch_limit
from isaacgym_envs.config import ValidatedConfig, pick_seed, validate_config
from isaacgym_envs.config_files import job_files
from isaacgym_envs.distributed import assign_rank
from isaacgym_envs.job import TrainingJob
from isaacgym_envs.rl.checkpoints import load_checkpoint
from isaacgym_envs.rl.playback import PlaybackResult
from isaacgym_envs.rl.results import TrainResult
from isaacgym_envs.run_dirs import is_storage_error, storage_error
from isaacgym_envs.utils.interrupts import exit_aborted


def run_dir_of_job() -> str:
    """This job's output folder (Hydra's run dir, or sweep dir / job subdir in a multirun)."""
    return HydraConfig.get().runtime.output_dir


def run_from_config(cfg: DictConfig) -> PlaybackResult | TrainResult:
    return run(validate_config(cfg, job_files()), run_dir_of_job(), save_config=True)


def with_seed(config: ValidatedConfig, seed: int) -> ValidatedConfig:
    """`config` with top-level `seed` (and the resolved copy that config.yaml records) set to `seed`."""
    resolved = {**config.resolved, "seed": seed}
    params = resolved.get("train", {}).get("params")
    if isinstance(params, dict) and "seed" in params:
        resolved["train"] = {**resolved["train"], "params": {**params, "seed": seed}}
    return replace(config, top=replace(config.top, seed=seed), resolved=resolved)


def run(config: ValidatedConfig, run_dir: str, save_config: bool = False) -> PlaybackResult | TrainResult:
    """Train (or resume, or play back) one policy; checkpoints and summaries go under `run_dir` (and with
    `save_config` the resolved config, as config.yaml). A playback (`test=True`) writes only what it produces
    there (videos, wandb), each saying where.

    A Ctrl-C outside training (start-up, playback) ends the process with one line and exit status 130, as a second
    Ctrl-C during training does (`job.stop_on_first_interrupt`). A write that fails for lack of space or permission
    is one OutputError line naming the file.
    """
    try:
        if config.pbt.enabled and not config.top.test:
            return run_pbt_learner(config, run_dir, save_config)
        return train_or_play(config, run_dir, save_config)
    except KeyboardInterrupt:  # before a job opened (one inside a job ends in TrainingJob.__exit__)
        exit_aborted(None, playback=config.top.test)
    except OSError as error:  # rl_games' mkdirs, tensorboard's event file, ...: name the path, not a traceback
        if is_storage_error(error) and error.filename:
            raise storage_error(str(error.filename), error) from None
        raise


def train_or_play(config: ValidatedConfig, run_dir: str, save_config: bool = False) -> PlaybackResult | TrainResult:
    """One job: config -> checkpoint resolved -> job -> train or play -> result."""
    start = time.perf_counter()
    config = announced(config)
    if config.train.get("library", "rl_games") != "rl_games":  # train=<Task>RslRl / <Task>Skrl
        from isaacgym_envs.rl.libraries import run_library

        return run_library(config, run_dir, config.resolved if save_config else None)
    job = rl_games_job(config, run_dir, save_config, start)
    if job.checkpoint is not None and not config.top.test:  # at or past the last epoch: TrainingFinished
        job.checkpoint.check_unfinished(epoch_limit(config.top.max_iterations, config.train))
    with job:
        return job.play() if config.top.test else job.train()


def announced(config: ValidatedConfig) -> ValidatedConfig:
    """Print the config's notes; seed=-1 is picked here, once per job, and recorded."""
    for note in [*config.top.notes(), *config.notes]:
        print(note)
    return with_seed(config, pick_seed(config.top.seed))


def rl_games_job(config: ValidatedConfig, run_dir: str, save_config: bool, start: float,
                 learner=None) -> TrainingJob:
    """The job of an rl_games config, not opened yet: this rank's devices, and its checkpoint resolved (auto: the
    newest of the experiment), loaded and checked against the agent before anything is built."""
    top = config.top
    ranks = assign_rank(top.seed, top.multi_gpu)  # under torchrun: this rank's GPU and seed
    sim_device, rl_device = (ranks.device, ranks.device) if top.multi_gpu else resolve_devices(top)
    checkpoint = Checkpoint.resolve(top.checkpoint, run_dir=run_dir, experiment=top.experiment, test=top.test)
    if checkpoint is not None:
        checkpoint = load_checkpoint(checkpoint.path)  # with torch: readable, and rl_games' weights
        checkpoint.check_algo(config.train["params"]["algo"]["name"])
    return TrainingJob(config, run_dir, ranks, sim_device, rl_device, checkpoint, start=start,
                       save_config=save_config, learner=learner)


def run_pbt_learner(config: ValidatedConfig, run_dir: str, save_config: bool) -> TrainResult:
    """One learner of a population (`pbt=pbt_default`): train, and at each PBT restart (isaacgym_envs/pbt/learner.py)
    build the task and the agent again from the chosen checkpoint, in this run dir, with the new hyperparameters."""
    from isaacgym_envs.pbt.learner import Learner, PbtRestart, learner_seed, seed_on_command_line

    start = time.perf_counter()
    seed = learner_seed(config.top.seed, config.pbt.policy_idx, seed_on_command_line(run_dir))
    learner = Learner(with_seed(config, pick_seed(seed)), run_dir)  # one seed for all its restarts
    job = None
    try:  # a Ctrl-C between segments: the line of the last segment's progress
        config = learner.start()
        while True:
            job = None
            segment_start = time.perf_counter()
            try:
                job = rl_games_job(announced(config), run_dir, save_config, segment_start, learner)
                with job:
                    result = job.train()
            except PbtRestart as restart:
                print(f"pbt: learner {learner.idx} restarts from {restart.checkpoint}")
                config = restart.config
                continue
            except Exception as error:
                learner.failed(error)
                _finish_wandb(learner)
                raise
            learner.finished(result)
            _finish_wandb(learner)
            wall = time.perf_counter() - start  # of all segments, restarts included
            return replace(result, wall_time_s=wall, env_steps_per_s=job.observer.frames / wall)
    except KeyboardInterrupt:
        exit_aborted(job.observer if job is not None else None)


def _finish_wandb(learner) -> None:
    """A learner's one wandb run spans all its restarts: it ends with the learner, not with a segment."""
    if learner.wandb is not None:
        learner.wandb.finish()
        learner.wandb = None
