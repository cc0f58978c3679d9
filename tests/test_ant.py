"""Ant's observations and reward against IsaacGymEnvs' formulas written out (compute_rot, compute_heading_and_up,
get_euler_xyz, compute_ant_reward), for random, non-trivial torso poses: the task computes them as quadratic forms of
the quaternion in a few kernels. The one deliberate difference (angle_to_target) is checked as such."""

from __future__ import annotations

import math
import re

import pytest
import torch

from conftest import ROOT, run_train


def euler_xyz_from_quat(q: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """Roll, pitch, yaw (rad, each in [0, 2 pi)) of unit quaternions (N, 4), as IsaacGym's get_euler_xyz."""
    w, x, y, z = q.unbind(-1)
    roll = torch.atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    sin_pitch = (2.0 * (w * y - z * x)).clamp(-1.0, 1.0)
    pitch = torch.asin(sin_pitch)
    yaw = torch.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    two_pi = 2.0 * math.pi
    return roll % two_pi, pitch % two_pi, yaw % two_pi


def normalize_angle(x: torch.Tensor) -> torch.Tensor:
    """Wrap angles to (-pi, pi] (IsaacGymEnvs' normalize_angle)."""
    return torch.atan2(torch.sin(x), torch.cos(x))


def _random_torso_state(task, generator: torch.Generator) -> None:
    n = task.num_envs
    quat = torch.randn(n, 4, generator=generator)
    task.robot.root_quat_w.copy_(quat / quat.norm(dim=-1, keepdim=True))
    task.robot.root_pos_w.copy_(torch.randn(n, 3, generator=generator) * 5.0 + torch.tensor([0.0, 0.0, 0.6]))
    robot = task.robot
    robot.dof_pos.copy_(robot.dof_lower + (robot.dof_upper - robot.dof_lower) * torch.rand(n, 8, generator=generator))


def _reference(task) -> dict[str, torch.Tensor]:
    """IsaacGymEnvs Ant (compute_heading_and_up, get_euler_xyz) written out directly."""
    robot = task.robot
    quat = robot.root_quat_w
    w, x, y, z = quat.unbind(-1)
    to_target = task.target_pos_w[:2] - task.robot.root_pos_w[:, :2]
    heading = torch.stack([1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y + w * z)], -1)
    roll, _, yaw = euler_xyz_from_quat(quat)
    return {
        "heading_proj": (heading * to_target).sum(-1) / to_target.norm(dim=-1),
        "up_proj": 1.0 - 2.0 * (x * x + y * y),
        "roll": roll,
        "yaw": yaw,
        # IsaacGymEnvs' compute_rot, literally: the z and x components of (target - torso), yaw in [0, 2 pi), no wrap.
        "angle_to_target_isaacgymenvs": torch.atan2(0.0 - task.robot.root_pos_w[:, 2], to_target[:, 0]) - yaw,
        # Isaac Lab's (ours): the ground-plane angle, wrapped to [-pi, pi].
        "angle_to_target": normalize_angle(torch.atan2(to_target[:, 1], to_target[:, 0]) - yaw),
        "dof_pos_scaled": 2.0 * (robot.dof_pos - robot.dof_lower) / (robot.dof_upper - robot.dof_lower) - 1.0,
    }


def test_observations_match_isaacgymenvs_formulas(ant):
    generator = torch.Generator().manual_seed(3)
    for _ in range(5):
        _random_torso_state(ant, generator)
        ant.compute_observations()
        ref = _reference(ant)
        obs = {name: ant.obs_buf[:, columns].squeeze(-1) for name, columns in ant.obs_slices.items()}
        torch.testing.assert_close(obs["yaw"], ref["yaw"], atol=1e-5, rtol=0)
        torch.testing.assert_close(obs["roll"], ref["roll"], atol=1e-5, rtol=0)
        # Angles near +-pi may wrap to the other end: compare on the circle.
        wrapped = normalize_angle(obs["angle_to_target"] - ref["angle_to_target"])
        torch.testing.assert_close(wrapped, torch.zeros_like(wrapped), atol=1e-5, rtol=0)
        torch.testing.assert_close(obs["up_proj"], ref["up_proj"], atol=1e-5, rtol=0)
        torch.testing.assert_close(obs["heading_proj"], ref["heading_proj"], atol=1e-5, rtol=0)
        torch.testing.assert_close(obs["dof_pos_scaled"], ref["dof_pos_scaled"], atol=1e-5, rtol=0)
        # IsaacGymEnvs' column order: yaw, roll, angle to target at 7-9, scaled joint positions at 12-19.
        assert ant.obs_slices["yaw"] == slice(7, 8) and ant.obs_slices["dof_pos_scaled"] == slice(12, 20)
        angles = torch.stack([obs["yaw"], obs["roll"]])
        assert angles.min() >= 0.0 and angles.max() < 2.0 * math.pi
        assert obs["angle_to_target"].abs().max() <= math.pi + 1e-6


