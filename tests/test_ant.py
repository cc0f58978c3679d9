"""Ant's observations and reward inputs against IsaacGymEnvs' formulas (Euler angles, heading and up projections),
for random, non-trivial torso poses: the task computes them as quadratic forms of the quaternion in a few kernels."""

from __future__ import annotations

import math

import torch

from isaacgym_envs.utils.rotations import euler_xyz_from_quat, normalize_angle


def _random_torso_state(task, generator: torch.Generator) -> None:
    n = task.num_envs
    quat = torch.randn(n, 4, generator=generator)
    task.root_quat_w.copy_(quat / quat.norm(dim=-1, keepdim=True))
    task.root_pos_w.copy_(torch.randn(n, 3, generator=generator) * 5.0 + torch.tensor([0.0, 0.0, 0.6]))
    task.dof_pos.copy_(task.dof_lower + (task.dof_upper - task.dof_lower) * torch.rand(n, 8, generator=generator))


def _reference(task) -> dict[str, torch.Tensor]:
    """IsaacGymEnvs Ant (compute_heading_and_up, get_euler_xyz) written out directly."""
    quat = task.root_quat_w
    w, x, y, z = quat.unbind(-1)
    to_target = task.target_pos_w[:2] - task.root_pos_w[:, :2]
    heading = torch.stack([1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y + w * z)], -1)
    roll, _, yaw = euler_xyz_from_quat(quat)
    return {
        "heading_proj": (heading * to_target).sum(-1) / to_target.norm(dim=-1),
        "up_proj": 1.0 - 2.0 * (x * x + y * y),
        "roll": roll,
        "yaw": yaw,
        "angle_to_target": normalize_angle(torch.atan2(to_target[:, 1], to_target[:, 0]) - yaw),
        "dof_pos_scaled": 2.0 * (task.dof_pos - task.dof_lower) / (task.dof_upper - task.dof_lower) - 1.0,
    }


def test_observations_match_isaacgymenvs_formulas(ant):
    generator = torch.Generator().manual_seed(3)
    for _ in range(5):
        _random_torso_state(ant, generator)
        ant.compute_observations()
        ref = _reference(ant)
        obs = ant.obs_buf
        torch.testing.assert_close(obs[:, 7], ref["yaw"], atol=1e-5, rtol=0)
        torch.testing.assert_close(obs[:, 8], ref["roll"], atol=1e-5, rtol=0)
        # Angles near +-pi may wrap to the other end: compare on the circle.
        wrapped = normalize_angle(obs[:, 9] - ref["angle_to_target"])
        torch.testing.assert_close(wrapped, torch.zeros_like(wrapped), atol=1e-5, rtol=0)
        torch.testing.assert_close(obs[:, 10], ref["up_proj"], atol=1e-5, rtol=0)
        torch.testing.assert_close(obs[:, 11], ref["heading_proj"], atol=1e-5, rtol=0)
        torch.testing.assert_close(obs[:, 12:20], ref["dof_pos_scaled"], atol=1e-5, rtol=0)
        assert obs[:, 7:9].min() >= 0.0 and obs[:, 7:9].max() < 2.0 * math.pi


def test_reward_heading_and_upright_follow_the_projections(ant):
    generator = torch.Generator().manual_seed(4)
    _random_torso_state(ant, generator)
    ant.compute_reward()
    ref = _reference(ant)
    cfg = ant.env_cfg
    alive = (ant.root_pos_w[:, 2] >= cfg.terminationHeight).float()
    expected_heading = torch.where(ref["heading_proj"] > 0.8, cfg.headingWeight,
                                   cfg.headingWeight * ref["heading_proj"] / 0.8) * alive
    torch.testing.assert_close(ant.reward_terms["heading"], expected_heading, atol=1e-5, rtol=0)
    expected_upright = torch.where(ref["up_proj"] > 0.93, cfg.upWeight, 0.0) * alive
    torch.testing.assert_close(ant.reward_terms["upright"], expected_upright)
    assert 0.0 < alive.mean() < 1.0  # the random heights cover both standing and fallen torsos
