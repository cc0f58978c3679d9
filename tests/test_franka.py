"""The Franka tasks and the end-effector controller: the model on both engines, FrankaCabinet's observations and
reward terms against IsaacGymEnvs' formulas written out (franka_cabinet.py: init_data, compute_grasp_transforms,
compute_franka_reward), its resets and actions, the engines' Jacobians and mass matrices, an OSC reach on both
engines, and IsaacGymEnvs' own FrankaCabinet files through train.py."""

from __future__ import annotations

import dataclasses
import math
import re

import mujoco
import numpy as np
import pytest
import torch

from conftest import ROOT, make_task, run_train

IGE_CFG = ROOT / "tests" / "isaacgymenvs_1_5_1" / "cfg"
PANDA = ROOT / "assets" / "franka_panda"
ARM = [f"panda_joint{i}" for i in range(1, 8)]


@pytest.fixture(scope="module")
def cabinet():
    task = make_task("FrankaCabinet", 8, "physics=mujoco", numProps=16)  # IsaacGymEnvs' props
    yield task
    task.close()


@pytest.fixture(scope="module")
def cabinet_warp():
    task = make_task("FrankaCabinet", 4, "physics=warp", numProps=16)
    yield task
    task.close()


def quat_rotate_xyzw(q: torch.Tensor, v: torch.Tensor) -> torch.Tensor:
    """IsaacGym's quat_apply / tf_vector for xyzw quaternions."""
    xyz, w = q[:, :3], q[:, 3:]
    t = 2.0 * torch.cross(xyz, v, dim=-1)
    return v + w * t + torch.cross(xyz, t, dim=-1)


def isaacgymenvs_reward(franka_grasp_pos, drawer_grasp_pos, franka_grasp_rot, drawer_grasp_rot, lfinger_pos,
                        rfinger_pos, drawer_dof_pos, actions, scales):
    """IsaacGymEnvs' compute_franka_reward, literally (rotations xyzw; its fixed axes; the drawer's dof 3 here
    `drawer_dof_pos`)."""
    n = franka_grasp_pos.shape[0]
    dist_scale, rot_scale, around_scale, open_scale, finger_scale, action_scale = scales
    axis = lambda *v: torch.tensor(v, dtype=torch.float32).repeat(n, 1)  # noqa: E731
    d = torch.norm(franka_grasp_pos - drawer_grasp_pos, p=2, dim=-1)
    dist_reward = 1.0 / (1.0 + d ** 2)
    dist_reward *= dist_reward
    dist_reward = torch.where(d <= 0.02, dist_reward * 2, dist_reward)
    axis1 = quat_rotate_xyzw(franka_grasp_rot, axis(0, 0, 1))
    axis2 = quat_rotate_xyzw(drawer_grasp_rot, axis(-1, 0, 0))
    axis3 = quat_rotate_xyzw(franka_grasp_rot, axis(0, 1, 0))
    axis4 = quat_rotate_xyzw(drawer_grasp_rot, axis(0, 0, 1))
    dot1 = torch.bmm(axis1.view(n, 1, 3), axis2.view(n, 3, 1)).squeeze(-1).squeeze(-1)
    dot2 = torch.bmm(axis3.view(n, 1, 3), axis4.view(n, 3, 1)).squeeze(-1).squeeze(-1)
    rot_reward = 0.5 * (torch.sign(dot1) * dot1 ** 2 + torch.sign(dot2) * dot2 ** 2)
    around_handle_reward = torch.zeros_like(rot_reward)
    around_handle_reward = torch.where(lfinger_pos[:, 2] > drawer_grasp_pos[:, 2],
                                       torch.where(rfinger_pos[:, 2] < drawer_grasp_pos[:, 2],
                                                   around_handle_reward + 0.5, around_handle_reward),
                                       around_handle_reward)
    finger_dist_reward = torch.zeros_like(rot_reward)
    lfinger_dist = torch.abs(lfinger_pos[:, 2] - drawer_grasp_pos[:, 2])
    rfinger_dist = torch.abs(rfinger_pos[:, 2] - drawer_grasp_pos[:, 2])
    finger_dist_reward = torch.where(lfinger_pos[:, 2] > drawer_grasp_pos[:, 2],
                                     torch.where(rfinger_pos[:, 2] < drawer_grasp_pos[:, 2],
                                                 (0.04 - lfinger_dist) + (0.04 - rfinger_dist), finger_dist_reward),
                                     finger_dist_reward)
    action_penalty = torch.sum(actions ** 2, dim=-1)
    open_reward = drawer_dof_pos * around_handle_reward + drawer_dof_pos
    rewards = dist_scale * dist_reward + rot_scale * rot_reward + around_scale * around_handle_reward \
        + open_scale * open_reward + finger_scale * finger_dist_reward - action_scale * action_penalty
    rewards = torch.where(drawer_dof_pos > 0.01, rewards + 0.5, rewards)
    rewards = torch.where(drawer_dof_pos > 0.2, rewards + around_handle_reward, rewards)
    rewards = torch.where(drawer_dof_pos > 0.39, rewards + (2.0 * around_handle_reward), rewards)
    rewards = torch.where(lfinger_pos[:, 0] < drawer_grasp_pos[:, 0] - 0.04, torch.ones_like(rewards) * -1, rewards)
    rewards = torch.where(rfinger_pos[:, 0] < drawer_grasp_pos[:, 0] - 0.04, torch.ones_like(rewards) * -1, rewards)
    reset = drawer_dof_pos > 0.39
    return rewards, reset, {"distance": dist_scale * dist_reward, "rotation": rot_scale * rot_reward,
                            "around_handle": around_scale * around_handle_reward,
                            "finger_distance": finger_scale * finger_dist_reward}