def test_angle_to_target_differs_from_isaacgymenvs_by_whole_turns_only(ant):
    """Ours is IsaacGymEnvs' value wrapped to (-pi, pi], up to the torso's offset from the target line / 1000 m."""
    generator = torch.Generator().manual_seed(5)
    _random_torso_state(ant, generator)
    ant.compute_observations()
    ref = _reference(ant)
    theirs = ref["angle_to_target_isaacgymenvs"]
    turns = ((ant.obs_buf[:, 9] - theirs) / (2.0 * math.pi)).round()
    root = ant.robot.root_pos_w
    offset = root[:, 1:3].abs().sum(-1) / (ant.target_pos_w[0] - root[:, 0])  # rad, bound
    residual = (ant.obs_buf[:, 9] - theirs - 2.0 * math.pi * turns).abs()
    assert (residual <= offset + 1e-5).all(), (residual, offset)
    assert (turns != 0).any()  # theirs leaves (-pi, pi] for some poses: the jump ours removes


def test_reward_matches_isaacgymenvs_compute_ant_reward(ant):
    """compute_ant_reward written out on our observation buffer; joints at the upper limit only, as IsaacGymEnvs."""
    generator = torch.Generator().manual_seed(6)
    _random_torso_state(ant, generator)
    ant.robot.dof_pos.copy_(torch.where(torch.rand(ant.num_envs, 8, generator=generator) < 0.3,
                                  torch.where(torch.rand(ant.num_envs, 8, generator=generator) < 0.5,
                                              ant.robot.dof_upper, ant.robot.dof_lower), ant.robot.dof_pos))
    ant.actions.copy_(torch.rand(ant.num_envs, 8, generator=generator) * 2.0 - 1.0)
    ant.compute_observations()
    potentials = ant.potentials.clone()
    ant.compute_reward()
    obs, cfg = ant.obs_buf, ant.env_cfg
    heading = torch.where(obs[:, 11] > 0.8, cfg.headingWeight, cfg.headingWeight * obs[:, 11] / 0.8)
    up = torch.where(obs[:, 10] > 0.93, cfg.upWeight, 0.0)
    actions_cost = (ant.actions**2).sum(-1)
    electricity_cost = (ant.actions * obs[:, 20:28]).abs().sum(-1)
    dof_at_limit_cost = (obs[:, 12:20] > 0.99).sum(-1)
    progress = ant.potentials - potentials
    total = (progress + cfg.aliveReward + up + heading - cfg.actionsCost * actions_cost
             - cfg.energyCost * electricity_cost - dof_at_limit_cost * cfg.jointsAtLimitCost)
    expected = torch.where(obs[:, 0] < cfg.terminationHeight, torch.full_like(total, cfg.deathCost), total)
    torch.testing.assert_close(ant.rew_buf, expected, atol=1e-4, rtol=1e-5)
    lower_only = (obs[:, 12:20] < -0.99).any(-1) & ~(obs[:, 12:20] > 0.99).any(-1)
    assert lower_only.any()  # some worlds sit at a lower limit only: they pay no limit cost here


def test_reward_heading_and_upright_follow_the_projections(ant):
    generator = torch.Generator().manual_seed(4)
    _random_torso_state(ant, generator)
    ant.compute_reward()
    ref = _reference(ant)
    cfg = ant.env_cfg
    alive = (ant.robot.root_pos_w[:, 2] >= cfg.terminationHeight).float()
    expected_heading = torch.where(ref["heading_proj"] > 0.8, cfg.headingWeight,
                                   cfg.headingWeight * ref["heading_proj"] / 0.8) * alive
    torch.testing.assert_close(ant.reward_terms["heading"], expected_heading, atol=1e-5, rtol=0)
    expected_upright = torch.where(ref["up_proj"] > 0.93, cfg.upWeight, 0.0) * alive
    torch.testing.assert_close(ant.reward_terms["upright"], expected_upright)
    assert 0.0 < alive.mean() < 1.0  # the random heights cover both standing and fallen torsos


@pytest.mark.parametrize("physics", ["mujoco", "warp"])
def test_shipped_policy_runs_at_isaacgymenvs_level_on_both_engines(physics):
    """assets/policies/Ant.pth (IsaacGymEnvs' default run, 4096 envs and 500 epochs, trained on MuJoCo C on the
    2-core CPU) still runs: over 1000 steps at 64 envs the finished episodes average well above IsaacGymEnvs'
    ~5500 at 500 epochs and last nearly the whole 1000 steps, on the engine it was trained on and on MuJoCo Warp
    (measured: 7863 / 978 steps on MuJoCo C, 8038 / 991 on MuJoCo Warp). Fails if the model, the observation
    layout or the reward drift away from what the policy was trained on."""
    played = run_train("task=Ant", "test=True", f"checkpoint={ROOT / 'assets' / 'policies' / 'Ant.pth'}",
                       "num_envs=64", "test_steps=1000", f"physics={physics}")
    assert played.returncode == 0, (played.stdout + played.stderr)[-4000:]
    line = next(line for line in played.stdout.splitlines() if line.startswith("playback:"))
    match = re.search(r"(\d+) episodes finished.*mean episode reward ([\d.]+), mean episode length ([\d.]+)", line)
    assert match, line
    episodes, reward, length = int(match[1]), float(match[2]), float(match[3])
    assert episodes >= 64 and reward > 6000 and length > 900, line
