"""rsl_rl (`pip install -e '.[rslrl]'`, rsl-rl-lib 5-6): its `VecEnv` over a VecTask, and its own `OnPolicyRunner`.

`python train.py task=Cartpole train=CartpoleRslRl` trains with rsl_rl's PPO; `test=True checkpoint=<run>/model_N.pt`
plays the deterministic policy back. Checkpoints are rsl_rl's own format (`model_<iteration>.pt`: actor/critic/optimizer
state dicts, `iter`, `infos`); `infos` holds the task's identity, checked before loading.
"""

from __future__ import annotations

import contextlib
import copy
import inspect
import os
import sys
import time

import torch
from rsl_rl.env import VecEnv
from rsl_rl.runners import OnPolicyRunner
from rsl_rl.utils import resolve_callable
from tensordict import TensorDict

from isaacgym_envs.checkpoints import task_identity
from isaacgym_envs.config import annotation_type, check_value_types
from isaacgym_envs.rl.checkpoints import load_checkpoint
from isaacgym_envs.rl.libraries import EpisodeLog, numbered_files
from isaacgym_envs.rl.playback import PlaybackResult, play_policy
from isaacgym_envs.run_dirs import write_atomic
from isaacgym_envs.tasks.base.vec_task import VecTask
from isaacgym_envs.utils.errors import ConfigError

CHECKPOINT_GLOB = "model_<iteration>.pt"
# OnPolicyRunner's own keys (rsl-rl-lib 6.1 source) plus ours: max_iterations (what `learn` is given).
RUNNER_KEYS = frozenset("""num_steps_per_env max_iterations save_interval obs_groups algorithm actor critic logger
    check_for_nan torch_compile_mode run_name wandb_project neptune_project""".split())
RUNNER_REQUIRED = ("num_steps_per_env", "max_iterations", "save_interval", "algorithm", "actor", "critic")


class RslRlVecEnv(VecEnv):
    """rsl_rl's VecEnv over a VecTask: observation group "policy" (and "critic" for a task with `num_states`).

    Tensors stay on the task's RL device. `episode_length_buf` is the task's `progress_buf` (rsl_rl's
    `init_at_random_ep_len` writes into it). `log`, if given, sums finished episodes each step.
    """

    def __init__(self, task: VecTask, log: EpisodeLog | None = None) -> None:
        self.task = task
        self.log = log
        self.num_envs = task.num_envs
        self.num_actions = task.num_actions
        self.max_episode_length = task.max_episode_length
        self.device = task.rl_device
        self.cfg = {"task": task.cfg.name, "num_envs": task.num_envs}
        self.reset_all()

    def reset_all(self) -> None:
        self._obs = self.groups(self.task.reset())

    @property
    def episode_length_buf(self) -> torch.Tensor:
        return self.task.progress_buf

    @episode_length_buf.setter
    def episode_length_buf(self, value: torch.Tensor) -> None:
        self.task.progress_buf.copy_(value)

    def groups(self, obs: dict[str, torch.Tensor]) -> TensorDict:
        """A VecTask's obs dict as rsl_rl's observation groups."""
        groups = {"policy": obs["obs"]}
        if "states" in obs:
            groups["critic"] = obs["states"]
        return TensorDict(groups, batch_size=[self.num_envs], device=self.device)

    def get_observations(self) -> TensorDict:
        return self._obs

    def step(self, actions: torch.Tensor) -> tuple[TensorDict, torch.Tensor, torch.Tensor, dict]:
        with torch.inference_mode(False):  # rsl_rl rolls out in inference mode; the task's buffers must stay normal
            obs, rewards, dones, extras = self.task.step(actions)
        self._obs = self.groups(obs)
        if self.log is not None:
            self.log.step(rewards, dones)
        return self._obs, rewards, dones, {"time_outs": extras["time_outs"]}


class TaskRunner(OnPolicyRunner):
    """rsl_rl's OnPolicyRunner, saving atomically with the task's identity and env state in the checkpoint's
    `infos`."""

    def __init__(self, env: RslRlVecEnv, train_cfg: dict, log_dir: str | None, device: str) -> None:
        super().__init__(env, train_cfg, log_dir=log_dir, device=device)
        self.task_info = task_identity(env.task, library="rsl_rl")

    def save(self, path: str, infos: dict | None = None) -> None:
        infos = {**self.task_info, "env_state": self.env.task.get_env_state(), **(infos or {})}
        write_atomic(path, lambda tmp: super(TaskRunner, self).save(tmp, infos), fsync=True)

    def resume(self, path: str, map_location: str) -> None:
        """`load`, then the task's env state (terrain levels, randomization step count) and a reset of every world,
        so each starts on its saved level."""
        infos = self.load(path, map_location=map_location)
        if infos and infos.get("env_state"):
            with contextlib.redirect_stdout(EpisodeLog.console or sys.stdout):  # its note, past library_output's sink
                self.env.task.set_env_state(infos["env_state"])
            self.env.reset_all()