# -- the model -------------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("xml", ["panda.xml", "panda_torque.xml", "franka_cabinet.xml"])
def test_panda_models_load_and_hold_their_pose_under_gravity_compensation(xml):
    m = mujoco.MjModel.from_xml_path(str(PANDA / xml))
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, 0)
    home = d.qpos.copy()
    m.opt.timestep = 0.0083
    for _ in range(240):
        mujoco.mj_step(m, d)
    assert np.abs(d.qpos - home).max() < 1e-3, xml  # the servos / gravcomp hold the start pose for 2 s
    colliders = [m.geom(i) for i in range(m.ngeom) if m.geom_contype[i] or m.geom_conaffinity[i]]
    assert all(g.type[0] != mujoco.mjtGeom.mjGEOM_MESH for g in colliders)  # primitives only (MuJoCo Warp)


def test_franka_cabinet_steps_on_both_engines_alike(cabinet, cabinet_warp):
    outs = []
    for task in (cabinet, cabinet_warp):
        task.generator.manual_seed(3)
        obs = task.reset()["obs"]
        assert obs.shape == (task.num_envs, 23) and torch.isfinite(obs).all()
        actions = torch.linspace(-1.0, 1.0, 9).expand(task.num_envs, 9)
        for _ in range(5):
            obs, reward, done, _ = task.step(actions)
        assert torch.isfinite(obs["obs"]).all() and torch.isfinite(reward).all()
        outs.append((obs["obs"][:4], reward[:4]))
    (obs_c, rew_c), (obs_w, rew_w) = outs
    assert torch.allclose(obs_c, obs_w, atol=2e-3) and torch.allclose(rew_c, rew_w, atol=2e-3)


