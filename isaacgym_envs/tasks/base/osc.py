"""Operational-space control of one site of an arm, for any arm task: joint torques that move the site by a pose
offset, from the engine's Jacobian and mass matrix (`Simulation.site_jacobian`, `Simulation.mass_matrix`), on the
device with MuJoCo Warp and through MuJoCo C's functions on the CPU.

`osc_torques` is IsaacGymEnvs FrankaCubeStack's `_compute_osc_torques` (Khatib 1987, with a joint-space nullspace
task that holds the arm near a rest pose): tau = J^T Lambda (kp dpose - kd v) + (I - J^T Jbar^T) M (kp_null
wrap(q_rest - q) - kd_null qd), Lambda = (J M^-1 J^T)^-1, clamped to the effort limits.

Small matrix products are written as multiply-and-sum rather than matmuls: rl_games turns on TF32 matmuls on CUDA,
which would round them to ~1e-3; the inverses use `inv_ex`, which never waits on the host to check for errors.
"""

from __future__ import annotations

import math

import mujoco
import torch

from isaacgym_envs.sim import Simulation
from isaacgym_envs.utils.rotations import quat_conjugate, quat_mul


def _matmul(a: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
    """Batched a @ b for small matrices, exact in float32 whatever torch's TF32 setting."""
    return (a.unsqueeze(-1) * b.unsqueeze(-3)).sum(-2)


def orientation_error(target_quat: torch.Tensor, quat: torch.Tensor) -> torch.Tensor:
    """(N, 3) rotation vector (rad, world frame) that turns `quat` into `target_quat` (both (N, 4) wxyz), the
    shorter way round."""
    diff = quat_mul(target_quat, quat_conjugate(quat))
    diff = torch.where(diff[:, :1] < 0, -diff, diff)
    sin_half = torch.linalg.vector_norm(diff[:, 1:], dim=-1, keepdim=True)
    angle = 2.0 * torch.atan2(sin_half, diff[:, :1])
    return diff[:, 1:] * torch.where(sin_half > 1e-9, angle / sin_half.clamp(min=1e-9), torch.full_like(angle, 2.0))


def osc_torques(
    dpose: torch.Tensor,
    jacobian: torch.Tensor,
    mass_matrix: torch.Tensor,
    site_vel: torch.Tensor,
    dof_pos: torch.Tensor,
    dof_vel: torch.Tensor,
    rest_pos: torch.Tensor,
    kp: torch.Tensor,
    kd: torch.Tensor,
    kp_null: torch.Tensor,
    kd_null: torch.Tensor,
    effort_limit: torch.Tensor,
) -> torch.Tensor:
    """(N, n) joint torques (IsaacGymEnvs' `_compute_osc_torques`).

    dpose (N, 6): the site's position offset (m) and rotation vector (rad) to move by, world frame; jacobian
    (N, 6, n) of the site over the n controlled dofs; mass_matrix (N, n, n); site_vel (N, 6) its linear and angular
    velocity; dof_pos, dof_vel (N, n); rest_pos (n,) the nullspace task's pose; kp, kd (6,); kp_null, kd_null (n,);
    effort_limit (n,) N m.
    """
    n = jacobian.shape[-1]
    jacobian_t = jacobian.transpose(1, 2)
    mm_inv = torch.linalg.inv_ex(mass_matrix)[0]
    lam = torch.linalg.inv_ex(_matmul(_matmul(jacobian, mm_inv), jacobian_t))[0]  # (N, 6, 6) task-space inertia
    wrench = kp * dpose - kd * site_vel
    u = _matmul(_matmul(jacobian_t, lam), wrench.unsqueeze(-1))
    jbar_t = _matmul(_matmul(lam, jacobian), mm_inv)  # (N, 6, n): the dynamically consistent inverse, transposed
    u_null = kd_null * -dof_vel + kp_null * ((rest_pos - dof_pos + math.pi) % (2 * math.pi) - math.pi)
    u_null = _matmul(mass_matrix, u_null.unsqueeze(-1))
    eye = torch.eye(n, device=jacobian.device, dtype=jacobian.dtype)
    u = u + _matmul(eye - _matmul(jacobian_t, jbar_t), u_null)
    return torch.clamp(u.squeeze(-1), -effort_limit, effort_limit)


class OperationalSpaceController:
    """Torques on joints `joint_names` that move site `site` of `sim`'s model by a pose offset each control step.

    Gains as IsaacGymEnvs FrankaCubeStack's: kd = 2 sqrt(kp) and kd_null = 2 sqrt(kp_null) unless given (critically
    damped). `rest_pos` (n,) is the nullspace task's pose; `effort_limit` (n,) N m clamps the result.
    """

    def __init__(self, sim: Simulation, mj_model: mujoco.MjModel, site: str, joint_names: list[str], *,
                 kp: float | list[float], kp_null: float | list[float], rest_pos: torch.Tensor,
                 effort_limit: torch.Tensor, kd: float | list[float] | None = None,
                 kd_null: float | list[float] | None = None) -> None:
        dev, n = sim.torch_device, len(joint_names)
        self.sim = sim
        self.site_id = mujoco.mj_name2id(mj_model, mujoco.mjtObj.mjOBJ_SITE, site)
        if self.site_id < 0:
            raise ValueError(f"OperationalSpaceController: the model has no site {site!r}")
        joints = [mujoco.mj_name2id(mj_model, mujoco.mjtObj.mjOBJ_JOINT, name) for name in joint_names]
        if min(joints) < 0:
            raise ValueError(f"OperationalSpaceController: the model lacks joints of {joint_names}")
        self.dof_ids = torch.as_tensor(mj_model.jnt_dofadr[joints], device=dev)
        self.qpos_ids = torch.as_tensor(mj_model.jnt_qposadr[joints], device=dev)

        def gains(value: float | list[float] | None, size: int, fallback: torch.Tensor | None = None) -> torch.Tensor:
            if value is None:
                return 2.0 * torch.sqrt(fallback)
            return torch.as_tensor(value, dtype=torch.float32, device=dev).expand(size).clone()

        self.kp = gains(kp, 6)
        self.kd = gains(kd, 6, self.kp)
        self.kp_null = gains(kp_null, n)
        self.kd_null = gains(kd_null, n, self.kp_null)
        self.rest_pos = rest_pos.to(dev)
        self.effort_limit = effort_limit.to(dev)

    def torques(self, dpose: torch.Tensor) -> torch.Tensor:
        """(N, n) torques moving the site by `dpose` (N, 6): position offset (m), rotation vector (rad), world."""
        full_jacobian = self.sim.site_jacobian(self.site_id)  # (N, 6, nv)
        site_vel = (full_jacobian * self.sim.qvel.unsqueeze(1)).sum(-1)  # (N, 6) every dof's motion counts
        jacobian = full_jacobian[:, :, self.dof_ids]
        mass = self.sim.mass_matrix()[:, self.dof_ids][:, :, self.dof_ids]
        return osc_torques(dpose, jacobian, mass, site_vel, self.sim.qpos[:, self.qpos_ids],
                           self.sim.qvel[:, self.dof_ids], self.rest_pos, self.kp, self.kd, self.kp_null,
                           self.kd_null, self.effort_limit)
