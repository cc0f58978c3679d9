"""Ant: a quadruped runs toward a far target along +x (IsaacGymEnvs Ant: observations, reward and resets).

Faithful to IsaacGymEnvs' `compute_ant_observations` / `compute_ant_reward` (tests/test_ant.py checks both against
its formulas written out), with one deliberate difference:
- `angle_to_target` (observation 9) is the signed angle from the torso's heading to the target in the ground plane,
  wrapped to (-pi, pi] (as Isaac Lab's Ant computes it). IsaacGymEnvs computes `atan2(target_z - torso_z,
  target_x - torso_x) - yaw` with yaw in [0, 2 pi): the z components (a y-up leftover) and no wrap, so its value
  jumps by 2 pi (to the clip at -5) each time the heading crosses +x. Both agree modulo 2 pi up to the torso's
  offset from the target line divided by the target distance (1000 m).
- `joints_at_limit_cost` counts joints past 0.99 of their range at the upper limit only, as IsaacGymEnvs does
  (`obs_buf[:, 12:20] > 0.99`), so reward curves compare like for like.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import ClassVar

import mujoco
import torch

from isaacgym_envs import ASSETS_DIR
from isaacgym_envs.config import EnvConfig, SimConfig, TaskConfig
from isaacgym_envs.tasks.base.vec_task import VecTask
from isaacgym_envs.utils.rotations import quat_rotate, quat_rotate_inverse


def _torso_axes_matrix() -> tuple[torch.Tensor, torch.Tensor]:
    """(bias (8,), weights (16, 8)) such that `bias + (q q^T).flatten() @ weights` gives, for a unit quaternion q =
    (w, x, y, z), the rotation-matrix entries Ant needs, as quadratic forms of q (a few kernels instead of ~60
    small elementwise ones): columns [R21, R10, R22, R00, R00, R10, -R10, R00], i.e.
    [roll numerator, yaw numerator, up projection (= roll denominator), yaw denominator, heading (x, y), the heading
    turned by +90 degrees (-y, x)]. R00 = 1 - 2(y^2 + z^2), R10 = 2(xy + wz), R21 = 2(yz + wx), R22 = 1 - 2(x^2 + y^2).
    """
    w, x, y, z = range(4)
    bias = torch.zeros(8)
    weights = torch.zeros(4, 4, 8)

    def entry(column: int, one: float, terms: list[tuple[float, int, int]]) -> None:
        bias[column] = one
        for coef, i, j in terms:
            weights[i, j, column] += coef

    r00 = (1.0, [(-2.0, y, y), (-2.0, z, z)])
    r10 = (0.0, [(2.0, x, y), (2.0, w, z)])
    entry(0, 0.0, [(2.0, y, z), (2.0, w, x)])  # R21
    entry(1, *r10)
    entry(2, 1.0, [(-2.0, x, x), (-2.0, y, y)])  # R22
    entry(3, *r00)
    entry(4, *r00)
    entry(5, *r10)
    entry(6, -r10[0], [(-c, i, j) for c, i, j in r10[1]])
    entry(7, *r00)
    return bias, weights.reshape(16, 8)


@dataclass
class AntEnvConfig(EnvConfig):
    numEnvs: int = 4096
    numActions: int = 8
    episodeLength: int = 1000
    startHeight: float = 0.55  # torso height (m) at reset
    targetDistance: float = 1000.0  # the target sits this far along +x
    headingWeight: float = 0.5
    upWeight: float = 0.1
    actionsCost: float = 0.005
    energyCost: float = 0.05
    dofVelocityScale: float = 0.2
    contactForceScale: float = 0.1
    jointsAtLimitCost: float = 0.1
    deathCost: float = -2.0
    terminationHeight: float = 0.31  # torso below this height (m) ends the episode
    aliveReward: float = 0.5
    resetPositionNoise: float = 0.2  # joint positions += U(-noise, noise) rad at reset (clamped to limits)
    resetVelocityNoise: float = 0.1  # joint velocities = U(-noise, noise) rad/s at reset


@dataclass
class AntTaskConfig(TaskConfig):
    has_floor: ClassVar[bool] = True  # assets/*.xml floor: task.terrain may replace it
    name: str = "Ant"
    env: AntEnvConfig = field(default_factory=AntEnvConfig)
    sim: SimConfig = field(default_factory=SimConfig)


def ant_reward(
    progress: torch.Tensor,
    up_proj: torch.Tensor,
    heading_proj: torch.Tensor,
    dof_pos_scaled: torch.Tensor,
    dof_vel_scaled: torch.Tensor,
    actions: torch.Tensor,
    torso_height: torch.Tensor,
    cfg: AntEnvConfig,
) -> tuple[dict[str, torch.Tensor], torch.Tensor]:
    """IsaacGymEnvs' Ant reward as named (N,) terms, and terminations (N,) bool.

    progress: (N,) m/s toward the target (potential difference / dt); up_proj, heading_proj: (N,) cosines;
    dof_pos_scaled: (N, 8) in [-1, 1] over the joint limits; dof_vel_scaled: (N, 8); actions: (N, 8).
    A fallen torso replaces every term by `death` = deathCost, so the terms always sum to the reward.
    """
    fallen = torso_height < cfg.terminationHeight
    alive = (~fallen).float()
    heading = torch.where(heading_proj > 0.8, torch.full_like(heading_proj, cfg.headingWeight),
                          cfg.headingWeight * heading_proj / 0.8)
    terms = {
        "progress": progress,
        "alive": torch.full_like(progress, cfg.aliveReward),
        "upright": torch.where(up_proj > 0.93, cfg.upWeight, 0.0),
        "heading": heading,
        "action_cost": -cfg.actionsCost * (actions**2).sum(-1),
        "energy_cost": -cfg.energyCost * (actions * dof_vel_scaled).abs().sum(-1),
        # Upper limit only, as IsaacGymEnvs (`obs_buf[:, 12:20] > 0.99`).
        "joints_at_limit_cost": -cfg.jointsAtLimitCost * (dof_pos_scaled > 0.99).float().sum(-1),
    }
    names = list(terms)
    scaled = torch.stack(list(terms.values())) * alive  # one multiply for every term
    terms = dict(zip(names, scaled.unbind(0)))
    terms["death"] = cfg.deathCost * fallen.float()
    return terms, fallen


class Ant(VecTask):
    """Observations follow `obs_layout` (60 values, IsaacGymEnvs' order). Actions (8): hip and ankle torques in
    [-1, 1] x gear 15, in the order of `joint_names`.
    """

    config_class = AntTaskConfig
    # (name, size) in observation order (VecTask.obs_layout): per-term noise and export names use these names.
    obs_layout: tuple[tuple[str, int], ...] = (
        ("torso_height", 1),  # m, world z of the torso (on rough ground: above the ground under it)
        ("root_lin_vel_b", 3),  # m/s, torso frame
        ("root_ang_vel_b", 3),  # rad/s, torso frame
        ("yaw", 1),  # rad in [0, 2 pi) (IsaacGym's get_euler_xyz)
        ("roll", 1),  # rad in [0, 2 pi)
        ("angle_to_target", 1),  # rad in (-pi, pi], from the torso's x axis to the target, ground plane
        ("up_proj", 1),  # world z of the torso's z axis (on a slope: its component along -gravity)
        ("heading_proj", 1),  # cosine between the torso's x axis and the target direction, ground plane
        ("dof_pos_scaled", 8),  # joint positions mapped from their limits to [-1, 1], `joint_names` order
        ("dof_vel_scaled", 8),  # rad/s x dofVelocityScale
        ("foot_wrenches", 24),  # per foot [force 3, torque 3] (site frame) x contactForceScale
        ("prev_actions", 8),  # the clipped actions of the last step (0 after a reset)
    )
    joint_names = ["hip_1", "ankle_1", "hip_2", "ankle_2", "hip_3", "ankle_3", "hip_4", "ankle_4"]

    def __init__(self, cfg: AntTaskConfig, sim_device: str, rl_device: str, seed: int = 0) -> None:
        super().__init__(cfg, sim_device, rl_device, seed)
        self.env_cfg: AntEnvConfig = cfg.env
        dev = self.device
        self.bind_floating_base("root", self.joint_names, cfg.env.startHeight)  # self.robot: 8 joints
        self.foot_wrenches = self.sim.sensordata  # (N, 24): [force 3, torque 3] per foot, site frame
        self.target_pos_w = torch.tensor([cfg.env.targetDistance, 0.0, 0.0], device=dev)
        self.potentials = torch.zeros(self.num_envs, device=dev)
        self.prev_potentials = torch.zeros(self.num_envs, device=dev)
        self._dof_scale = 2.0 / (self.robot.dof_upper - self.robot.dof_lower)
        self._dof_scale_offset = -1.0 - self.robot.dof_lower * self._dof_scale
        self._axes_bias, self._axes_weights = (t.to(dev) for t in _torso_axes_matrix())
        # Gravity differs per world (slopes, gravity randomization): uprightness is measured against -gravity.
        self._per_world_gravity = self._gravity_w.shape[0] > 1
        self._z_axis = torch.tensor([0.0, 0.0, 1.0], device=dev).expand(self.num_envs, 3)

    def create_model(self) -> mujoco.MjModel:
        return self.load_model(ASSETS_DIR / "ant.xml")  # with task.terrain's ground

    # -- named quantities (few kernels: each small torch op is a launch, the cost that dominates at 4096 worlds) --
    def _to_target_xy(self) -> tuple[torch.Tensor, torch.Tensor]:
        """(N, 2) horizontal torso-to-target vector and its length (N,)."""
        to_target = self.target_pos_w[:2] - self.robot.root_pos_w[:, :2]
        return to_target, torch.linalg.vector_norm(to_target, dim=-1)

    def _potential(self) -> torch.Tensor:
        return self._to_target_xy()[1] * (-1.0 / self.dt)

    def _dof_pos_scaled(self) -> torch.Tensor:
        """Joint positions mapped from [lower, upper] to [-1, 1]."""
        return torch.addcmul(self._dof_scale_offset, self.robot.dof_pos, self._dof_scale)

    def _torso_axes(self) -> torch.Tensor:
        """(N, 8) rotation-matrix entries of the torso (see `_torso_axes_matrix`).

        Multiply-and-sum rather than a matmul: rl_games turns on TF32 matmuls, which would round these to ~1e-3.
        """
        q = self.robot.root_quat_w
        products = (q.unsqueeze(-1) * q.unsqueeze(-2)).flatten(1)  # (N, 16)
        return (products.unsqueeze(-1) * self._axes_weights).sum(1) + self._axes_bias

    def _heading_and_up(self, axes: torch.Tensor, to_target: torch.Tensor,
                        distance: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """Cosine between the torso's x axis and the target direction in the ground plane (heading_proj), the up
        component of the torso's z axis (up_proj: world z, or -gravity where gravity differs per world, as on a
        slope), and the signed angle from the torso's x axis to the target in the ground plane, in (-pi, pi] (Isaac
        Lab's angle_to_target; IsaacGymEnvs' differs: see the module docstring).
        """
        dot_cross = (axes[:, 4:].unflatten(1, (2, 2)) * to_target.unsqueeze(1)).sum(-1)  # (N, 2): h . t, h x t
        heading_proj = dot_cross[:, 0] / distance.clamp(min=1e-6)
        angle_to_target = torch.atan2(dot_cross[:, 1], dot_cross[:, 0])
        if self._per_world_gravity:
            up_proj = -(quat_rotate(self.robot.root_quat_w, self._z_axis) * self.gravity_dir_w()).sum(-1)
        else:
            up_proj = axes[:, 2]
        return heading_proj, up_proj, angle_to_target

    def observation_terms(self) -> dict[str, torch.Tensor]:
        """The observation's named parts, each (N, size) as in `obs_layout`."""
        to_target, distance = self._to_target_xy()
        axes = self._torso_axes()
        heading_proj, up_proj, angle_to_target = self._heading_and_up(axes, to_target, distance)
        # IsaacGym's get_euler_xyz roll and yaw, each in [0, 2 pi): atan2 of (R21, R22) and (R10, R00).
        roll_yaw = torch.atan2(axes[:, :2], axes[:, 2:4]).remainder_(2.0 * math.pi)
        cfg = self.env_cfg
        return {
            "torso_height": self.robot.height().unsqueeze(-1),
            "root_lin_vel_b": quat_rotate_inverse(self.robot.root_quat_w, self.robot.root_lin_vel_w),
            "root_ang_vel_b": self.robot.root_ang_vel_b,
            "yaw": roll_yaw[:, 1:2],
            "roll": roll_yaw[:, 0:1],
            "angle_to_target": angle_to_target.unsqueeze(-1),
            "up_proj": up_proj.unsqueeze(-1),
            "heading_proj": heading_proj.unsqueeze(-1),
            "dof_pos_scaled": self._dof_pos_scaled(),
            "dof_vel_scaled": self.robot.dof_vel * cfg.dofVelocityScale,
            "foot_wrenches": self.foot_wrenches * cfg.contactForceScale,
            "prev_actions": self.actions,
        }

    # -- hooks -------------------------------------------------------------------------------------------------------
    def compute_observations(self) -> None:
        self.write_observations(self.observation_terms())

    def compute_reward(self) -> None:
        self.prev_potentials.copy_(self.potentials)
        to_target, distance = self._to_target_xy()
        torch.mul(distance, -1.0 / self.dt, out=self.potentials)
        heading_proj, up_proj, _ = self._heading_and_up(self._torso_axes(), to_target, distance)
        self.reward_terms, terminated = ant_reward(
            self.potentials - self.prev_potentials,
            up_proj,
            heading_proj,
            self._dof_pos_scaled(),
            self.robot.dof_vel * self.env_cfg.dofVelocityScale,
            self.actions,
            self.robot.height(),
            self.env_cfg,
        )
        self.reset_buf.copy_(terminated)
        torch.sum(torch.stack(list(self.reward_terms.values())), 0, out=self.rew_buf)

    def reset_idx(self, env_mask: torch.Tensor) -> None:
        self.robot.reset(env_mask, self.env_cfg.resetPositionNoise, self.env_cfg.resetVelocityNoise, self.generator)
        potential = self._potential()
        self.potentials.copy_(torch.where(env_mask, potential, self.potentials))
        self.prev_potentials.copy_(torch.where(env_mask, potential, self.prev_potentials))
