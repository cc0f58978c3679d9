"""mjlab's side of `python -m benchmarks peer mjlab`: run inside mjlab's own virtual environment (MuJoCo 3.x, its own
Warp and rsl_rl), never in the project's. It imports nothing of this project.

    <mjlab venv>/bin/python benchmarks/peer_mjlab.py out=FILE [task=Mjlab-Velocity-Flat-Unitree-Go1] [num_envs=1024]
        [device=cpu] [warmup=20] [steps=200] [step_limit_s=120] [train_s=300] [seed=42]

Builds the task as mjlab's scripts/train.py does (`load_env_cfg`, `ManagerBasedRlEnv`, `RslRlVecEnvWrapper`, the
task's runner class with its rsl_rl config), then:
- the bare step: `steps` wrapper steps of fixed random actions in [-1, 1] after `warmup` steps (resets included),
  fewer where they pass `step_limit_s` (Warp's CPU device can be slow; the steps run are recorded);
- training: one `learn` call with the task's own PPO config (logger tensorboard, no checkpoints), stopped at the
  first iteration boundary past `train_s` seconds of training. Per iteration: env steps so far, training time since
  the first rollout step, the mean |v_xy - command_xy| (m/s, base frame) and |yaw rate - command| (rad/s) over that
  iteration's world-steps (the project's `tracking/lin_vel_error` and `tracking/yaw_rate_error`, computed the same
  way), and mjlab's own `Metrics/twist/error_vel_xy` / `error_vel_yaw` (episode sums over the longest command
  period, averaged over the episodes that ended in that iteration; NaN where none did).
Each phase appends one JSON line to `out` as it ends (a training row per iteration), so a stopped run keeps what
it measured.
"""

from __future__ import annotations

import json
import math
import sys
import time
from dataclasses import asdict

DEFAULTS = {"out": "", "task": "Mjlab-Velocity-Flat-Unitree-Go1", "num_envs": "1024", "device": "cpu",
            "warmup": "20", "steps": "200", "step_limit_s": "120", "train_s": "300", "seed": "42", "log_dir": ""}
MJLAB_METRICS = ("Metrics/twist/error_vel_xy", "Metrics/twist/error_vel_yaw")


class BudgetReached(Exception):
    """Raised from the env step at the first iteration boundary past the training budget."""


def parse(argv: list[str]) -> dict[str, str]:
    args = dict(DEFAULTS)
    for item in argv:
        key, sep, value = item.partition("=")
        if not sep or key not in args:
            sys.exit(f"error: unknown argument {item!r}; allowed: {', '.join(f'{k}=' for k in args)}")
        args[key] = value
    if not args["out"]:
        sys.exit("error: out= is required")
    return args


def emit(path: str, row: dict) -> None:
    with open(path, "a") as f:
        f.write(json.dumps(row) + "\n")
    print(json.dumps(row), flush=True)


def versions() -> dict[str, str]:
    from importlib.metadata import version

    return {name: version(name) for name in ("mjlab", "mujoco", "mujoco-warp", "warp-lang", "rsl-rl-lib", "torch")} \
        | {"python": sys.version.split()[0]}


def tracking_errors(env) -> tuple:
    """(|v_xy - command_xy| per world, |yaw rate - command| per world): base frame, as the project's tasks log."""
    import torch

    command = env.command_manager.get_command("twist")
    data = env.scene["robot"].data
    lin = torch.linalg.vector_norm(data.root_link_lin_vel_b[:, :2] - command[:, :2], dim=-1)
    yaw = (data.root_link_ang_vel_b[:, 2] - command[:, 2]).abs()
    return lin, yaw


def bare_step(wrapped, warmup: int, steps: int, limit_s: float) -> dict:
    """Env steps/s of the wrapper's step with fixed random actions: `steps` steps after `warmup`, or fewer where
    they pass `limit_s` seconds (the steps run are recorded)."""
    import torch

    actions = torch.rand(wrapped.num_envs, wrapped.num_actions, device=wrapped.device) * 2 - 1
    start = time.perf_counter()
    for _ in range(warmup):
        wrapped.step(actions)
    warmup_s = time.perf_counter() - start
    start = time.perf_counter()
    done = 0
    while done < steps and (done == 0 or time.perf_counter() - start < limit_s):
        wrapped.step(actions)
        done += 1
    seconds = time.perf_counter() - start
    return {"phase": "step", "env_steps_per_s": wrapped.num_envs * done / seconds, "steps": done,
            "warmup": warmup, "warmup_s": warmup_s}


