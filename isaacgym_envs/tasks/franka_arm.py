"""The Franka Emika Panda of assets/franka_panda/ as the Franka tasks see it: its joints, their limits and named views
of their state, and the frame sensors of a scene, resolved once by name (as FloatingBase does for legged robots)."""

from __future__ import annotations

import mujoco
import torch

from isaacgym_envs import ASSETS_DIR
from isaacgym_envs.tasks.base.floating_base import joint_id, joint_qpos_slice, joint_qvel_slice

FRANKA_DIR = ASSETS_DIR / "franka_panda"
ARM_JOINTS = [f"panda_joint{i}" for i in range(1, 8)]
FINGER_JOINTS = ["panda_finger_joint1", "panda_finger_joint2"]
JOINTS = ARM_JOINTS + FINGER_JOINTS  # IsaacGymEnvs' dof order: the arm from the base, then left and right finger


def scene_spec(name: str) -> mujoco.MjSpec:
    """The MjSpec of a Franka scene of assets/franka_panda/ (e.g. "franka_cabinet.xml"), for a task to edit."""
    return mujoco.MjSpec.from_file(str(FRANKA_DIR / name))


class FrankaArm:
    """Named views of the Franka's 9 joints (N = num worlds), zero-copy slices of the simulation's qpos/qvel.

    dof_pos (N, 9) rad (fingers: m), dof_vel (N, 9), in `JOINTS` order; dof_lower / dof_upper (9,) the joint limits.
    """

    def __init__(self, mj_model: mujoco.MjModel, qpos: torch.Tensor, qvel: torch.Tensor, owner: str,
                 task_name: str) -> None:
        self.dof_pos = qpos[:, joint_qpos_slice(mj_model, JOINTS, owner, task_name)]
        self.dof_vel = qvel[:, joint_qvel_slice(mj_model, JOINTS, owner, task_name)]
        ids = [joint_id(mj_model, name, owner, task_name) for name in JOINTS]
        limits = torch.as_tensor(mj_model.jnt_range[ids], dtype=torch.float32, device=qpos.device)
        self.dof_lower, self.dof_upper = limits[:, 0], limits[:, 1]

    def dof_pos_scaled(self) -> torch.Tensor:
        """(N, 9) joint positions mapped from [lower, upper] to [-1, 1] (IsaacGymEnvs' dof_pos_scaled)."""
        return 2.0 * (self.dof_pos - self.dof_lower) / (self.dof_upper - self.dof_lower) - 1.0