# -- observations ------------------------------------------------------------------------------------------------------
def test_observations_match_isaacgymenvs_on_a_built_pose(cabinet):
    """A pose set by hand: IsaacGymEnvs' grasp transforms (init_data's local grasp pose, tf_combine) from MuJoCo's
    body poses, its dof scaling and its observation order."""
    task, m = cabinet, cabinet.mj_model
    task.reset()
    pose = torch.tensor([0.3, -0.8, 0.2, -2.0, -1.5, 1.5, 0.7, 0.02, 0.03])
    task.arm.dof_pos.copy_(pose)
    task.arm.dof_vel.copy_(torch.linspace(-1.0, 1.0, 9))
    task.drawer_pos.fill_(0.17)
    task.drawer_vel.fill_(0.05)
    task.sim.forward()
    task.compute_observations()
    obs = task.obs_buf[0]

    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, 0)  # init_data, at the start pose: the fingers' midpoint with the left
    mujoco.mj_forward(m, d)  # finger's rotation, in panda_link7, + (0, 0.04, 0) there; fixed from then on
    hand_pos, hand_rot = d.body("panda_link7").xpos, d.body("panda_link7").xmat.reshape(3, 3)
    mid = 0.5 * (d.body("panda_leftfinger").xpos + d.body("panda_rightfinger").xpos)
    local_pos = hand_rot.T @ (mid - hand_pos) + np.array([0.0, 0.04, 0.0])
    local_rot = hand_rot.T @ d.body("panda_leftfinger").xmat.reshape(3, 3)
    assert np.allclose(local_pos, [0.0, 0.04, 0.107 + 0.0584], atol=1e-6)
    d.qpos[:] = task.sim.qpos[0].double().numpy()
    d.mocap_pos[:] = task.sim.mocap_pos[0].double().numpy()
    mujoco.mj_forward(m, d)
    hand_pos, hand_rot = d.body("panda_link7").xpos, d.body("panda_link7").xmat.reshape(3, 3)
    franka_grasp = hand_pos + hand_rot @ local_pos
    franka_rot = hand_rot @ local_rot
    drawer_grasp = d.body("drawer_top").xpos + d.body("drawer_top").xmat.reshape(3, 3) @ np.array([0.3, 0.01, 0.0])
    lower, upper = m.jnt_range[:9, 0], m.jnt_range[:9, 1]
    expected = np.concatenate([2.0 * (pose.numpy() - lower) / (upper - lower) - 1.0,
                               0.1 * np.linspace(-1.0, 1.0, 9), drawer_grasp - franka_grasp, [0.17], [0.05]])
    assert torch.allclose(obs, torch.as_tensor(expected, dtype=torch.float32), atol=1e-5)
    assert np.allclose(task.gripper_forward_w[0].numpy(), franka_rot[:, 2], atol=1e-5)
    assert np.allclose(task.gripper_up_w[0].numpy(), franka_rot[:, 1], atol=1e-5)
    assert np.allclose(task.lfinger_pos_w[0].numpy(), d.body("panda_leftfinger").xpos, atol=1e-5)
    assert [name for name, _ in task.obs_layout] == ["dof_pos_scaled", "dof_vel_scaled", "to_target", "drawer_pos",
                                                     "drawer_vel"]


