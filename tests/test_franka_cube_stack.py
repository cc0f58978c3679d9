"""FrankaCubeStack against IsaacGymEnvs' franka_cube_stack.py written out (compute_franka_reward, the observation
order, the resets, the action scaling, osc and joint_tor), a scripted pick-and-place that earns every reward stage on
MuJoCo C, the task on MuJoCo Warp, and IsaacGymEnvs' own FrankaCubeStack files through train.py."""

from __future__ import annotations

import math

import pytest
import torch

from conftest import ROOT, make_task, run_train

IGE_CFG = ROOT / "tests" / "isaacgymenvs_1_5_1" / "cfg"


@pytest.fixture(scope="module")
def stack():
    task = make_task("FrankaCubeStack", 8, "physics=mujoco")
    yield task
    task.close()


def isaacgymenvs_reward(eef_pos, eef_lf_pos, eef_rf_pos, cube_a_pos, cube_b_pos, scales):
    """IsaacGymEnvs' compute_franka_reward (cube stack), literally; its states dict spelled out."""
    n = eef_pos.shape[0]
    cube_a_size, cube_b_size = torch.full((n,), 0.05), torch.full((n,), 0.07)
    target_height = cube_b_size + cube_a_size / 2.0
    d = torch.norm(cube_a_pos - eef_pos, dim=-1)
    d_lf = torch.norm(cube_a_pos - eef_lf_pos, dim=-1)
    d_rf = torch.norm(cube_a_pos - eef_rf_pos, dim=-1)
    dist_reward = 1 - torch.tanh(10.0 * (d + d_lf + d_rf) / 3)
    cube_a_height = cube_a_pos[:, 2] - 1.025
    cube_a_lifted = (cube_a_height - cube_a_size) > 0.04
    lift_reward = cube_a_lifted
    a_to_b = cube_b_pos - cube_a_pos
    offset = torch.zeros_like(a_to_b)
    offset[:, 2] = (cube_a_size + cube_b_size) / 2
    d_ab = torch.norm(a_to_b + offset, dim=-1)
    align_reward = (1 - torch.tanh(10.0 * d_ab)) * cube_a_lifted
    dist_reward = torch.max(dist_reward, align_reward)
    cube_a_align_cube_b = (torch.norm(a_to_b[:, :2], dim=-1) < 0.02)
    cube_a_on_cube_b = torch.abs(cube_a_height - target_height) < 0.02
    gripper_away_from_cube_a = (d > 0.04)
    stack_reward = cube_a_align_cube_b & cube_a_on_cube_b & gripper_away_from_cube_a
    dist_scale, lift_scale, align_scale, stack_scale = scales
    rewards = torch.where(stack_reward, stack_scale * stack_reward,
                          dist_scale * dist_reward + lift_scale * lift_reward + align_scale * align_reward)
    return rewards, stack_reward


