"""A robot on a free joint (Ant, Humanoid and every legged robot): named views of its state, its episode start pose
and its reset, apart from the task so that each task reads `self.robot.root_pos_w` instead of qpos columns.

Views are zero-copy slices of the simulation's qpos/qvel, resolved once by joint name: writing them writes the state.
"""

from __future__ import annotations

import mujoco
import torch

from isaacgym_envs.utils.model_names import object_id


def contiguous(adr: list[int], what: str, names: list[str]) -> slice:
    """The slice covering addresses `adr` of joints `names`; they must follow each other in `what` (qpos/qvel)."""
    if list(adr) != list(range(adr[0], adr[0] + len(adr))):
        raise ValueError(f"joints {names} are not contiguous in {what}: {adr}")
    return slice(int(adr[0]), int(adr[0]) + len(adr))


def joint_id(mj_model: mujoco.MjModel, name: str, owner: str, task_name: str) -> int:
    return object_id(mj_model, "joint", name, f"{owner} joint", task_name, ValueError)


def joint_qpos_slice(mj_model: mujoco.MjModel, joint_names: list[str], owner: str, task_name: str) -> slice:
    """The contiguous qpos columns of 1-DoF joints `joint_names`, in that order."""
    adr = [mj_model.jnt_qposadr[joint_id(mj_model, name, owner, task_name)] for name in joint_names]
    return contiguous(adr, "qpos", joint_names)


def joint_qvel_slice(mj_model: mujoco.MjModel, joint_names: list[str], owner: str, task_name: str) -> slice:
    """The contiguous qvel columns of 1-DoF joints `joint_names`, in that order."""
    adr = [mj_model.jnt_dofadr[joint_id(mj_model, name, owner, task_name)] for name in joint_names]
    return contiguous(adr, "qvel", joint_names)


class FloatingBase:
    """Named views of a robot on a free joint; N = num worlds, J = len(joint_names).

    Zero-copy views of the state: root_pos_w (N, 3) m, world frame; root_quat_w (N, 4) wxyz, body -> world;
    root_lin_vel_w (N, 3) m/s, world frame and root_ang_vel_b (N, 3) rad/s, body frame (MuJoCo's free-joint
    convention); dof_pos (N, J) rad and dof_vel (N, J) rad/s. Constants: dof_lower / dof_upper (J,) joint limits,
    default_dof_pos (J,) zero clamped into them, and the episode start pose start_pos_w (N, 3) / start_quat_w (N, 4)
    (upright, torso at `start_height`; on rough ground each world's tile centre, updated by the terrain on reset).
    """

    def __init__(self, mj_model: mujoco.MjModel, qpos: torch.Tensor, qvel: torch.Tensor, root_joint: str,
                 joint_names: list[str], start_height: float, *, terrain=None, owner: str = "FloatingBase",
                 task_name: str = "") -> None:
        n, dev = qpos.shape[0], qpos.device
        self.terrain = terrain
        root_id = joint_id(mj_model, root_joint, owner, task_name)
        root, root_dof = mj_model.jnt_qposadr[root_id], mj_model.jnt_dofadr[root_id]
        self.root_pos_w = qpos[:, root:root + 3]
        self.root_quat_w = qpos[:, root + 3:root + 7]
        self.root_lin_vel_w = qvel[:, root_dof:root_dof + 3]
        self.root_ang_vel_b = qvel[:, root_dof + 3:root_dof + 6]
        self.dof_pos = qpos[:, joint_qpos_slice(mj_model, joint_names, owner, task_name)]
        self.dof_vel = qvel[:, joint_qvel_slice(mj_model, joint_names, owner, task_name)]
        limits = torch.tensor(mj_model.jnt_range[[joint_id(mj_model, name, owner, task_name) for name in joint_names]],
                              dtype=torch.float32, device=dev)
        self.dof_lower, self.dof_upper = limits[:, 0], limits[:, 1]
        self.default_dof_pos = torch.zeros(len(joint_names), device=dev).clamp(self.dof_lower, self.dof_upper)
        self.start_pos_w = torch.tensor([0.0, 0.0, start_height], device=dev).expand(n, 3)
        if terrain is not None:  # each world's tile centre, `start_height` above its ground (updated on reset)
            terrain.set_start_height(start_height)
            self.start_pos_w = terrain.start_pos_w
        self.start_quat_w = torch.tensor([1.0, 0.0, 0.0, 0.0], device=dev).expand(n, 4)

    def height(self) -> torch.Tensor:
        """(N,) m, the root's height above the ground under it: world z on flat ground, z minus the heightfield's
        height at the root's x, y on rough ground (`task.terrain`), so torso-height rewards and fall terminations
        mean the same on a hill. (Along world z; on a slope the ground is the plane z = 0.)"""
        if self.terrain is None:
            return self.root_pos_w[:, 2]
        return self.root_pos_w[:, 2] - self.terrain.ground_height()

    def reset(self, env_mask: torch.Tensor, position_noise: float, velocity_noise: float,
              generator: torch.Generator) -> None:
        """In the worlds where `env_mask` (N,) is True: the root at the start pose and at rest, the joints at
        default_dof_pos + U(-position_noise, position_noise) (clamped to the limits) moving at
        U(-velocity_noise, velocity_noise), drawn from `generator`. Masked writes: the step never waits on the host."""
        n, dof = self.dof_pos.shape
        mask = env_mask.unsqueeze(-1)
        noise = uniform(generator, -position_noise, position_noise, (n, dof))
        dof_pos = torch.clamp(self.default_dof_pos + noise, self.dof_lower, self.dof_upper)
        dof_vel = uniform(generator, -velocity_noise, velocity_noise, (n, dof))
        self.root_pos_w.copy_(torch.where(mask, self.start_pos_w, self.root_pos_w))
        self.root_quat_w.copy_(torch.where(mask, self.start_quat_w, self.root_quat_w))
        self.root_lin_vel_w.masked_fill_(mask, 0.0)
        self.root_ang_vel_b.masked_fill_(mask, 0.0)
        self.dof_pos.copy_(torch.where(mask, dof_pos, self.dof_pos))
        self.dof_vel.copy_(torch.where(mask, dof_vel, self.dof_vel))


def uniform(generator: torch.Generator, low: float, high: float, shape: tuple[int, ...]) -> torch.Tensor:
    """Uniform samples in [low, high) from `generator`, on its device."""
    return torch.rand(shape, device=generator.device, generator=generator) * (high - low) + low