# -- reward --------------------------------------------------------------------------------------------------------
def test_reward_terms_sum_to_isaacgymenvs_reward_and_match_its_terms():
    from isaacgym_envs.tasks.franka_cabinet import FrankaCabinetEnvConfig, franka_cabinet_reward

    g = torch.Generator().manual_seed(0)
    n = 64
    cfg = FrankaCabinetEnvConfig()
    drawer_grasp = torch.tensor([0.35, 0.01, 0.72]) + 0.01 * torch.randn(n, 3, generator=g)
    franka_grasp = drawer_grasp + 0.05 * torch.randn(n, 3, generator=g)
    franka_grasp[:8] = drawer_grasp[:8] + 0.005  # within 0.02 m: the doubled distance reward
    quat = torch.randn(n, 4, generator=g)
    franka_rot = quat / quat.norm(dim=-1, keepdim=True)  # xyzw
    drawer_rot = torch.tensor([[0.0, 0.0, 0.0, 1.0]]).repeat(n, 1)
    spread = torch.rand(n, generator=g) * 0.06 - 0.01  # some fingers on one side of the handle only
    lfinger = franka_grasp + torch.stack([0.01 * torch.randn(n, generator=g), torch.zeros(n), spread], -1)
    rfinger = franka_grasp + torch.stack([0.01 * torch.randn(n, generator=g), torch.zeros(n), -spread + 0.01], -1)
    lfinger[:4, 0] = drawer_grasp[:4, 0] - 0.05  # bad style: a finger behind the handle
    drawer = torch.linspace(0.0, 0.4, n)  # through the 0.01, 0.2 and 0.39 bonus thresholds
    actions = torch.rand(n, 9, generator=g) * 2 - 1
    scales = (cfg.distRewardScale, cfg.rotRewardScale, cfg.aroundHandleRewardScale, cfg.openRewardScale,
              cfg.fingerDistRewardScale, cfg.actionPenaltyScale)
    reference, reference_reset, reference_terms = isaacgymenvs_reward(
        franka_grasp, drawer_grasp, franka_rot, drawer_rot, lfinger, rfinger, drawer, actions, scales)
    axis = lambda q, *v: quat_rotate_xyzw(q, torch.tensor(v, dtype=torch.float32).repeat(n, 1))  # noqa: E731
    terms, opened = franka_cabinet_reward(franka_grasp, drawer_grasp, axis(franka_rot, 0, 0, 1),
                                          axis(drawer_rot, -1, 0, 0), axis(franka_rot, 0, 1, 0),
                                          axis(drawer_rot, 0, 0, 1), lfinger, rfinger, drawer, actions, cfg)
    assert list(terms) == ["distance", "rotation", "around_handle", "open", "finger_distance", "action_penalty",
                           "open_bonus", "bad_style"]
    total = torch.stack(list(terms.values())).sum(0)
    assert torch.allclose(total, reference, atol=1e-5)
    assert torch.equal(opened, reference_reset)
    good = terms["bad_style"] == 0
    assert (~good).sum() >= 4 and good.sum() > 40
    for name, value in reference_terms.items():
        assert torch.allclose(terms[name][good], value[good], atol=1e-6), name
    around = (lfinger[:, 2] > drawer_grasp[:, 2]) & (rfinger[:, 2] < drawer_grasp[:, 2])
    assert 5 < (around & good).sum() < good.sum()  # both cases occur
    assert torch.allclose(terms["action_penalty"][good], -0.01 * (actions[good] ** 2).sum(-1))
    assert torch.allclose(terms["open"][good], 7.5 * drawer[good] * (1.0 + 0.5 * around[good].float()))
    bonus = 0.5 * (drawer > 0.01) + 0.5 * around * (drawer > 0.2) + 1.0 * around * (drawer > 0.39)
    assert torch.allclose(terms["open_bonus"][good], bonus[good].float())
    assert torch.equal(terms["bad_style"][~good], torch.full(((~good).sum(),), -1.0))
    assert all(torch.equal(term[~good], torch.zeros((~good).sum())) for name, term in terms.items()
               if name != "bad_style")


# -- resets and actions ----------------------------------------------------------------------------------------------
def test_reset_draws_joint_noise_in_range_and_closes_the_drawer(cabinet):
    from isaacgym_envs.tasks.franka_cabinet import DEFAULT_DOF_POS, prop_positions

    task = cabinet
    task.reset()
    default = torch.tensor(DEFAULT_DOF_POS)
    low = torch.maximum(default - 0.125, task.arm.dof_lower)
    high = torch.minimum(default + 0.125, task.arm.dof_upper)
    pos = task.arm.dof_pos
    assert ((pos >= low - 1e-6) & (pos <= high + 1e-6)).all()
    assert pos.std(0).min() > 0.01  # drawn per world
    assert torch.equal(task.targets, pos) and torch.equal(task.arm.dof_vel, torch.zeros_like(pos))
    assert torch.equal(task.drawer_pos, torch.zeros(8)) and torch.equal(task.drawer_vel, torch.zeros(8))
    props = torch.tensor(prop_positions(16, [0.0515, 0.0, 0.7172]))
    assert torch.allclose(task.props_pos_w, props.expand(8, 16, 3))
    assert props[:, 0].min() == pytest.approx(0.0515 - 0.135) and props[:, 1].max() == pytest.approx(0.135)


