"""ShadowHand: reward terms, goal resampling, falls, observation layout against the simulator, buffer sizing."""

from __future__ import annotations

import glob
import math
import os
import subprocess
import sys
from pathlib import Path

import mujoco
import mujoco_warp as mjw
import pytest
import torch
import warp as wp
from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

from isaacgym_envs.config import merge_into_schema
from isaacgym_envs.tasks.shadow_hand import (
    FINGERTIPS,
    OBSERVATION_TYPES,
    ShadowHand,
    ShadowHandEnvConfig,
    ShadowHandTaskConfig,
    observation_layout,
    observation_size,
    rotation_distance,
    shadow_hand_reward,
)
from isaacgym_envs.tasks.shadow_hand_model import shadow_hand_buffer_sizes, shadow_hand_spec
from isaacgym_envs.utils.errors import ConfigError
from isaacgym_envs.utils.rotations import quat_conjugate, quat_from_angle_axis, quat_mul

from conftest import make_task
from test_no_host_sync import host_syncs_forbidden

ROOT = Path(__file__).resolve().parent.parent
NUM_ENVS = 4
STATED_SIZES = {"full_state": 162, "full_no_vel": 77, "openai": 42}


@pytest.fixture(scope="module")
def hand():
    """One task for the module: openai observations for the policy, full_state for an asymmetric critic."""
    # MuJoCo Warp: some tests read its Data (body poses) directly.
    task = make_task("ShadowHand", NUM_ENVS, "physics=warp", observationType="openai", asymmetric_observations=True)
    task.reset()
    yield task
    task.close()


def random_actions(task: ShadowHand, seed: int) -> torch.Tensor:
    return torch.rand(task.num_envs, task.num_actions, generator=torch.Generator().manual_seed(seed)) * 2 - 1


# -- pure functions ----------------------------------------------------------------------------------------------
def test_reward_terms_on_hand_built_tensors():
    cfg = ShadowHandEnvConfig()
    z_axis = torch.tensor([[0.0, 0.0, 1.0]] * 3)
    goal_quat = torch.tensor([[1.0, 0.0, 0.0, 0.0]] * 3)
    object_quat = quat_from_angle_axis(torch.tensor([0.05, 0.5, math.pi]), z_axis)
    goal_pos = torch.zeros(3, 3)
    object_pos = torch.tensor([[0.03, 0.0, 0.0], [0.0, 0.1, 0.0], [0.0, 0.0, -0.3]])
    actions = torch.stack([torch.ones(20), torch.zeros(20), -torch.ones(20)])
    terms, reached, fell = shadow_hand_reward(object_pos, object_quat, goal_pos, goal_quat, actions, cfg)
    expected_rot = torch.tensor([0.05, 0.5, math.pi])
    torch.testing.assert_close(terms["distance"], torch.tensor([-0.3, -1.0, -3.0]))
    torch.testing.assert_close(terms["rotation"], 1.0 / (expected_rot + 0.1))
    torch.testing.assert_close(terms["action_penalty"], torch.tensor([-0.004, 0.0, -0.004]))
    torch.testing.assert_close(terms["goal_bonus"], torch.tensor([250.0, 0.0, 0.0]))
    torch.testing.assert_close(terms["fall_penalty"], torch.zeros(3))
    assert reached.tolist() == [True, False, False]
    assert fell.tolist() == [False, False, True]


def test_rotation_distance_ignores_quaternion_sign():
    q = quat_from_angle_axis(torch.tensor([0.7]), torch.tensor([[0.0, 0.6, 0.8]]))
    torch.testing.assert_close(rotation_distance(q, -q), torch.zeros(1), atol=1e-3, rtol=0)
    torch.testing.assert_close(rotation_distance(q, torch.tensor([[1.0, 0.0, 0.0, 0.0]])), torch.tensor([0.7]))


def test_unknown_observation_type_is_a_one_line_config_error():
    with pytest.raises(ConfigError, match=r"observationType='full'.*full_state, full_no_vel, openai") as error:
        merge_into_schema(ShadowHandTaskConfig, {"env": {"observationType": "full"}}, "task", "test")
    assert "\n" not in str(error.value)