def test_reward_terms_sum_to_isaacgymenvs_reward():
    from isaacgym_envs.tasks.franka_cube_stack import FrankaCubeStackEnvConfig, franka_cube_stack_reward

    g = torch.Generator().manual_seed(0)
    n = 96
    cfg = FrankaCubeStackEnvConfig()
    cube_b = torch.cat([0.2 * torch.rand(n, 2, generator=g) - 0.1, torch.full((n, 1), 1.06)], -1)
    cube_a = cube_b + torch.tensor([0.0, 0.0, 0.06]) + 0.01 * torch.randn(n, 3, generator=g)  # near stacked
    cube_a[: n // 3, 2] = 1.05  # on the table
    cube_a[n // 3: n // 2, 2] = 1.13  # lifted, away from B
    cube_a[n // 3: n // 2, :2] += 0.2
    eef = cube_a + 0.05 * torch.randn(n, 3, generator=g)
    eef[n // 2: 2 * n // 3] = cube_a[n // 2: 2 * n // 3] + 0.005  # still holding: no stack reward
    lf, rf = eef + torch.tensor([0.0, 0.04, 0.0]), eef - torch.tensor([0.0, 0.04, 0.0])
    scales = (cfg.distRewardScale, cfg.liftRewardScale, cfg.alignRewardScale, cfg.stackRewardScale)
    reference, reference_stacked = isaacgymenvs_reward(eef, lf, rf, cube_a, cube_b, scales)
    terms, stacked = franka_cube_stack_reward(eef, lf, rf, cube_a, cube_b, cfg)
    assert list(terms) == ["distance", "lift", "align", "stack"]
    assert torch.allclose(torch.stack(list(terms.values())).sum(0), reference, atol=1e-6)
    assert torch.equal(stacked, reference_stacked)
    assert 5 < stacked.sum() < n // 2 and (terms["lift"] > 0).sum() > stacked.sum()  # every stage occurs
    assert torch.equal(terms["stack"], 16.0 * stacked.float())
    assert all(torch.equal(term[stacked], torch.zeros(int(stacked.sum()))) for name, term in terms.items()
               if name != "stack")


def test_observations_in_isaacgymenvs_order(stack):
    task = stack
    task.reset()
    task.sim.forward()
    task.compute_observations()
    obs = task.obs_buf
    assert [name for name, _ in task.obs_layout] == ["cube_a_quat", "cube_a_pos", "cube_a_to_cube_b_pos", "eef_pos",
                                                     "eef_quat", "q_gripper"] and obs.shape == (8, 19)
    expected = torch.cat([task.cube_a_pose[:, 3:], task.cube_a_pose[:, :3],
                          task.cube_b_pose[:, :3] - task.cube_a_pose[:, :3], task.eef_pos_w, task.eef_quat_w,
                          task.arm.dof_pos[:, 7:]], -1)
    assert torch.equal(obs, expected)
    assert ((task.eef_pos_w[:, 2] > 1.05) & (task.eef_pos_w[:, 2] < 1.5)).all()  # over the table (1.218 at rest)


def test_reset_places_cubes_apart_on_the_table_and_the_arm_near_its_default(stack):
    from isaacgym_envs.tasks.franka_cube_stack import DEFAULT_DOF_POS

    task = make_task("FrankaCubeStack", 64, "physics=mujoco")
    try:
        task.reset()
        for pose, size in ((task.cube_a_pose, 0.05), (task.cube_b_pose, 0.07)):
            assert (pose[:, :2].abs() <= 0.25).all() and pose[:, :2].std(0).min() > 0.05
            assert torch.allclose(pose[:, 2], torch.full((64,), 1.025 + size / 2))
            quat = pose[:, 3:]
            assert torch.allclose(quat[:, 1:3], torch.zeros(64, 2)) and (quat[:, 0] >= math.cos(0.785 / 2) - 1e-6).all()
        gap = (task.cube_a_pose[:, :2] - task.cube_b_pose[:, :2]).norm(dim=-1)
        assert (gap >= 0.12 * math.sqrt(2)).all()
        default = torch.tensor(DEFAULT_DOF_POS)
        offset = task.arm.dof_pos - default
        assert (offset[:, :7].abs() <= 0.25 + 1e-6).all() and offset[:, :7].std(0).min() > 0.05
        assert torch.equal(task.arm.dof_pos[:, 7:], default[7:].expand(64, 2))
        assert torch.equal(task.arm.dof_vel, torch.zeros(64, 9))
    finally:
        task.close()


def test_joint_tor_actions_are_torques_times_effort_limits_and_a_gripper_switch():
    task = make_task("FrankaCubeStack", 4, "physics=mujoco", controlType="joint_tor", numActions=8)
    try:
        assert task.num_actions == 8 and task.num_obs == 26
        task.reset()
        actions = torch.linspace(-1.0, 1.0, 8).expand(4, 8).clone()
        actions[:2, 7] = -0.5
        task.step(actions)
        limits = torch.tensor([87.0] * 4 + [12.0] * 3)
        assert torch.allclose(task.sim.ctrl[:, :7], actions[:, :7] * limits)
        assert torch.equal(task.sim.ctrl[:, 7:], torch.tensor([[0.0, 0.0]] * 2 + [[0.04, 0.04]] * 2))
    finally:
        task.close()


def test_osc_actions_scale_by_the_command_limits(stack):
    task = stack
    task.reset()
    actions = torch.zeros(8, 7)
    actions[:, 0] = 0.5  # 5 cm along x
    expected = task.osc.torques(actions[:, :6] * torch.tensor([0.1] * 3 + [0.5] * 3))
    task.pre_physics_step(actions)
    assert torch.allclose(task.sim.ctrl[:, :7], expected) and task.num_actions == 7


def test_schema_refuses_what_has_no_equivalent():
    from isaacgym_envs.api import compose
    from isaacgym_envs.utils.errors import ConfigError

    with pytest.raises(ConfigError, match=r"^task.env.numActions=7 does not match controlType=joint_tor; allowed: 8"):
        compose(["task=FrankaCubeStack", "task.env.controlType=joint_tor"])
    with pytest.raises(ConfigError, match=r"^task.env.controlType='tor' is not allowed; allowed: osc, joint_tor"):
        compose(["task=FrankaCubeStack", "task.env.controlType=tor"])
    with pytest.raises(ConfigError, match=r"^task.env.frankaPositionNoise=0.1 .* allowed: 0.0"):
        compose(["task=FrankaCubeStack", "task.env.frankaPositionNoise=0.1"])


def test_a_scripted_pick_and_place_earns_every_stage_and_ends_the_episode():
    """OSC actions from a script: above cube A, down, close, lift, over cube B, down, open, up."""
    from isaacgym_envs.tasks.base.osc import orientation_error

    n = 4
    task = make_task("FrankaCubeStack", n, "physics=mujoco", startRotationNoise=0.0)
    threads = torch.get_num_threads()
    try:
        task.reset()
        down = torch.tensor([0.0, 1.0, 0.0, 0.0]).expand(n, 4)
        logged: dict[str, list[torch.Tensor]] = {"lift": [], "align": [], "stack": [], "done": []}

        def go(target, steps: int, grip: float) -> None:
            for _ in range(steps):
                actions = torch.zeros(n, 7)
                actions[:, :3] = ((target() - task.eef_pos_w) / 0.1).clamp(-1, 1)
                actions[:, 3:6] = (orientation_error(down, task.eef_quat_w) / 0.5).clamp(-1, 1)
                actions[:, 6] = grip
                _, _, done, _ = task.step(actions)
                for name in ("lift", "align", "stack"):
                    logged[name].append(task.reward_terms[name].clone())
                logged["done"].append(done.clone())

        cube_a = lambda dz: (lambda: task.cube_a_pose[:, :3] + torch.tensor([0.0, 0.0, dz]))  # noqa: E731
        place = task.cube_b_pose[:, :3].clone()
        go(cube_a(0.1), 50, 1.0)
        go(cube_a(0.0), 40, 1.0)
        go(cube_a(0.0), 20, -1.0)
        go(cube_a(0.15), 40, -1.0)
        go(lambda: place + torch.tensor([0.0, 0.0, 0.12]), 60, -1.0)
        go(lambda: place + torch.tensor([0.0, 0.0, 0.063]), 60, -1.0)
        go(lambda: place + torch.tensor([0.0, 0.0, 0.063]), 15, 1.0)
        go(lambda: place + torch.tensor([0.0, 0.0, 0.2]), 20, 1.0)
        best = {name: torch.stack(values).max(0).values for name, values in logged.items() if name != "done"}
        assert (best["lift"] == 1.5).all()  # every world lifted cube A
        stacked = best["stack"] == 16.0
        assert stacked.sum() >= 2 and (best["align"][stacked] > 1.5).all()
        done = torch.stack(logged["done"])
        assert done[:, stacked].any(0).all()  # a stack ends the episode
        assert task.pop_log_scalars()["stack/success_rate"] >= 0.5
    finally:
        torch.set_num_threads(threads)
        task.close()


def test_franka_cube_stack_steps_on_mujoco_warp_as_on_mujoco_c():
    outs = []
    for physics in ("mujoco", "warp"):
        task = make_task("FrankaCubeStack", 2, f"physics={physics}")
        try:
            obs = task.reset()["obs"]
            actions = torch.tensor([[0.5, -0.3, 0.2, 0.1, 0.0, -0.1, 1.0]] * 2)
            for _ in range(5):
                obs, reward, _, _ = task.step(actions)
            outs.append((obs["obs"], reward))
        finally:
            task.close()
    (obs_c, rew_c), (obs_w, rew_w) = outs
    assert torch.allclose(obs_c, obs_w, atol=2e-3) and torch.allclose(rew_c, rew_w, atol=2e-3)


def test_isaacgymenvs_franka_cube_stack_files_train_unchanged(tmp_path):
    run_dir = tmp_path / "run"
    proc = run_train("task=IgeFrankaCubeStack", "train=IgeFrankaCubeStackPPO", "num_envs=8", "max_iterations=2",
                     "train.params.config.minibatch_size=64", f"hydra.run.dir={run_dir}", flags=("-cd", str(IGE_CFG)))
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-3000:]
    assert "training finished: 2 epochs" in proc.stdout
    assert next(run_dir.glob("nn/last_FrankaCubeStack_ep_2*.pth"))
