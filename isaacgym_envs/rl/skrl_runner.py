"""skrl 2.x (`pip install -e '.[skrl]'`): skrl's own PPO, trainer and checkpoints on a VecTask.

skrl 2 has no IsaacGymEnvs wrapper any more (1.4's `wrapper="isaacgym-preview4"`, which tests/test_skrl_contract.py
runs on our VecTask unchanged). Its Isaac Lab wrapper fits a batched torch task best, so `IsaacLabStyleEnv` is the
thinnest object `wrap_env(env, wrapper="isaaclab")` accepts: Isaac Lab's `step` -> (obs groups, reward, terminated,
truncated, extras) and `reset(seed) -> (obs groups, extras)` over `VecTask.step` / `reset`. The train config's
`runner` is the dict skrl's `skrl.utils.runner.torch.Runner` takes (models / memory / agent / trainer).
`python train.py task=Cartpole train=CartpoleSkrl` trains; `test=True checkpoint=<run>/checkpoints/best_agent.pt`
plays the deterministic policy (the Gaussian's mean) back.
"""

from __future__ import annotations

import copy
import dataclasses
import os
import time

import torch
from skrl.envs.wrappers.torch import wrap_env
from skrl.utils.runner.torch import Runner

from isaacgym_envs.checkpoints import task_identity
from isaacgym_envs.config import annotation_type, check_value_types
from isaacgym_envs.rl.checkpoints import load_checkpoint
from isaacgym_envs.rl.libraries import EpisodeLog, numbered_files
from isaacgym_envs.rl.playback import PlaybackResult, play_policy
from isaacgym_envs.tasks.base.vec_task import VecTask
from isaacgym_envs.utils.errors import ConfigError

CHECKPOINT_GLOB = "checkpoints/agent_<timestep>.pt"
RUNNER_KEYS = ("seed", "models", "memory", "agent", "trainer")


class IsaacLabStyleEnv:
    """A VecTask as the Isaac Lab env skrl's `IsaacLabWrapper` drives: obs group "policy" (and "critic" for a task
    with `num_states`); `terminated` excludes time-outs, which come as `truncated`. Tensors stay on the RL device.

    `log`, if given, sums finished episodes each step and closes a metrics row every `rollouts` steps (one skrl PPO
    update); `agent`, once set, receives those rows through its own `track_data`.
    """

    def __init__(self, task: VecTask, log: EpisodeLog | None = None, rollouts: int = 0) -> None:
        self.task = task
        self.unwrapped = self
        self.num_envs = task.num_envs
        self.device = task.rl_device
        self.single_observation_space = {"policy": task.observation_space}
        if task.num_states > 0:
            self.single_observation_space["critic"] = task.state_space
        self.single_action_space = task.action_space
        self.log = log
        self.rollouts = rollouts
        self.agent = None
        self.steps = 0
        self.start = time.perf_counter()

    def _groups(self, obs: dict[str, torch.Tensor]) -> dict[str, torch.Tensor]:
        groups = {"policy": obs["obs"]}
        if "states" in obs:
            groups["critic"] = obs["states"]
        return groups

    def reset(self, seed: int | None = None, options: dict | None = None) -> tuple[dict[str, torch.Tensor], dict]:
        return self._groups(self.task.reset()), {}

    def step(self, actions: torch.Tensor):
        obs, rewards, dones, extras = self.task.step(actions)
        truncated = extras["time_outs"]
        terminated = dones & ~truncated
        if self.log is not None:
            self.log.step(rewards, dones)
            self.steps += 1
            if self.steps % self.rollouts == 0:
                self._end_iteration()
        return self._groups(obs), rewards, terminated, truncated, {}

    def _end_iteration(self) -> None:
        iteration = self.steps // self.rollouts
        row = self.log.end_iteration(iteration, self.steps * self.num_envs, time.perf_counter() - self.start)
        if self.agent is not None:
            for key, value in row.items():
                if key not in ("epoch", "frame", "time"):
                    self.agent.track_data(key, value)

    def close(self) -> None:
        pass  # the task is closed by its owner


class _TaskInfo:
    """The task's identity as a checkpoint module of skrl's agent (its checkpoints hold modules' state dicts)."""

    def __init__(self, info: dict) -> None:
        self.info = info
        self.loaded: dict | None = None

    def state_dict(self) -> dict:
        return dict(self.info)

    def load_state_dict(self, state: dict) -> None:
        self.loaded = dict(state)