def test_stated_observation_sizes():
    for observation_type, size in STATED_SIZES.items():
        assert observation_size(observation_type) == size
        layout = observation_layout(observation_type)
        assert list(layout) == list(OBSERVATION_TYPES[observation_type])
        assert max(s.stop for s in layout.values()) == size


def test_buffer_sizes_bound_every_filtered_pair():
    """nconmax/njmax are the worst case of the model: every collision pair MuJoCo Warp keeps, all in contact."""
    model = shadow_hand_spec().compile()
    sizes = shadow_hand_buffer_sizes(model)
    with wp.ScopedDevice("cpu"):
        npairs = len(mjw.put_model(model).nxn_geom_pair_filtered)
    assert sizes.nconmax >= npairs  # the broadphase candidate list shares the contact buffer
    limits_and_friction = int(model.jnt_limited.sum() + model.tendon_limited.sum() + (model.dof_frictionloss > 0).sum())
    assert sizes.njmax > limits_and_friction


# -- the simulated task ------------------------------------------------------------------------------------------
def test_each_observation_type_has_its_stated_size(hand):
    assert hand.obs_buf.shape == (NUM_ENVS, STATED_SIZES["openai"])
    assert hand.states_buf.shape == (NUM_ENVS, STATED_SIZES["full_state"])
    assert hand.observation_space.shape == (STATED_SIZES["openai"],)
    assert hand.state_space.shape == (STATED_SIZES["full_state"],)
    for observation_type, size in STATED_SIZES.items():
        assert hand.observations_of(observation_type).shape == (NUM_ENVS, size)
    obs = hand.reset()
    assert set(obs) == {"obs", "states"}


def test_observation_slices_match_the_simulator(hand):
    for step in range(5):
        _, _, dones, _ = hand.step(random_actions(hand, step))
    live = ~dones  # worlds reset this step have stale fingertip sensors (documented)
    assert live.any()
    state = hand.states_buf[live]
    layout = observation_layout("full_state")
    sim = hand.sim
    m = hand.mj_model

    def term(name: str) -> torch.Tensor:
        return state[:, layout[name]]

    joint_ids = [j for j in range(m.njnt) if m.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE]
    lower = torch.tensor(m.jnt_range[joint_ids, 0], dtype=torch.float32)
    upper = torch.tensor(m.jnt_range[joint_ids, 1], dtype=torch.float32)
    hand_qpos = sim.qpos[live][:, [m.jnt_qposadr[j] for j in joint_ids]]
    torch.testing.assert_close(term("dof_pos"), 2 * (hand_qpos - lower) / (upper - lower) - 1)
    obj = m.joint("object:joint")
    torch.testing.assert_close(term("object_pos"), sim.qpos[live][:, obj.qposadr[0]:obj.qposadr[0] + 3])
    torch.testing.assert_close(term("object_quat"), sim.qpos[live][:, obj.qposadr[0] + 3:obj.qposadr[0] + 7])
    torch.testing.assert_close(term("object_lin_vel"), sim.qvel[live][:, obj.dofadr[0]:obj.dofadr[0] + 3])
    torch.testing.assert_close(term("goal_quat"), hand.goal_quat_w[live])
    torch.testing.assert_close(term("object_goal_rot"),
                               quat_mul(term("object_quat"), quat_conjugate(term("goal_quat"))))
    torch.testing.assert_close(term("actions"), hand.actions[live])

    site_xpos = wp.to_torch(sim.data.site_xpos)[live][:, hand.fingertip_site_ids]  # (L, 5, 3)
    torch.testing.assert_close(term("fingertip_pos").reshape(-1, 5, 3), site_xpos)
    distal = [m.body(f"robot0:{f}distal").id for f in FINGERTIPS]
    body_quat = wp.to_torch(sim.data.xquat)[live][:, distal]  # (L, 5, 4)
    dots = (term("fingertip_quat").reshape(-1, 5, 4) * body_quat).sum(-1).abs()
    torch.testing.assert_close(dots, torch.ones_like(dots), atol=1e-5, rtol=0)

    # Velocities against classic MuJoCo (float64) on the same state of the first live world.
    world = int(torch.nonzero(live)[0])
    data = mujoco.MjData(m)
    data.qpos[:] = sim.qpos[world].double().numpy()
    data.qvel[:] = sim.qvel[world].double().numpy()
    mujoco.mj_forward(m, data)
    velocity = torch.zeros(6, dtype=torch.float64)
    lin, ang = [], []
    for site in hand.fingertip_site_ids:
        mujoco.mj_objectVelocity(m, data, mujoco.mjtObj.mjOBJ_SITE, site, velocity.numpy(), 0)
        ang.append(velocity[:3].clone())
        lin.append(velocity[3:].clone())
    first = state[0]
    torch.testing.assert_close(first[layout["fingertip_lin_vel"]].double(), torch.cat(lin), atol=2e-3, rtol=1e-3)
    torch.testing.assert_close(first[layout["fingertip_ang_vel"]].double(), torch.cat(ang), atol=2e-2, rtol=1e-3)

    # The policy's openai vector holds the same named quantities as the critic's full_state.
    for name, columns in observation_layout("openai").items():
        torch.testing.assert_close(hand.obs_buf[live][:, columns], term(name))