class Recorder:
    """Wraps the vec env's step: sums the tracking errors and mjlab's metrics per iteration, emits a row at each
    iteration boundary (every `num_steps_per_env` steps), and stops training past the budget."""

    def __init__(self, wrapped, num_steps_per_env: int, budget_s: float, out: str) -> None:
        self.wrapped, self.inner_step = wrapped, wrapped.step
        self.horizon, self.budget_s, self.out = num_steps_per_env, budget_s, out
        self.steps, self.start = 0, None
        self.sums = [0.0, 0.0]
        self.metrics: dict[str, list[float]] = {name: [] for name in MJLAB_METRICS}
        wrapped.step = self.step

    def step(self, actions):
        if self.start is None:
            self.start = time.perf_counter()
        elif self.steps % self.horizon == 0:
            self.boundary()
        result = self.inner_step(actions)
        lin, yaw = tracking_errors(self.wrapped.unwrapped)
        self.sums[0] += float(lin.mean())
        self.sums[1] += float(yaw.mean())
        log = result[3].get("log", {})
        for name in MJLAB_METRICS:
            if name in log:
                self.metrics[name].append(float(log[name]))
        self.steps += 1
        return result

    def boundary(self) -> None:
        """The end of an iteration (its rollout and its update): one row; stop past the budget."""
        elapsed = time.perf_counter() - self.start
        iteration = self.steps // self.horizon
        row = {"phase": "train", "iteration": iteration, "frame": self.steps * self.wrapped.num_envs,
               "time": elapsed, "lin_vel_error": self.sums[0] / self.horizon,
               "yaw_rate_error": self.sums[1] / self.horizon}
        for name, values in self.metrics.items():
            row[name] = sum(values) / len(values) if values else math.nan
            values.clear()
        self.sums = [0.0, 0.0]
        emit(self.out, row)
        if elapsed >= self.budget_s:
            raise BudgetReached


def main(argv: list[str]) -> None:
    args = parse(argv)
    process_start = time.perf_counter()
    import tempfile

    import mjlab.tasks  # noqa: F401  (fills the task registry)
    from mjlab.envs import ManagerBasedRlEnv
    from mjlab.rl import MjlabOnPolicyRunner, RslRlVecEnvWrapper
    from mjlab.tasks.registry import load_env_cfg, load_rl_cfg, load_runner_cls
    from mjlab.utils.torch import configure_torch_backends

    configure_torch_backends()  # as mjlab's scripts/train.py does

    num_envs, device, out = int(args["num_envs"]), args["device"], args["out"]
    env_cfg, agent_cfg = load_env_cfg(args["task"]), load_rl_cfg(args["task"])
    env_cfg.scene.num_envs = num_envs
    env_cfg.seed = agent_cfg.seed = int(args["seed"])
    emit(out, {"phase": "start", "task": args["task"], "num_envs": num_envs, "device": device,
               "versions": versions(), "imports_s": time.perf_counter() - process_start})
    build = time.perf_counter()
    env = ManagerBasedRlEnv(cfg=env_cfg, device=device)
    wrapped = RslRlVecEnvWrapper(env, clip_actions=agent_cfg.clip_actions)
    emit(out, {"phase": "built", "build_s": time.perf_counter() - build})
    if int(args["steps"]) > 0:
        emit(out, bare_step(wrapped, int(args["warmup"]), int(args["steps"]), float(args["step_limit_s"])))
    budget_s = float(args["train_s"])
    if budget_s <= 0:
        return
    wrapped.env.reset()
    agent_cfg.logger = "tensorboard"  # its default, wandb, would need an account and the network
    agent_cfg.save_interval = 10**9
    agent_cfg.upload_model = False
    agent_cfg.max_iterations = 10**9
    log_dir = args["log_dir"] or tempfile.mkdtemp(prefix="peer_mjlab_")
    runner_cls = load_runner_cls(args["task"]) or MjlabOnPolicyRunner
    runner = runner_cls(wrapped, asdict(agent_cfg), log_dir, device)
    recorder = Recorder(wrapped, agent_cfg.num_steps_per_env, budget_s, out)
    emit(out, {"phase": "train_start", "num_steps_per_env": agent_cfg.num_steps_per_env, "log_dir": log_dir,
               "startup_s": time.perf_counter() - process_start})
    try:
        runner.learn(num_learning_iterations=agent_cfg.max_iterations, init_at_random_ep_len=True)
    except BudgetReached:
        pass
    emit(out, {"phase": "done", "iterations": recorder.steps // recorder.horizon})


if __name__ == "__main__":
    main(sys.argv[1:])
