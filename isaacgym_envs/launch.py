"""What one `train.py` job does once Hydra has composed its config."""

from __future__ import annotations

import contextlib
import os
import signal
import sys
import threading
import time
from dataclasses import replace

from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf
from rl_games.common import env_configurations, vecenv

from isaacgym_envs.api import build_task, resolve_devices
from isaacgym_envs.checkpoints import Checkpoint
from isaacgym_envs.config import ValidatedConfig, pick_seed, validate_config
from isaacgym_envs.config_files import job_files
from isaacgym_envs.distributed import assign_rank
from isaacgym_envs.render import RunDisplays
from isaacgym_envs.rl.checkpoints import load_checkpoint
from isaacgym_envs.rl.playback import PlaybackResult, play
from isaacgym_envs.rl.results import TrainResult, print_training_summary, seed_everything, summarize_training
from isaacgym_envs.rl.rlgames import (
    ENV_NAME,
    RlGamesVecEnv,
    TaskObserver,
    TrainingInterrupted,
    build_rlgames_params,
    build_sac_params,
    make_runner,
    register_task,
)
from isaacgym_envs.rl.summary_plot import plot_summary
from isaacgym_envs.rl.wandb_logger import start_from_config as start_wandb
from isaacgym_envs.run_dirs import is_storage_error, make_run_dir, storage_error, write_text_atomic
from isaacgym_envs.utils.errors import ConfigError


def run_dir_of_job() -> str:
    """This job's output folder (Hydra's run dir, or sweep dir / job subdir in a multirun)."""
    return HydraConfig.get().runtime.output_dir


@contextlib.contextmanager
def stop_on_first_interrupt(observer: TaskObserver):
    """First Ctrl-C: finish the epoch, save a checkpoint, stop cleanly. A second Ctrl-C aborts at once: one line,
    exit status 130, no cleanup (a KeyboardInterrupt raised at an arbitrary point, such as inside tensorboard's
    writer while it holds its lock, can make the cleanup hang; checkpoints and metrics.jsonl lines are whole
    files and lines either way, tensorboard may lose its last unflushed scalars)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def abort_now(signum, frame):
        try:
            sys.stdout.flush()
        except Exception:  # interrupted inside a write to stdout: leave it
            pass
        os.write(2, ("\n" + aborted_line(observer) + "\n").encode())
        os._exit(130)

    def request_stop(signum, frame):
        # First of all: a second Ctrl-C from now on aborts, also where the process started with SIGINT ignored (a
        # background job of a script, as `python -m benchmarks parallel` starts them).
        signal.signal(signal.SIGINT, abort_now)
        observer.stop_requested = True
        print("\nCtrl-C: saving a checkpoint at the end of this epoch (press again to abort without saving)",
              flush=True)

    previous = signal.signal(signal.SIGINT, request_stop)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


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
    Ctrl-C during training does (`stop_on_first_interrupt`). A write that fails for lack of space or permission is
    one OutputError line naming the file.
    """
    observer_box: list[TaskObserver] = []
    try:
        if not config.pbt.enabled or config.top.test:
            return _run(config, run_dir, save_config, observer_box)
        return run_pbt_learner(config, run_dir, save_config, observer_box)
    except KeyboardInterrupt:
        print("\n" + aborted_line(observer_box[0] if observer_box else None), file=sys.stderr, flush=True)
        raise SystemExit(130) from None
    except OSError as error:  # rl_games' mkdirs, tensorboard's event file, ...: name the path, not a traceback
        if is_storage_error(error) and error.filename:
            raise storage_error(str(error.filename), error) from None
        raise


def run_pbt_learner(config: ValidatedConfig, run_dir: str, save_config: bool,
                    observer_box: list[TaskObserver]) -> TrainResult:
    """One learner of a population (`pbt=pbt_default`): train, and at each PBT restart (isaacgym_envs/pbt/learner.py)
    build the task and the agent again from the chosen checkpoint, in this run dir, with the new hyperparameters."""
    from isaacgym_envs.pbt.learner import Learner, PbtRestart

    start = time.perf_counter()
    learner = Learner(with_seed(config, pick_seed(config.top.seed)), run_dir)  # one seed for all its restarts
    config = learner.start()
    while True:
        observer_box.clear()
        try:
            result = _run(config, run_dir, save_config, observer_box, learner)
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
        return replace(result, wall_time_s=wall, env_steps_per_s=observer_box[0].frames / wall)


def _finish_wandb(learner) -> None:
    """A learner's one wandb run spans all its restarts: it ends with the learner, not with a segment."""
    if learner.wandb is not None:
        learner.wandb.finish()
        learner.wandb = None


def aborted_line(observer: TaskObserver | None) -> str:
    """The one line a Ctrl-C that aborts (the second one, or one before training) leaves."""
    epochs = observer.history[-1]["epoch"] if observer is not None and observer.history else 0
    saved = observer.checkpoints if observer is not None else {}
    latest = saved.get("last") or saved.get("best")
    if observer is not None and not observer.show_progress:
        where = "during playback"
    else:
        where = f"during epoch {epochs + 1}, which is not saved" if epochs else "before the first epoch ended"
    return f"aborted (Ctrl-C) {where}; " + (f"latest checkpoint: {latest}" if latest else "no checkpoint was saved")