def test_actions_map_onto_the_actuator_ranges(hand, monkeypatch):
    low = torch.tensor(hand.mj_model.actuator_ctrlrange[:, 0], dtype=torch.float32)
    high = torch.tensor(hand.mj_model.actuator_ctrlrange[:, 1], dtype=torch.float32)
    actions = torch.stack([-torch.ones(20), torch.zeros(20), torch.ones(20), torch.ones(20)])
    hand.pre_physics_step(actions)
    torch.testing.assert_close(hand.sim.ctrl, torch.stack([low, (low + high) / 2, high, high]))
    monkeypatch.setattr(hand.env_cfg, "actionsMovingAverage", 0.5)
    hand.pre_physics_step(-actions)
    torch.testing.assert_close(hand.sim.ctrl[0], (low + high) / 2)  # half way from low towards high


def test_goal_resampling_on_success_changes_only_that_env(hand):
    hand.step(torch.zeros(NUM_ENVS, 20))
    hand.reset_buf.zero_()
    far = quat_mul(hand.object_quat_w, torch.tensor([[0.0, 1.0, 0.0, 0.0]]).expand(NUM_ENVS, 4))  # pi about x
    hand.goal_quat_w.copy_(far)
    hand.goal_quat_w[1] = hand.object_quat_w[1]
    goals, goal_pos = hand.goal_quat_w.clone(), hand.goal_pos_w.clone()
    successes, progress = hand.successes.clone(), hand.progress_buf.clone()

    hand.compute_reward()

    assert hand.successes[1] == successes[1] + 1
    others = torch.tensor([True, False, True, True])
    torch.testing.assert_close(hand.successes[others], successes[others])
    assert not torch.allclose(hand.goal_quat_w[1], goals[1])
    torch.testing.assert_close(torch.linalg.norm(hand.goal_quat_w[1]), torch.tensor(1.0))
    torch.testing.assert_close(hand.goal_quat_w[others], goals[others])
    torch.testing.assert_close(hand.goal_pos_w, goal_pos)
    assert hand.reward_terms["goal_bonus"].tolist() == [0.0, 250.0, 0.0, 0.0]
    assert not hand.reset_buf[1]  # a success resamples the goal, not the episode
    assert torch.equal(hand.progress_buf, progress)


def test_dropped_cube_resets_its_env_and_counts_its_successes(hand):
    hand.step(torch.zeros(NUM_ENVS, 20))
    hand.successes.copy_(torch.tensor([0.0, 1.0, 3.0, 0.0]))
    before = float(hand.consecutive_successes)
    progress = hand.progress_buf.clone()
    hand.object_pos_w[2, 2] -= 0.5  # drop env 2's cube half a metre below the hand

    _, _, dones, extras = hand.step(torch.zeros(NUM_ENVS, 20))

    assert dones.tolist() == [False, False, True, False]
    assert not extras["time_outs"][2]
    assert hand.progress_buf[2] == 0 and hand.successes[2] == 0
    start = hand.object_start_pos_w
    assert torch.all((hand.object_pos_w[2] - start).abs() <= hand.env_cfg.resetPositionNoise + 1e-6)
    others = torch.tensor([True, True, False, True])
    assert torch.equal(hand.progress_buf[others], progress[others] + 1)
    expected = 0.1 * 3.0 + 0.9 * before  # IsaacGymEnvs' running mean, over the one episode that just ended
    assert float(hand.consecutive_successes) == pytest.approx(expected)
    assert hand.pop_log_scalars()["successes/consecutive_successes"] == pytest.approx(expected)


