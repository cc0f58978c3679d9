"""Other RL libraries on our tasks: `python train.py task=Cartpole train=CartpoleRslRl` (or `...Skrl`).

A train config with `library: rsl_rl` or `library: skrl` holds that library's own config under `runner:` (the dict
rsl_rl's `OnPolicyRunner` takes; the dict skrl's `skrl.utils.runner.torch.Runner` takes). train.py composes and
validates it like any other config, then `run_library` builds the task, hands it to the library through the
library's own env interface (`rslrl.RslRlVecEnv`, `skrl_runner.IsaacLabStyleEnv`) and trains or plays back.
Each run dir gets config.yaml, metrics.jsonl (one row per iteration: the task's reward terms and health counts,
episode/reward_mean and episode/length_mean), metrics.csv, summary.png, and the library's own checkpoints and
tensorboard files. docs/rl-libraries.md documents the adapters.
"""

from __future__ import annotations

import contextlib
import importlib
import json
import logging
import math
import os
import sys
import time

import torch
from omegaconf import OmegaConf

from isaacgym_envs.config import ValidatedConfig
from isaacgym_envs.tasks.base.vec_task import VecTask
from isaacgym_envs.utils.errors import ConfigError

# train.library -> (our module, the optional extra that installs the library: setup.py names it without `_`)
LIBRARIES = {"rsl_rl": ("isaacgym_envs.rl.rslrl", "rslrl"), "skrl": ("isaacgym_envs.rl.skrl_runner", "skrl")}
TRAIN_KEYS = ("library", "runner")


def require(library: str) -> None:
    """Import the library or fail with one line naming the pip command."""
    try:
        importlib.import_module(library)
    except ImportError:
        extra = LIBRARIES[library][1]
        raise ConfigError(f"train.library={library} needs the {library} package: pip install -e '.[{extra}]'") from None


def adapter_module(library: str):
    if library not in LIBRARIES:
        raise ConfigError(f"train.library={library!r} is not allowed; allowed: rl_games, {', '.join(LIBRARIES)}")
    require(library)
    return importlib.import_module(LIBRARIES[library][0])


def check_library_config(train: dict, task_name: str, source: str | None = None) -> None:
    """One-line errors for the train config (from `source`, default the task's shipped one) of another library (its
    keys checked against the library's API)."""
    library = train.get("library")
    source = source or f"cfg/train/{task_name}{'RslRl' if library == 'rsl_rl' else 'Skrl'}.yaml"
    module = adapter_module(library)
    for key in train:
        if key not in TRAIN_KEYS:
            raise ConfigError(f"Unknown config key 'train.{key}' ({source}); allowed: {', '.join(TRAIN_KEYS)}")
    if not isinstance(train.get("runner"), dict):
        raise ConfigError(f"The train config ({source}) needs a 'runner' section ({library}'s own config)")
    module.check_runner_config(train["runner"], source)




class EpisodeLog:
    """Finished-episode returns and lengths, summed on the device each step (no host sync), and one metrics row per
    training iteration: the task's reward terms and health counts plus the means of the episodes finished in that
    iteration. Rows are appended to <run_dir>/metrics.jsonl as they come, as rl_games runs do."""

    console = None  # the console while `library_output` sends the library's own prints nowhere (our lines go here)

    def __init__(self, task: VecTask, run_dir: str | None, max_epochs: int | None = None, horizon: int = 1) -> None:
        self.task = task
        self.run_dir = run_dir
        # With `max_epochs` (training), the per-epoch line of rl_games PPO runs (`progress.TrainingProgress`).
        self.progress = None
        if max_epochs is not None:
            from isaacgym_envs.rl.progress import CpuRun, TrainingProgress

            cpu = CpuRun(task.num_envs, horizon) if task.device.type == "cpu" else None
            self.progress = TrainingProgress(max_epochs, cpu=cpu, stream=self.console or sys.stdout)
        dev = task.rl_device
        self.returns = torch.zeros(task.num_envs, device=dev)
        self.lengths = torch.zeros(task.num_envs, device=dev)
        self.sums = torch.zeros(3, device=dev)  # finished episodes: return sum, length sum, count
        self.history: list[dict[str, float]] = []
        self.last_reward = float("nan")  # the latest iteration's mean (kept while no episode finishes)
        self.last_length = float("nan")

    def step(self, rewards: torch.Tensor, dones: torch.Tensor) -> None:
        self.returns += rewards
        self.lengths += 1
        done = dones.float()
        self.sums += torch.stack([(self.returns * done).sum(), (self.lengths * done).sum(), done.sum()])
        self.returns *= 1.0 - done
        self.lengths *= 1.0 - done

    def end_iteration(self, epoch: int, frame: int, elapsed: float) -> dict[str, float]:
        """Pop this iteration's scalars (one host sync), append the row and return it."""
        scalars = self.task.pop_log_scalars()
        reward_sum, length_sum, count = self.sums.tolist()
        self.sums.zero_()
        if count > 0:
            self.last_reward, self.last_length = reward_sum / count, length_sum / count
        running = not math.isfinite(self.last_reward)  # no episode has finished yet: label the running returns
        if not running:
            scalars["episode/reward_mean"] = self.last_reward
            scalars["episode/length_mean"] = self.last_length
        else:
            scalars["episode/running_reward_mean"] = float(self.returns.mean())
            scalars["episode/running_length_mean"] = float(self.lengths.mean())
        row = {"epoch": epoch, "frame": frame, "time": elapsed, **scalars}
        previous = self.history[-1]["frame"] if self.history else 0
        self.history.append(row)
        if self.progress is not None:
            prefix = "episode/running_" if running else "episode/"
            self.progress.update(epoch, frame, frame - previous, elapsed, scalars[prefix + "reward_mean"],
                                 scalars[prefix + "length_mean"], running=running)
        if self.run_dir is not None:
            with open(os.path.join(self.run_dir, "metrics.jsonl"), "a") as f:
                f.write(json.dumps(row) + "\n")
        return row