def _run(config: ValidatedConfig, run_dir: str, save_config: bool,
         observer_box: list[TaskObserver], learner=None) -> PlaybackResult | TrainResult:
    start = time.perf_counter()
    for note in [*config.top.notes(), *config.notes]:
        print(note)
    config = with_seed(config, pick_seed(config.top.seed))  # seed=-1: picked once per job, recorded
    if config.train.get("library", "rl_games") != "rl_games":  # train=<Task>RslRl / <Task>Skrl
        from isaacgym_envs.rl.libraries import run_library

        return run_library(config, run_dir, config.resolved if save_config else None)
    top = config.top
    ranks = assign_rank(top.seed, top.multi_gpu)  # under torchrun: this rank's GPU and seed
    if top.multi_gpu:
        sim_device = rl_device = ranks.device
    else:
        sim_device, rl_device = resolve_devices(top)
    checkpoint = Checkpoint.resolve(top.checkpoint, run_dir=run_dir, experiment=top.experiment, test=top.test)
    algo = config.train["params"]["algo"]["name"]
    if checkpoint is not None:
        checkpoint = load_checkpoint(checkpoint.path)  # with torch: readable, and rl_games' weights
        checkpoint.check_algo(algo)
    seed_everything(ranks.seed, top.torch_deterministic)
    resolved = config.resolved
    if not top.test:
        make_run_dir(run_dir)
    if save_config and not top.test and ranks.is_logger:
        write_text_atomic(os.path.join(run_dir, "config.yaml"), OmegaConf.to_yaml(OmegaConf.create(resolved)))

    task = build_task(config, sim_device, rl_device, seed=ranks.seed)
    wandb_run = displays = None
    observer = TaskObserver(progress=not top.test, verbose=top.verbose, experiment=top.experiment,
                            cpu=sim_device == "cpu")
    observer_box.append(observer)
    if learner is not None:  # PBT: its step at each epoch's end; the epochs' rows continue across its restarts
        observer.pbt, observer.history = learner, learner.history
    try:
        if learner is not None and learner.wandb is not None:  # PBT restart: the learner's run goes on
            wandb_run = learner.wandb
        else:
            wandb_run = start_wandb(top, run_dir, resolved)  # None unless wandb_activate (offline without a key)
            if learner is not None:
                learner.wandb = wandb_run
        observer.wandb = wandb_run
        displays = RunDisplays.open(task, top, run_dir, wandb_run)  # capture_video clips, headless=False viewer
        if checkpoint is not None:
            checkpoint.check_task(task.cfg.name, task.num_obs, task.num_actions)
        register_task(task, displays.on_step)
        check_observation_network(task, config.train, config.files.get("train"))
        build_params = build_sac_params if algo == "sac" else build_rlgames_params
        params = build_params(  # checkpoints are named after the experiment: runs/<experiment>/nn/<experiment>.pth
            config.train, task_name=top.experiment or config.task.name, num_envs=task.num_envs, rl_device=rl_device,
            seed=top.seed, run_dir=run_dir, max_epochs=top.max_iterations, multi_gpu=top.multi_gpu,
        )
        runner = make_runner(params, observer, verbose=top.verbose)
        if top.test:
            result = play(runner, RlGamesVecEnv(task, displays.on_step), checkpoint.path, top.test_steps, top.verbose)
            print(result.summary_line(top.test_steps, task.num_envs))
            return result
        interrupted = False
        try:
            with stop_on_first_interrupt(observer):
                runner.run({"train": True, "play": False, "checkpoint": checkpoint.path if checkpoint else None,
                            "sigma": top.sigma})
        except TrainingInterrupted as stop:
            print(f"interrupted: saved checkpoint {stop.checkpoint}")
            interrupted = True
        result = summarize_training(run_dir, observer.history, time.perf_counter() - start)
        if ranks.is_logger:
            print_training_summary(result, observer, interrupted)
            plot_summary(result.history, os.path.join(run_dir, "summary.png"), title=os.path.basename(run_dir))
        print(f"run dir: {run_dir}")
        return result
    finally:
        if displays is not None:
            displays.close()  # saves a clip still recording (and sends it to wandb)
        observer.close()
        if wandb_run is not None and learner is None:  # a PBT learner's run ends with the learner
            wandb_run.finish()
        release_rlgames(observer)
        task.close()


def check_observation_network(task, train: dict, source: str | None = None) -> None:
    """One-line errors for a train config (from `source`) that cannot take the task's observations (dict or
    image)."""
    import gymnasium

    params = train["params"]
    network, config = params.get("network", {}), params["config"]
    source = source or f"cfg/train/{task.cfg.name}PPO.yaml"
    if isinstance(task.observation_space, gymnasium.spaces.Dict):
        keys = ", ".join(task.observation_space.spaces)
        if network.get("name") != "actor_critic_dict":
            raise ConfigError(f"task {task.cfg.name} returns dict observations ({keys}); set "
                              f"train.params.network.name=actor_critic_dict ({source})")
        if config.get("normalize_input"):
            raise ConfigError(f"train.params.config.normalize_input=true does not work with dict observations in "
                              f"rl_games 1.6.5 (its RunningMeanStdObs fails to script); set it false: "
                              f"actor_critic_dict normalizes the vector keys itself ({source})")
    elif len(task.observation_space.shape) == 3 and "cnn" not in network:
        raise ConfigError(f"task {task.cfg.name} returns images {task.observation_space.shape}; the network needs "
                          f"a cnn section (type: conv2d, permute_input: false) ({source})")


def release_rlgames(observer: TaskObserver) -> None:
    """Close the agent's tensorboard writer (rl_games 1.6.5 never does: its thread, open event file and atexit hook
    would outlive the job) and drop rl_games' references to this job's agent and task, so that the next job of a
    multirun in this process starts with this one's device memory free."""
    agent, observer.algo = observer.algo, None
    close = getattr(getattr(agent, "writer", None), "close", None)
    if close is not None:
        close()
    registered = env_configurations.configurations.pop(ENV_NAME, None)
    if registered is not None:
        vecenv.vecenv_config.pop(registered["vecenv_type"], None)