def test_true_objective_is_the_successes_of_each_worlds_last_finished_episode(hand):
    """extras["true_objective"] (PBT's objective, docs/pbt.md): at a done world, the goals its episode reached."""
    hand.step(torch.zeros(NUM_ENVS, 20))
    before = hand.extras["true_objective"].clone()
    hand.successes.copy_(torch.tensor([2.0, 1.0, 4.0, 0.0]))
    hand.object_pos_w[2, 2] -= 0.5  # env 2's episode ends (its cube falls) with 4 goals reached

    _, _, dones, extras = hand.step(torch.zeros(NUM_ENVS, 20))

    assert dones.tolist() == [False, False, True, False]
    assert extras["true_objective"][2] == 4.0 and hand.successes[2] == 0.0
    others = torch.tensor([True, True, False, True])
    assert torch.equal(extras["true_objective"][others], before[others])  # running episodes: their last episode's


def test_random_rollout_stays_within_the_contact_and_constraint_buffers(hand, capsys):
    nefc = wp.to_torch(hand.sim.data.nefc)
    nacon = wp.to_torch(hand.sim.data.nacon)
    most_rows, most_contacts = 0, 0
    for step in range(120):
        hand.step(random_actions(hand, 100 + step))
        assert torch.isfinite(hand.sim.qpos).all() and torch.isfinite(hand.sim.qvel).all()
        most_rows, most_contacts = max(most_rows, int(nefc.max())), max(most_contacts, int(nacon[0]))
    sizes = hand.sim.buffer_sizes
    assert most_rows <= sizes.njmax and most_contacts <= sizes.nconmax * NUM_ENVS
    assert hand.pop_log_scalars()["health/overflow_worlds"] == 0

    hand.health.max_unstable_fraction = 1.0  # one overflowed world in 4 must be reported, not stop the run
    try:
        hand.sim.overflow[3] |= int(mjw.OverflowType.NEFC)  # as MuJoCo Warp marks a world whose rows were dropped
        hand.step(torch.zeros(NUM_ENVS, 20))
        assert hand.progress_buf[3] == 0  # the overflowed world was reset, which clears its sticky bits
        assert hand.pop_log_scalars()["health/overflow_worlds"] == 1
        assert "buffer overflow" in capsys.readouterr().out
        hand.step(torch.zeros(NUM_ENVS, 20))
        assert hand.pop_log_scalars()["health/overflow_worlds"] == 0
    finally:
        hand.health.max_unstable_fraction = hand.cfg.sim.max_unstable_fraction


def test_step_makes_no_host_sync(hand):
    hand.progress_buf[0] = hand.max_episode_length - 1  # a time-out, so a masked reset runs in the guarded steps
    hand.goal_quat_w[1] = hand.object_quat_w[1]  # and (very likely) a goal reached
    actions = random_actions(hand, 7)
    with host_syncs_forbidden():
        for _ in range(3):
            hand.step(actions)
    assert hand.progress_buf[0] == 2


# -- end to end --------------------------------------------------------------------------------------------------
def test_short_training_run_writes_a_checkpoint_and_logs_consecutive_successes(tmp_path):
    run_dir = tmp_path / "run"
    proc = subprocess.run(
        [sys.executable, "train.py", "task=ShadowHand", "num_envs=16", "headless=True", "max_iterations=2",
         "train.params.config.save_best_after=1", "sim_device=cpu", "rl_device=cpu", f"hydra.run.dir={run_dir}"],
        cwd=ROOT, env=dict(os.environ, PYTHONUNBUFFERED="1"), capture_output=True, text=True, timeout=600,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert glob.glob(str(run_dir / "nn" / "*.pth"))
    events = EventAccumulator(str(run_dir / "summaries"))
    events.Reload()
    tags = events.Tags()["scalars"]
    assert "successes/consecutive_successes" in tags
    for term in ("distance", "rotation", "action_penalty", "goal_bonus", "fall_penalty"):
        assert all(math.isfinite(e.value) for e in events.Scalars(f"reward_terms/{term}"))