@contextlib.contextmanager
def library_output(verbose: bool):
    """The library's own console output (rsl_rl's model printout and iteration tables, skrl's seed line on stderr
    and again through Hydra's log) only with verbose=True, as rl_games' own output is; our per-epoch line and the
    end-of-run summary are printed either way (TrainingProgress holds the real stdout)."""
    if verbose:
        yield
        return
    EpisodeLog.console = sys.stdout
    loggers = [logging.getLogger(name) for name in ("skrl", "rsl_rl")]
    levels = [logger.level for logger in loggers]
    for logger in loggers:
        logger.setLevel(logging.WARNING)
    try:
        with open(os.devnull, "w") as sink, contextlib.redirect_stdout(sink):
            yield
    finally:
        for logger, level in zip(loggers, levels):
            logger.setLevel(level)
        EpisodeLog.console = None


def numbered_files(pattern: str) -> list[str]:
    """Files matching `pattern` (a glob with one `*`), ordered by the number the `*` stands for."""
    import glob
    import re

    head, _, tail = os.path.basename(pattern).partition("*")
    found = []
    for path in glob.glob(pattern):
        number = re.fullmatch(re.escape(head) + r"(\d+)" + re.escape(tail), os.path.basename(path))
        if number:
            found.append((int(number.group(1)), path))
    return [path for _, path in sorted(found)]


def print_library_summary(result, run_dir: str, experiment: str, checkpoints: dict[str, str]) -> None:
    """The end-of-run lines of rl_games runs (`results.print_training_summary`) for another library's run: epochs,
    env steps, rewards, the checkpoints it wrote, and runs/<experiment> pointed at this run."""
    from types import SimpleNamespace

    from isaacgym_envs.rl.results import print_training_summary
    from isaacgym_envs.run_dirs import update_latest_link

    link = update_latest_link(run_dir, experiment) if checkpoints and experiment else None
    frames = result.history[-1]["frame"] if result.history else 0
    print_training_summary(result, SimpleNamespace(frames=frames, checkpoints=checkpoints, latest_link=link,
                                                   experiment=experiment))


def run_library(config: ValidatedConfig, run_dir: str, resolved: dict | None = None):
    """`launch.run` for a `train.library` other than rl_games: train, continue from or play back a checkpoint."""
    from isaacgym_envs.api import build_task, resolve_devices
    from isaacgym_envs.rl.results import seed_everything, summarize_training
    from isaacgym_envs.rl.summary_plot import plot_summary
    from isaacgym_envs.run_dirs import make_run_dir, write_text_atomic

    start = time.perf_counter()
    top = config.top
    library = config.train["library"]
    module = adapter_module(library)
    if top.multi_gpu:
        raise ConfigError(f"multi_gpu=True is not supported with train.library={library} here; use rl_games")
    if top.test and not top.checkpoint:
        raise ConfigError(f"test=True needs checkpoint=PATH (a {module.CHECKPOINT_GLOB} under runs/<run>/)")
    if top.checkpoint == "auto":
        raise ConfigError(f"checkpoint=auto is for rl_games runs; with {library} pass checkpoint=PATH")
    sim_device, rl_device = resolve_devices(top)
    seed_everything(top.seed, top.torch_deterministic)
    make_run_dir(run_dir)
    if resolved is not None and not top.test:  # as launch._run: playback leaves only what it produces
        write_text_atomic(os.path.join(run_dir, "config.yaml"), OmegaConf.to_yaml(OmegaConf.create(resolved)))
    task = build_task(config, sim_device, rl_device, top.seed)
    try:
        runner_cfg = config.train["runner"]
        if top.test:
            with library_output(top.verbose):
                result = module.play(task, runner_cfg, top.checkpoint, top.test_steps, run_dir=run_dir,
                                     device=rl_device)
            print(result.summary_line(top.test_steps, task.num_envs))
            return result
        with library_output(top.verbose):
            history = module.train(task, runner_cfg, run_dir=run_dir, device=rl_device, seed=top.seed,
                                   max_iterations=top.max_iterations, checkpoint=top.checkpoint or None)
        result = summarize_training(run_dir, history, time.perf_counter() - start)
        print_library_summary(result, run_dir, top.experiment, module.checkpoints(run_dir))
        plot_summary(result.history, os.path.join(run_dir, "summary.png"), title=os.path.basename(run_dir))
        print(f"run dir: {run_dir}")
        return result
    finally:
        task.close()
