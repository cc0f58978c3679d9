"""Pendulum swing-up: a task that lives outside the package (docs/writing-your-own-task.md walks through it).

`cfg/task/Pendulum.yaml` names this class (`class: examples.pendulum.pendulum:Pendulum`), so
`python train.py -cd examples/pendulum/cfg task=Pendulum` trains it with no edit to isaacgym_envs/.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import mujoco
import torch

from isaacgym_envs.config import EnvConfig, SimConfig, TaskConfig
from isaacgym_envs.tasks.base.vec_task import VecTask
from isaacgym_envs.utils.errors import ConfigError


@dataclass
class PendulumEnvConfig(EnvConfig):
    numEnvs: int = 256
    numActions: int = 1
    episodeLength: int = 200  # control steps (3.3 s at 60 Hz): no terminations, every episode times out
    angleWeight: float = 1.0  # x angle^2 (rad^2, 0 upright)
    velocityWeight: float = 0.1  # x angular velocity^2
    effortWeight: float = 0.001  # x action^2
    resetVelocityNoise: float = 1.0  # reset angular velocity ~ U(-noise, noise) rad/s (the angle is U(-pi, pi))

    def __post_init__(self) -> None:  # EnvConfig's own checks run first, with or without super().__post_init__()
        for name in ("angleWeight", "velocityWeight", "effortWeight", "resetVelocityNoise"):
            if getattr(self, name) < 0:
                raise ConfigError(f"task.env.{name}={getattr(self, name)} is not allowed: it must be >= 0")


@dataclass
class PendulumTaskConfig(TaskConfig):
    name: str = "Pendulum"
    env: PendulumEnvConfig = field(default_factory=PendulumEnvConfig)
    sim: SimConfig = field(default_factory=SimConfig)


def pendulum_reward(angle: torch.Tensor, angular_vel: torch.Tensor, actions: torch.Tensor,
                    cfg: PendulumEnvConfig) -> dict[str, torch.Tensor]:
    """gymnasium's Pendulum cost as named (N,) terms. angle: (N,) rad, any winding (0 upright); angular_vel: (N,)
    rad/s; actions: (N, 1) in [-1, 1]."""
    wrapped = torch.remainder(angle + math.pi, 2.0 * math.pi) - math.pi
    return {
        "angle": -cfg.angleWeight * wrapped**2,
        "velocity": -cfg.velocityWeight * angular_vel**2,
        "effort": -cfg.effortWeight * actions.square().sum(-1),
    }


class Pendulum(VecTask):
    """Swing a pole up and hold it there. Observations follow `obs_layout`; action (1): hinge torque x 2 N m."""

    config_class = PendulumTaskConfig
    obs_layout: tuple[tuple[str, int], ...] = (
        ("cos_angle", 1),  # 1 upright
        ("sin_angle", 1),
        ("angular_vel", 1),  # rad/s
    )

    def __init__(self, cfg: PendulumTaskConfig, sim_device: str, rl_device: str, seed: int = 0) -> None:
        super().__init__(cfg, sim_device, rl_device, seed)
        self.env_cfg: PendulumEnvConfig = cfg.env
        self.angle = self.sim.qpos[:, self.joint_qpos_slice(["hinge"])].squeeze(-1)  # (N,) rad, view, 0 upright
        self.angular_vel = self.sim.qvel[:, self.joint_qvel_slice(["hinge"])].squeeze(-1)  # (N,) rad/s, view

    def create_model(self) -> mujoco.MjModel:
        return mujoco.MjModel.from_xml_path(str(Path(__file__).with_name("pendulum.xml")))

    def compute_observations(self) -> None:
        self.write_observations({
            "cos_angle": torch.cos(self.angle).unsqueeze(-1),
            "sin_angle": torch.sin(self.angle).unsqueeze(-1),
            "angular_vel": self.angular_vel.unsqueeze(-1),
        })

    def compute_reward(self) -> None:
        self.reward_terms = pendulum_reward(self.angle, self.angular_vel, self.actions, self.env_cfg)
        self.reset_buf.zero_()  # no terminations: VecTask ends episodes at episodeLength
        torch.sum(torch.stack(list(self.reward_terms.values())), 0, out=self.rew_buf)

    def reset_idx(self, env_mask: torch.Tensor) -> None:
        n, noise = self.num_envs, self.env_cfg.resetVelocityNoise
        self.angle.copy_(torch.where(env_mask, self.uniform(-math.pi, math.pi, (n,)), self.angle))
        self.angular_vel.copy_(torch.where(env_mask, self.uniform(-noise, noise, (n,)), self.angular_vel))