def _check_kwargs(section: dict, where: str, source: str, skip: int) -> None:
    """Keys of `section` must be keyword arguments of the class `section["class_name"]` (after `skip` positional)."""
    if not isinstance(section, dict) or "class_name" not in section:
        raise ConfigError(f"train.runner.{where} needs a class_name ({source})")
    try:
        cls = resolve_callable(section["class_name"])
    except (ImportError, AttributeError, ValueError):
        raise ConfigError(f"train.runner.{where}.class_name={section['class_name']!r} is not an rsl_rl class "
                          f"({source})") from None
    names = list(inspect.signature(cls.__init__).parameters)[1 + skip:]
    for key, value in section.items():
        if key == "class_name":
            continue
        if key not in names:
            raise ConfigError(f"Unknown config key 'train.runner.{where}.{key}' ({source}); allowed: "
                              f"{', '.join(n for n in names if n not in ('device', 'multi_gpu_cfg'))}")
        if key == "distribution_cfg" and value is not None:
            _check_kwargs(value, f"{where}.{key}", source, skip=1)
    annotations = {name: annotation_type(p.annotation) for name, p in inspect.signature(cls.__init__).parameters.items()
                   if p.annotation is not inspect.Parameter.empty}
    check_value_types({k: v for k, v in section.items() if k != "class_name"},
                      {name: spec for name, spec in annotations.items() if spec is not None}, f"train.runner.{where}",
                      source)


def check_runner_config(runner: dict, source: str) -> None:
    for key in runner:
        if key not in RUNNER_KEYS:
            raise ConfigError(f"Unknown config key 'train.runner.{key}' ({source}); allowed: "
                              f"{', '.join(sorted(RUNNER_KEYS))}")
    for key in RUNNER_REQUIRED:
        if key not in runner:
            raise ConfigError(f"train.runner.{key} is missing ({source})")
    for key in ("num_steps_per_env", "max_iterations", "save_interval"):
        if not isinstance(runner[key], int) or runner[key] <= 0:
            raise ConfigError(f"train.runner.{key}={runner[key]} is not allowed: it must be an integer > 0")
    _check_kwargs(runner["algorithm"], "algorithm", source, skip=3)  # PPO(actor, critic, storage, ...)
    for model in ("actor", "critic"):
        _check_kwargs(runner[model], model, source, skip=4)  # MLPModel(obs, obs_groups, obs_set, output_dim, ...)


def _check_checkpoint(path: str, task: VecTask) -> None:
    load_checkpoint(path, "rsl_rl").check_task(task.cfg.name, task.num_obs, task.num_actions)


def _runner(task: VecTask, runner_cfg: dict, log: EpisodeLog | None, run_dir: str | None, device: str):
    cfg = copy.deepcopy(runner_cfg)
    cfg.pop("max_iterations")
    cfg.setdefault("obs_groups", {"actor": ["policy"], "critic": ["critic" if task.num_states > 0 else "policy"]})
    return TaskRunner(RslRlVecEnv(task, log), cfg, log_dir=run_dir, device=device)


def train(task: VecTask, runner_cfg: dict, *, run_dir: str, device: str, seed: int, max_iterations: int | None,
          checkpoint: str | None) -> list[dict]:
    """Train with rsl_rl's OnPolicyRunner for `max_iterations` iterations in all (a resumed run continues its count)."""
    if checkpoint:
        _check_checkpoint(checkpoint, task)
    total = max_iterations or runner_cfg["max_iterations"]
    log = EpisodeLog(task, run_dir, max_epochs=total, horizon=runner_cfg["num_steps_per_env"])
    runner = _runner(task, runner_cfg, log, run_dir, device)
    if checkpoint:
        runner.resume(checkpoint, map_location=device)
        print(f"resuming from {checkpoint} (iteration {runner.current_learning_iteration})",
              file=EpisodeLog.console or sys.stdout)
    done = 0 if runner.current_learning_iteration is None else runner.current_learning_iteration + 1
    steps = runner_cfg["num_steps_per_env"] * task.num_envs
    start = time.perf_counter()

    def after_iteration(runner: OnPolicyRunner, it: int, loss_dict: dict, stats_dict: dict) -> None:
        row = log.end_iteration(it + 1, (it + 1) * steps, time.perf_counter() - start)
        writer = runner.logger.writer
        if writer is not None:
            for key, value in row.items():
                if key not in ("epoch", "frame", "time"):
                    writer.add_scalar(key, value, it)

    runner.iteration_callbacks.append(after_iteration)
    if total > done:
        runner.learn(num_learning_iterations=total - done)
    return log.history


def checkpoints(run_dir: str) -> dict[str, str]:
    """The checkpoints a run wrote, for the end-of-run `checkpoints:` line: the latest `model_<iteration>.pt`."""
    saved = numbered_files(os.path.join(run_dir, "model_*.pt"))
    return {"last": saved[-1]} if saved else {}


def play(task: VecTask, runner_cfg: dict, checkpoint: str, steps: int, *, run_dir: str, device: str) -> PlaybackResult:
    """Play rsl_rl's deterministic policy (`get_inference_policy`) from `checkpoint` back for `steps` steps."""
    _check_checkpoint(checkpoint, task)
    runner = _runner(task, runner_cfg, None, None, device)
    runner.load(checkpoint, map_location=device)
    policy = runner.get_inference_policy(device)
    return play_policy(task, lambda obs: policy(runner.env.groups(obs)), steps)
