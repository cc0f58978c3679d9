"""Cartpole: keep a pole upright by pushing its cart; trains in seconds on a CPU (IsaacGymEnvs Cartpole)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import mujoco
import torch

from isaacgym_envs import ASSETS_DIR
from isaacgym_envs.config import EnvConfig, SimConfig, TaskConfig
from isaacgym_envs.tasks.base.vec_task import VecTask


@dataclass
class CartpoleEnvConfig(EnvConfig):
    numEnvs: int = 256
    numActions: int = 1
    episodeLength: int = 500
    resetDist: float = 3.0  # |cart position| (m) past which the episode ends
    maxPoleAngle: float = math.pi / 2  # |pole angle| (rad) past which the episode ends
    failureReward: float = -2.0
    poleAngleWeight: float = 1.0
    cartVelocityWeight: float = 0.01
    poleVelocityWeight: float = 0.005
    resetPositionNoise: float = 0.2  # reset joint positions ~ U(-noise/2, noise/2)
    resetVelocityNoise: float = 0.5


@dataclass
class CartpoleTaskConfig(TaskConfig):
    name: str = "Cartpole"
    env: CartpoleEnvConfig = field(default_factory=CartpoleEnvConfig)
    sim: SimConfig = field(default_factory=SimConfig)


def cartpole_reward(
    cart_pos: torch.Tensor,
    cart_vel: torch.Tensor,
    pole_angle: torch.Tensor,
    pole_vel: torch.Tensor,
    cfg: CartpoleEnvConfig,
) -> tuple[dict[str, torch.Tensor], torch.Tensor]:
    """Reward terms (each (N,)) and terminations (N,) bool; on failure every term is 0 except `failure`."""
    failed = (cart_pos.abs() > cfg.resetDist) | (pole_angle.abs() > cfg.maxPoleAngle)
    alive = ~failed
    terms = {
        "alive": alive.float(),
        "pole_angle": -cfg.poleAngleWeight * pole_angle**2 * alive,
        "cart_velocity": -cfg.cartVelocityWeight * cart_vel.abs() * alive,
        "pole_velocity": -cfg.poleVelocityWeight * pole_vel.abs() * alive,
        "failure": cfg.failureReward * failed.float(),
    }
    return terms, failed


class Cartpole(VecTask):
    """Observations follow `obs_layout` (4 values). Action (1): cart force."""

    config_class = CartpoleTaskConfig
    obs_layout: tuple[tuple[str, int], ...] = (
        ("cart_pos", 1),  # m along the rail
        ("cart_vel", 1),  # m/s
        ("pole_angle", 1),  # rad from upright
        ("pole_vel", 1),  # rad/s
    )

    def __init__(self, cfg: CartpoleTaskConfig, sim_device: str, rl_device: str, seed: int = 0) -> None:
        super().__init__(cfg, sim_device, rl_device, seed)
        self.env_cfg: CartpoleEnvConfig = cfg.env
        qpos, qvel = self.sim.qpos, self.sim.qvel
        self.cart_pos = qpos[:, self.joint_qpos_slice(["slider"])].squeeze(-1)  # (N,) m, view
        self.pole_angle = qpos[:, self.joint_qpos_slice(["hinge"])].squeeze(-1)  # (N,) rad from upright, view
        self.cart_vel = qvel[:, self.joint_qvel_slice(["slider"])].squeeze(-1)
        self.pole_vel = qvel[:, self.joint_qvel_slice(["hinge"])].squeeze(-1)
        self.dof_pos = qpos[:, self.joint_qpos_slice(["slider", "hinge"])]  # (N, 2) view
        self.dof_vel = qvel[:, self.joint_qvel_slice(["slider", "hinge"])]

    def create_model(self) -> mujoco.MjModel:
        return mujoco.MjModel.from_xml_path(str(ASSETS_DIR / "cartpole.xml"))

    def compute_observations(self) -> None:
        torch.stack([self.cart_pos, self.cart_vel, self.pole_angle, self.pole_vel], dim=-1, out=self.obs_buf)

    def compute_reward(self) -> None:
        self.reward_terms, terminated = cartpole_reward(
            self.cart_pos, self.cart_vel, self.pole_angle, self.pole_vel, self.env_cfg
        )
        self.reset_buf.copy_(terminated)
        torch.sum(torch.stack(list(self.reward_terms.values())), 0, out=self.rew_buf)

    def reset_idx(self, env_mask: torch.Tensor) -> None:
        shape = (self.num_envs, 2)
        mask = env_mask.unsqueeze(-1)
        pos_noise, vel_noise = self.env_cfg.resetPositionNoise, self.env_cfg.resetVelocityNoise
        self.dof_pos.copy_(torch.where(mask, self.uniform(-pos_noise / 2, pos_noise / 2, shape), self.dof_pos))
        self.dof_vel.copy_(torch.where(mask, self.uniform(-vel_noise / 2, vel_noise / 2, shape), self.dof_vel))