def test_start_position_noise_moves_each_cabinet_and_its_props():
    task = make_task("FrankaCabinet", 16, "physics=mujoco", startPositionNoise=0.2, numProps=4)
    try:
        task.reset()
        offset = task.sim.mocap_pos[:, 0] - torch.tensor([0.0, 0.0, 0.4])
        assert torch.allclose(offset, task.cabinet_offset_w, atol=1e-6)
        assert (offset[:, :2].abs() <= 0.1).all() and (offset[:, 2] >= 0).all() and (offset[:, 2] <= 0.1).all()
        assert offset.std(0).min() > 0.01
        task.sim.forward()
        drawer_grasp = torch.tensor([0.0515 + 0.3, 0.01, 0.7172]) + offset
        assert torch.allclose(task.drawer_grasp_pos_w, drawer_grasp, atol=1e-5)
        assert torch.allclose(task.props_pos_w[:, 0], torch.tensor([0.0515 - 0.045, -0.045, 0.7172]) + offset)
    finally:
        task.close()


def test_actions_move_the_joint_targets_by_speed_scale_dt_action_scale(cabinet):
    task = cabinet
    task.reset()
    start = task.targets.clone()
    actions = torch.full((8, 9), 0.5)
    actions[:, 3] = -1.0
    task.step(actions)
    step = 0.0166 * 7.5 * torch.tensor([0.5, 0.5, 0.5, -1.0, 0.5, 0.5, 0.5, 0.05, 0.05])
    expected = torch.clamp(start + step, task.arm.dof_lower, task.arm.dof_upper)
    assert torch.allclose(task.targets, expected, atol=1e-6)
    assert torch.equal(task.sim.ctrl, task.targets)


def open_drawers(task, worlds: slice, opening: float) -> None:
    """Teleport the drawers of `worlds` open, with the props inside them, and fold the elbow (joint 4) so that the
    hand, which starts near the handle, is out of the drawer's way (left there, either pushes it shut again)."""
    task.props_pos_w[worlds, :, 0] += opening - task.drawer_pos[worlds].unsqueeze(-1)
    task.drawer_pos[worlds] = opening
    task.arm.dof_pos[worlds, 3] = -3.0
    task.targets[worlds, 3] = -3.0


def test_an_opened_drawer_ends_the_episode_and_counts_as_a_success(cabinet):
    task = cabinet
    task.reset()
    task.pop_log_scalars()
    open_drawers(task, slice(0, 2), 0.395)
    open_drawers(task, slice(2, 4), 0.1)
    _, _, done, _ = task.step(torch.zeros(8, 9))
    assert done[:2].all() and not done[2:].any()
    assert torch.equal(task.last_episode.values["success"][:2], torch.ones(2))
    scalars = task.pop_log_scalars()  # over the 8 worlds' last episodes (earlier tests may have ended some)
    assert scalars["drawer/success_rate"] >= 2 / 8 and scalars["drawer/final_opening_m"] > 0.39 * 2 / 8
    assert scalars["drawer/opening_m"] == pytest.approx((2 * 0.395 + 2 * 0.1) / 8, abs=0.01)
    assert {f"reward_terms/{name}" for name in task.reward_terms} <= set(scalars)


def test_the_success_rate_counts_each_world_once_so_early_successes_between_time_out_waves_do_not_inflate_it(
        cabinet):
    """Worlds 0 and 1 open the drawer twice (4 early episodes), the 6 others time out once: per world 2 of 8 succeed,
    where a rate over the finished episodes would read 4 of 10."""
    task = cabinet
    task.reset()
    task.pop_log_scalars()
    for _ in range(2):
        open_drawers(task, slice(0, 2), 0.395)
        _, _, done, _ = task.step(torch.zeros(8, 9))
        assert done[:2].all() and not done[2:].any()
    task.progress_buf[2:] = task.max_episode_length - 1
    _, _, done, _ = task.step(torch.zeros(8, 9))
    assert done[2:].all() and not done[:2].any()
    assert task.pop_log_scalars()["drawer/success_rate"] == pytest.approx(2 / 8)