def check_runner_config(runner: dict, source: str) -> None:
    """Unknown keys of skrl's agent / trainer config (its dataclasses) fail here with one line, not in a traceback."""
    from skrl.agents.torch.ppo import PPO_CFG
    from skrl.trainers.torch import SequentialTrainerCfg

    for key in runner:
        if key not in RUNNER_KEYS:
            raise ConfigError(f"Unknown config key 'train.runner.{key}' ({source}); allowed: {', '.join(RUNNER_KEYS)}")
    for key in ("models", "memory", "agent", "trainer"):
        if not isinstance(runner.get(key), dict):
            raise ConfigError(f"train.runner.{key} is missing ({source}); skrl's Runner needs it")
    # `rewards_shaper_scale`: the Runner's own spelling of a reward scale (it builds `rewards_shaper` from it)
    for key, schema, ours in (("agent", PPO_CFG, {"class", "rewards_shaper_scale"}),
                              ("trainer", SequentialTrainerCfg, {"class"})):
        allowed = {f.name for f in dataclasses.fields(schema)} | ours
        section = runner[key]
        if str(section.get("class", "")).lower() not in ("ppo", "sequentialtrainer"):
            raise ConfigError(f"train.runner.{key}.class={section.get('class')!r} is not allowed here; allowed: "
                              f"{'PPO' if key == 'agent' else 'SequentialTrainer'} ({source})")
        for name in section:
            if name not in allowed:
                raise ConfigError(f"Unknown config key 'train.runner.{key}.{name}' ({source}); allowed: "
                                  f"{', '.join(sorted(allowed))}")
        types = {f.name: annotation_type(f.type) for f in dataclasses.fields(schema)}
        check_value_types(section, {name: spec for name, spec in types.items() if spec is not None},
                          f"train.runner.{key}", source)


def _runner(task: VecTask, runner_cfg: dict, *, run_dir: str, seed: int, timesteps: int,
            log: EpisodeLog | None) -> tuple[Runner, IsaacLabStyleEnv]:
    cfg = copy.deepcopy(runner_cfg)
    cfg["seed"] = seed
    experiment = cfg["agent"].setdefault("experiment", {})
    experiment.update(directory=os.path.dirname(run_dir), experiment_name=os.path.basename(run_dir))
    cfg["trainer"].update(timesteps=timesteps, headless=True, close_environment_at_exit=False)
    env = IsaacLabStyleEnv(task, log, cfg["agent"].get("rollouts", 16))
    runner = Runner(wrap_env(env, wrapper="isaaclab", verbose=False), cfg)
    runner.agent.checkpoint_modules["task_info"] = _TaskInfo(task_identity(task, library="skrl"))
    env.agent = runner.agent
    return runner, env


def _load(runner: Runner, path: str, task: VecTask) -> None:
    load_checkpoint(path, "skrl").check_task(task.cfg.name, task.num_obs, task.num_actions)
    runner.agent.load(path)


def train(task: VecTask, runner_cfg: dict, *, run_dir: str, device: str, seed: int, max_iterations: int | None,
          checkpoint: str | None) -> list[dict]:
    """Train with skrl's PPO and SequentialTrainer: `max_iterations` updates of `agent.rollouts` steps each.

    With `checkpoint`, training starts from its weights, optimizer and preprocessor state (skrl's trainer restarts
    its timestep count)."""
    rollouts = runner_cfg["agent"].get("rollouts", 16)
    iterations = max_iterations or runner_cfg["trainer"].get("timesteps", 1600) // rollouts
    log = EpisodeLog(task, run_dir, max_epochs=iterations, horizon=rollouts)
    runner, env = _runner(task, runner_cfg, run_dir=run_dir, seed=seed, timesteps=iterations * rollouts, log=log)
    if checkpoint:
        _load(runner, checkpoint, task)
    env.start = time.perf_counter()
    runner.run("train")
    return log.history


def checkpoints(run_dir: str) -> dict[str, str]:
    """The checkpoints a run wrote, for the end-of-run `checkpoints:` line: skrl's best and latest agent."""
    saved = numbered_files(os.path.join(run_dir, "checkpoints", "agent_*.pt"))
    best = os.path.join(run_dir, "checkpoints", "best_agent.pt")
    return {**({"best": best} if os.path.isfile(best) else {}), **({"last": saved[-1]} if saved else {})}


def play(task: VecTask, runner_cfg: dict, checkpoint: str, steps: int, *, run_dir: str, device: str) -> PlaybackResult:
    """Play skrl's deterministic policy (the mean action) from `checkpoint` back for `steps` steps."""
    runner, _ = _runner(task, runner_cfg, run_dir=run_dir, seed=0, timesteps=steps, log=None)
    _load(runner, checkpoint, task)
    agent = runner.agent
    agent.enable_training_mode(False, apply_to_models=True)

    def act(obs: dict[str, torch.Tensor]) -> torch.Tensor:
        _, outputs = agent.act(obs["obs"], obs.get("states"), timestep=0, timesteps=steps)
        return outputs["mean_actions"]

    return play_policy(task, act, steps)
