"""One rl_games training job: the task, its observer, the wandb run and the displays, opened and closed together.

`TrainingJob` is to a run what rsl_rl's OnPolicyRunner is to its env, algorithm and logger: one object owns what
the run holds open, `with` opens it all and closes it all, and `train()` / `play()` use it. `isaacgym_envs.launch`
decides the config, the devices and the checkpoint; the job does the rest.
"""

from __future__ import annotations

import contextlib
import os
import signal
import sys
import threading
import time
from typing import TYPE_CHECKING

from omegaconf import OmegaConf
from rl_games.common import env_configurations, vecenv

from isaacgym_envs.api import build_task
from isaacgym_envs.render import RunDisplays
from isaacgym_envs.rl import playback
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
from isaacgym_envs.run_dirs import make_run_dir, write_text_atomic
from isaacgym_envs.utils.errors import ConfigError
from isaacgym_envs.utils.interrupts import aborted_line, exit_aborted

if TYPE_CHECKING:
    from isaacgym_envs.checkpoints import Checkpoint
    from isaacgym_envs.config import ValidatedConfig
    from isaacgym_envs.distributed import RankAssignment


class TrainingJob:
    """`with TrainingJob(...) as job: job.train()` (or `job.play()` for test=True).

    Entering seeds the generators, makes the run dir and writes config.yaml (training only), then builds the task
    and opens the observer, wandb and the displays; the checkpoint is checked against the built task. Leaving
    closes them again, whatever happened: a clip still recording is saved (and sent to wandb), wandb is finished
    (a PBT learner's run goes on: it ends with the learner), rl_games lets go of the task. A Ctrl-C outside
    training ends the process there with one line saying how far it got (`exit_aborted`).
    """

    def __init__(self, config: ValidatedConfig, run_dir: str, ranks: RankAssignment, sim_device: str,
                 rl_device: str, checkpoint: Checkpoint | None, *, start: float, save_config: bool = False,
                 learner=None) -> None:
        self.config, self.run_dir, self.ranks = config, run_dir, ranks
        self.sim_device, self.rl_device = sim_device, rl_device
        self.checkpoint = checkpoint  # resolved and checked against rl_games and the agent (launch.rl_games_job)
        self.start = start  # time.perf_counter() when the job began: its wall time counts the start-up
        self.save_config = save_config  # write the resolved config as config.yaml
        self.learner = learner  # a PBT learner (isaacgym_envs.pbt.learner.Learner) whose segment this job is
        self.task = self.observer = self.wandb = self.displays = self.runner = None

    def __enter__(self) -> TrainingJob:
        try:
            self._open()
        except BaseException as error:
            self.__exit__(type(error), error, error.__traceback__)
            raise
        return self

    def __exit__(self, kind, error, traceback) -> None:
        try:
            self.close()
        except KeyboardInterrupt:  # while a clip is written or wandb finishes
            kind = KeyboardInterrupt
        if kind is not None and issubclass(kind, KeyboardInterrupt):
            exit_aborted(self.observer)

    def _open(self) -> None:
        config, top, ranks, learner = self.config, self.config.top, self.ranks, self.learner
        seed_everything(ranks.seed, top.torch_deterministic)
        if not top.test:
            make_run_dir(self.run_dir)
        if self.save_config and not top.test and ranks.is_logger:
            write_text_atomic(os.path.join(self.run_dir, "config.yaml"),
                              OmegaConf.to_yaml(OmegaConf.create(config.resolved)))
        task = self.task = build_task(config, self.sim_device, self.rl_device, seed=ranks.seed)
        observer = self.observer = TaskObserver(progress=not top.test, verbose=top.verbose,
                                                experiment=top.experiment, cpu=self.sim_device == "cpu")
        if learner is not None:  # PBT: its step at each epoch's end; the epochs' rows continue across its restarts
            observer.pbt, observer.history = learner, learner.history
        if learner is not None and learner.wandb is not None:  # PBT restart: the learner's run goes on
            self.wandb = learner.wandb
        else:
            self.wandb = start_wandb(top, self.run_dir, config.resolved)  # None unless wandb_activate
            if learner is not None:
                learner.wandb = self.wandb
        observer.wandb = self.wandb
        self.displays = RunDisplays.open(task, top, self.run_dir, self.wandb)  # capture_video clips, the viewer
        if self.checkpoint is not None:
            self.checkpoint.check_task(task.cfg.name, task.num_obs, task.num_actions)
        register_task(task, self.displays.on_step)
        check_observation_network(task, config.train, config.files.get("train"))
        build_params = build_sac_params if config.train["params"]["algo"]["name"] == "sac" else build_rlgames_params
        params = build_params(  # checkpoints are named after the experiment: runs/<experiment>/nn/<experiment>.pth
            config.train, task_name=top.experiment or config.task.name, num_envs=task.num_envs,
            rl_device=self.rl_device, seed=top.seed, run_dir=self.run_dir, max_epochs=top.max_iterations,
            multi_gpu=top.multi_gpu,
        )
        self.runner = make_runner(params, observer, verbose=top.verbose)

    @property
    def checkpoint_path(self) -> str:
        return self.checkpoint.path if self.checkpoint is not None else ""

    def play(self) -> playback.PlaybackResult:
        """Play the checkpoint back for `test_steps` steps (test=True) and print its one-line summary."""
        top = self.config.top
        result = playback.play(self.runner, RlGamesVecEnv(self.task, self.displays.on_step), self.checkpoint_path,
                      top.test_steps, top.verbose)
        print(result.summary_line(top.test_steps, self.task.num_envs))
        return result

    def train(self) -> TrainResult:
        """Train (or resume the checkpoint) to `max_iterations`; the first Ctrl-C saves and stops at the epoch's end.
        Rank 0 prints the end-of-run lines and draws summary.png."""
        top, observer = self.config.top, self.observer
        interrupted = False
        try:
            with stop_on_first_interrupt(observer):
                self.runner.run({"train": True, "play": False, "checkpoint": self.checkpoint_path or None,
                                 "sigma": top.sigma})
        except TrainingInterrupted as stop:
            print(f"interrupted: saved checkpoint {stop.checkpoint}")
            interrupted = True
        result = summarize_training(self.run_dir, observer.history, time.perf_counter() - self.start)
        if self.ranks.is_logger:
            print_training_summary(result, observer, interrupted)
            plot_summary(result.history, os.path.join(self.run_dir, "summary.png"),
                         title=os.path.basename(self.run_dir))
        print(f"run dir: {self.run_dir}")
        return result

    def close(self) -> None:
        """Close what `_open` opened, the displays first (their last clip goes to wandb before it finishes)."""
        if self.displays is not None:
            self.displays.close()
        if self.observer is not None:
            self.observer.close()
        if self.wandb is not None and self.learner is None:  # a PBT learner's run ends with the learner
            self.wandb.finish()
        if self.observer is not None:
            release_rlgames(self.observer)
        if self.task is not None:
            self.task.close()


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