def test_a_scripted_policy_opens_the_drawer_through_the_joint_target_actions():
    """Differential IK on the engine's Jacobian, sent through the task's own actions (joint target deltas): in front
    of the handle, onto it, close the fingers, pull. The pinch holds through the pull and the episode ends opened."""
    from isaacgym_envs.tasks.base.osc import orientation_error

    n = 4
    task = make_task("FrankaCabinet", n, "physics=mujoco")
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        task.reset()
        m, d = task.mj_model, mujoco.MjData(task.mj_model)
        site = m.site("panda_grip_site").id
        facing = np.zeros(4)  # the hand's z axis along -x (into the cabinet), its y axis up (fingers above, below)
        mujoco.mju_mat2Quat(facing, np.array([[0.0, 0.0, -1.0], [-1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]).flatten())
        facing = torch.tensor(facing, dtype=torch.float32).expand(n, 4)

        def grip_pose() -> tuple[torch.Tensor, torch.Tensor]:
            pos, quat = np.zeros((n, 3)), np.zeros((n, 4))
            for world in range(n):
                d.qpos[:] = task.sim.qpos[world].double().numpy()
                mujoco.mj_kinematics(m, d)
                pos[world] = d.site_xpos[site]
                mujoco.mju_mat2Quat(quat[world], d.site_xmat[site])
            return torch.as_tensor(pos, dtype=torch.float32), torch.as_tensor(quat, dtype=torch.float32)

        opened, done_any = [], torch.zeros(n, dtype=torch.bool)

        def go(offset: list[float], steps: int, fingers: float) -> None:
            nonlocal done_any
            for _ in range(steps):
                pos, quat = grip_pose()
                bar = task.drawer_grasp_pos_w + torch.tensor([0.0, -0.01, 0.0095])  # the handle bar's centre
                error = torch.cat([bar + torch.tensor(offset) - pos, orientation_error(facing, quat)], -1)
                jacobian = task.sim.site_jacobian(site)[:, :, :7]
                solve = jacobian @ jacobian.transpose(1, 2) + 1e-3 * torch.eye(6)
                dq = (jacobian.transpose(1, 2) @ torch.linalg.solve(solve, error.clamp(-0.05, 0.05).unsqueeze(-1)))
                actions = torch.full((n, 9), fingers)
                actions[:, :7] = (task.arm.dof_pos[:, :7] + dq.squeeze(-1) - task.targets[:, :7]) / (task.dt * 7.5)
                _, _, done, _ = task.step(actions.clamp(-1.0, 1.0))
                opened.append(task.drawer_pos.clone())
                done_any |= done

        go([0.12, 0.0, 0.0], 80, 1.0)
        go([0.0, 0.0, 0.0], 60, 1.0)
        task.pop_log_scalars()
        go([0.0, 0.0, 0.0], 40, -1.0)
        for k in range(8):
            go([0.05 * (k + 1), 0.0, 0.0], 20, -1.0)
        assert done_any.sum() >= 2  # 340 steps < episodeLength: only the drawer past 0.39 m ends an episode
        assert (torch.stack(opened).max(0).values[done_any] > 0.3).all()  # the step before the reset
        scalars = task.pop_log_scalars()
        assert scalars["drawer/success_rate"] == 1.0 and scalars["drawer/final_opening_m"] > 0.39
    finally:
        torch.set_num_threads(threads)
        task.close()


# -- Jacobians, mass matrices and the operational-space controller ---------------------------------------------------
@pytest.fixture(scope="module")
def torque_model():
    return mujoco.MjModel.from_xml_path(str(PANDA / "panda_torque.xml"))


def _sim(engine: str, m: mujoco.MjModel, n: int):
    from isaacgym_envs.sim import make_simulation

    m.opt.timestep = 0.0166 / 2
    return make_simulation(engine, m, n, "cpu", 2, refresh="kinematics", threads=1)


@pytest.mark.parametrize("engine", ["mujoco", "warp"])
def test_site_jacobian_and_mass_matrix_are_mujocos(engine, torque_model):
    m, n = torque_model, 3
    sim = _sim(engine, m, n)
    try:
        g = torch.Generator().manual_seed(1)
        lower, upper = torch.as_tensor(m.jnt_range[:, 0]), torch.as_tensor(m.jnt_range[:, 1])
        qpos = (lower + (upper - lower) * torch.rand(n, m.nq, generator=g, dtype=torch.float64)).float()
        sim.qpos.copy_(qpos)
        site = m.site("panda_grip_site").id
        jacobian, mass = sim.site_jacobian(site), sim.mass_matrix()
        assert jacobian.shape == (n, 6, m.nv) and mass.shape == (n, m.nv, m.nv)
        d = mujoco.MjData(m)
        for world in range(n):
            d.qpos[:] = qpos[world].double().numpy()
            mujoco.mj_forward(m, d)
            jacp, jacr, full = np.zeros((3, m.nv)), np.zeros((3, m.nv)), np.zeros((m.nv, m.nv))
            mujoco.mj_jacSite(m, d, jacp, jacr, site)
            mujoco.mj_fullM(m, d, full)
            assert np.allclose(jacobian[world].numpy(), np.vstack([jacp, jacr]), atol=1e-5)
            assert np.allclose(mass[world].numpy(), full, atol=1e-5)
    finally:
        sim.close()


@pytest.mark.parametrize("engine", ["mujoco", "warp"])
def test_osc_moves_the_hand_to_a_target_pose(engine, torque_model):
    """IsaacGymEnvs FrankaCubeStack's OSC (kp 150, kp_null 10, dpose clipped to 0.1 m / 0.5 rad per step) takes the
    grip site to targets 10-20 cm and 0.3-0.5 rad away within 2 s, on MuJoCo C and on MuJoCo Warp (Warp's CPU)."""
    from isaacgym_envs.tasks.base.osc import OperationalSpaceController, orientation_error
    from isaacgym_envs.utils.rotations import quat_from_angle_axis, quat_mul

    m, n = torque_model, 4
    sim = _sim(engine, m, n)
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        home = torch.tensor(m.key_qpos[0], dtype=torch.float32)
        sim.qpos.copy_(home.expand(n, -1))
        sim.ctrl[:, 7:] = 0.035
        sim.forward()
        pos, quat = sim.sensordata[:, :3], sim.sensordata[:, 3:7]  # the grip site's frame sensors
        target_pos = pos + torch.tensor([[0.1, -0.1, 0.1], [-0.1, 0.15, -0.05], [0.05, 0.05, 0.2], [0.0, 0.0, 0.0]])
        turn = quat_from_angle_axis(torch.tensor([0.5, -0.4, 0.3, 0.0]), torch.tensor([[0.0, 0.0, 1.0]]).expand(n, 3))
        target_quat = quat_mul(turn, quat)
        osc = OperationalSpaceController(sim, m, "panda_grip_site", ARM, kp=150.0, kp_null=10.0, rest_pos=home[:7],
                                         effort_limit=torch.tensor([87.0] * 4 + [12.0] * 3))
        limit = torch.tensor([0.1, 0.1, 0.1, 0.5, 0.5, 0.5])
        for _ in range(120):
            dpose = torch.cat([target_pos - pos, orientation_error(target_quat, quat)], -1)
            sim.ctrl[:, :7] = osc.torques(torch.maximum(torch.minimum(dpose, limit), -limit))
            sim.step()
        assert (target_pos - pos).norm(dim=-1).max() < 2e-3
        assert orientation_error(target_quat, quat).norm(dim=-1).max() < 5e-3
    finally:
        torch.set_num_threads(threads)
        sim.close()


def test_orientation_error_is_the_rotation_vector_between_two_quaternions():
    from isaacgym_envs.tasks.base.osc import orientation_error
    from isaacgym_envs.utils.rotations import quat_from_angle_axis, quat_mul

    g = torch.Generator().manual_seed(2)
    quat = torch.nn.functional.normalize(torch.randn(16, 4, generator=g), dim=-1)
    axis = torch.nn.functional.normalize(torch.randn(16, 3, generator=g), dim=-1)
    angle = torch.rand(16, generator=g) * 3.0
    target = quat_mul(quat_from_angle_axis(angle, axis), quat)
    assert torch.allclose(orientation_error(target, quat), axis * angle.unsqueeze(-1), atol=1e-4)
    assert torch.allclose(orientation_error(quat, quat), torch.zeros(16, 3), atol=1e-6)
    assert torch.allclose(orientation_error(-target, quat), axis * angle.unsqueeze(-1), atol=1e-4)  # q and -q


def test_shipped_policy_opens_the_drawer_in_most_episodes():
    """assets/policies/FrankaCabinet.pth (500 epochs at 1024 envs on MuJoCo C; docs/tasks.md#frankacabinet) over one
    500-step episode at 32 envs: at least 80% of the episodes end with the drawer open >= 0.3 m (measured 0.844, and
    0.875 over 1000 steps at 64 envs). Fails if the model, the observation layout or the action scaling drift away
    from what the policy was trained on."""
    policy = ROOT / "assets" / "policies" / "FrankaCabinet.pth"
    played = run_train("task=FrankaCabinet", "test=True", f"checkpoint={policy}", "num_envs=32", "test_steps=500")
    assert played.returncode == 0, (played.stdout + played.stderr)[-4000:]
    line = next(line for line in played.stdout.splitlines() if line.startswith("playback:"))
    assert float(re.search(r"drawer/success_rate ([\d.]+)", line)[1]) >= 0.8, line
    assert float(re.search(r"drawer/final_opening_m ([\d.]+)", line)[1]) >= 0.3, line


# -- IsaacGymEnvs' files --------------------------------------------------------------------------------------------
def test_isaacgymenvs_franka_cabinet_files_train_unchanged(tmp_path):
    run_dir = tmp_path / "run"
    proc = run_train("task=IgeFrankaCabinet", "train=IgeFrankaCabinetPPO", "num_envs=8", "max_iterations=2",
                     "train.params.config.minibatch_size=64", f"hydra.run.dir={run_dir}", flags=("-cd", str(IGE_CFG)))
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-3000:]
    assert "training finished: 2 epochs" in proc.stdout
    task_file = re.escape("tests/isaacgymenvs_1_5_1/cfg/task/IgeFrankaCabinet.yaml")  # named as in the checkout
    for key in ("env.envSpacing=1.5", "env.aggregateMode=3", "env.asset", "sim.physx"):
        assert re.search(rf"^note: task.{re.escape(key)} \({task_file}\) is ignored here", proc.stdout, re.M), key
    assert next(run_dir.glob("nn/last_FrankaCabinet_ep_2*.pth"))


def test_isaacgymenvs_task_yaml_keys_map_onto_the_schema():
    from isaacgym_envs.api import compose

    task = compose(["task=IgeFrankaCabinet", "num_envs=4"], [IGE_CFG]).task
    env = task.env
    assert (env.numEnvs, env.episodeLength, env.numProps, env.actionScale, env.openRewardScale) == (4, 500, 16, 7.5,
                                                                                                     7.5)
    assert (task.sim.dt, task.sim.substeps, task.randomize) == (0.0166, 1, False)
    ours = compose(["task=FrankaCabinet"]).task
    theirs = compose(["task=IgeFrankaCabinet"], [IGE_CFG]).task.env
    assert ours.env == dataclasses.replace(theirs, numProps=0)  # the same values in our layout, but no props
    assert math.isclose(ours.sim.dt, 0.0166) and ours.sim.substeps == 2  # ours: two substeps (the handle holds)
