"""Go1 and G1 (tasks/go1.py, tasks/g1.py): the models carry mjlab's constants, the humanoid's terms against
hand-computed values, both engines, randomization, and train -> playback -> export -> sim2sim for each task."""

from __future__ import annotations

import math
import re
import subprocess
import sys

import mujoco
import numpy as np
import pytest
import torch

from conftest import ROOT, make_task, play_shipped_policy, run_train


@pytest.fixture(scope="module")
def go1():
    task = make_task("Go1", 4, "physics=mujoco")
    yield task
    task.close()


@pytest.fixture(scope="module")
def g1():
    task = make_task("G1", 4, "physics=mujoco")
    yield task
    task.close()


def _actuator(task, joint: str) -> int:
    return [mujoco.mj_id2name(task.mj_model, mujoco.mjtObj.mjOBJ_JOINT, task.mj_model.actuator_trnid[i, 0])
            for i in range(task.mj_model.nu)].index(joint)


@pytest.mark.parametrize("name, joint, kp, kd, effort, armature, scale", [
    ("go1", "FR_thigh_joint", 15.8952, 1.01192, 23.7, 0.00402631, 0.372753),
    ("go1", "RL_calf_joint", 35.7643, 2.27683, 35.55, 0.0090592, 0.248502),
    ("g1", "left_knee_joint", 99.0984, 6.3088, 139.0, 0.0251019, 0.350661),
    ("g1", "right_wrist_yaw_joint", 16.7783, 1.06814, 5.0, 0.00425, 0.0745009),
    ("g1", "waist_pitch_joint", 28.5012, 1.81445, 50.0, 0.00721945, 0.438577),
])
def test_models_carry_mjlab_constants(name, joint, kp, kd, effort, armature, scale, request):
    """go1/g1_constants.py: kp = armature x (2 pi 10 Hz)^2, kv = 2 x 2 x armature x 2 pi 10 Hz, effort limits, the
    action scale 0.25 x effort / kp; the control range is what the clipped actions reach (Go1's clip, 100, never
    binds: the range then spans the joint's whole travel)."""
    task = request.getfixturevalue(name)
    m, i = task.mj_model, _actuator(task, joint)
    w = 2 * math.pi * 10
    assert kp == pytest.approx(armature * w * w, rel=1e-4) and kd == pytest.approx(4 * armature * w, rel=1e-4)
    assert scale == pytest.approx(0.25 * effort / kp, rel=1e-4)
    assert m.actuator_gainprm[i, 0] == pytest.approx(kp) and m.actuator_biasprm[i, 2] == pytest.approx(-kd)
    assert m.actuator_forcerange[i, 1] == pytest.approx(effort)
    assert m.dof_armature[m.jnt_dofadr[m.actuator_trnid[i, 0]]] == pytest.approx(armature)
    j = task.joint_names.index(joint)
    assert task.action_scale[j].item() == pytest.approx(scale)
    default = task.cfg.env.defaultJointAngles[joint]
    reach = scale * task.cfg.env.clipActions
    assert task.cfg.env.clipActions == {"go1": 100.0, "g1": 1.0}[name]
    np.testing.assert_allclose(m.actuator_ctrlrange[i], [default - reach, default + reach], rtol=1e-5)


def test_humanoid_terms_against_hand_computed_values():
    from isaacgym_envs.tasks import g1

    vel = torch.tensor([[[3.0, 4.0, 9.0], [1.0, 0.0, 0.0]], [[0.0, 0.0, 1.0], [0.6, 0.8, 0.0]]])  # (2 worlds, 2 feet)
    contact = torch.tensor([[True, False], [True, True]])
    torch.testing.assert_close(g1.feet_slide(vel, contact), torch.tensor([5.0, 1.0]))
    height = torch.tensor([[0.3, 0.1], [0.0, 0.2]])
    commands = torch.tensor([[1.0, 0.0, 0.0], [0.03, 0.0, 1.0]])  # the second below 0.05 m/s: no cost
    torch.testing.assert_close(g1.feet_clearance(height, vel, commands, 0.1),
                               torch.tensor([0.2 ** 2 * 5.0 + 0.0, 0.0]))
    up = torch.tensor([[0.0, 0.0, 1.0], [0.6, 0.0, 0.8]])
    torch.testing.assert_close(g1.upright(up), torch.tensor([1.0, math.exp(-0.36 / 0.2)]))
    q = torch.tensor([[0.0, 1.0], [-1.2, 0.5]])
    torch.testing.assert_close(g1.joint_limits(q, torch.tensor([-0.9, -0.9]), torch.tensor([0.9, 0.9])),
                               torch.tensor([0.1, 0.3]))
    torch.testing.assert_close(g1.arm_pose(q, torch.tensor([0.0, 0.5])), torch.tensor([0.25, 1.44]))
    torch.testing.assert_close(g1.self_collision(torch.tensor([[2.0], [0.0]])), torch.tensor([2.0, 0.0]))
    # the pose std by command speed |v_xy| + |yaw rate|: 0.0 standing, 1.03 walking, 2.0 running (thresholds 0.05, 1.5)
    stds = torch.tensor([[0.05, 0.05], [0.3, 0.1], [0.5, 0.2]])
    speeds = torch.tensor([[0.0, 0.0, 0.0], [0.03, 0.0, 1.0], [1.2, 1.6, 0.0]])
    torch.testing.assert_close(g1.pose_std(speeds, stds, 0.05, 1.5), stds)
    default = torch.tensor([0.0, 0.5])
    torch.testing.assert_close(g1.pose(q, default, stds[1:]),
                               torch.tensor([math.exp(-(0 + 0.25 / 0.01) / 2), math.exp(-(1.44 / 0.25 + 0) / 2)]))
    torch.testing.assert_close(g1.angular_momentum(torch.tensor([[1.0, 2.0, 2.0], [0.0, 0.0, 0.0]])),
                               torch.tensor([9.0, 0.0]))
    scales = {name: 1.0 for name in g1.HUMANOID_TERMS} | {"upright": 0.5}
    quantities = {"foot_vel_w": vel, "foot_contact": contact, "foot_height": height, "commands": commands,
                  "torso_up_w": up, "dof_pos": q, "soft_lower": torch.tensor([-0.9, -0.9]),
                  "soft_upper": torch.tensor([0.9, 0.9]), "arm_pos": q, "default_arm_pos": default,
                  "self_contacts": torch.tensor([[2.0], [0.0]]), "default_dof_pos": default,
                  "pose_std": stds[1:], "angmom": torch.ones(2, 3)}
    terms = g1.humanoid_terms(quantities, scales, 0.1)
    assert list(terms) == list(g1.HUMANOID_TERMS)
    torch.testing.assert_close(terms["upright"], 0.5 * g1.upright(up))
    torch.testing.assert_close(terms["angular_momentum"], torch.tensor([3.0, 3.0]))


def test_g1_step_logs_its_terms_and_reads_its_sensors(g1):
    """A step's reward has AnymalTerrain's terms, the humanoid's, clip and termination, logged by name; the foot
    sensors read the foot sites, the torso's up axis reads upright at the start."""
    task = g1
    task.reset()
    task.step(torch.zeros(task.num_envs, task.num_actions))
    from isaacgym_envs.tasks.g1 import HUMANOID_TERMS

    assert set(HUMANOID_TERMS) <= set(task.reward_terms)
    total = torch.stack(list(task.reward_terms.values())).sum(0)
    torch.testing.assert_close(total, task.rew_buf)
    scalars = task.pop_log_scalars()
    assert {f"reward_terms/{name}" for name in HUMANOID_TERMS} <= set(scalars)
    assert "tracking/lin_vel_error" in scalars and "tracking/yaw_rate_error" in scalars
    assert (task.torso_up_w[:, 2] > 0.9).all()  # one control step after an upright start
    foot = torch.stack(task.foot_pos_w, 1)
    assert (foot[..., 2].abs() < 0.1).all() and (foot[:, 0, 1] > foot[:, 1, 1]).all()  # on the ground, left at +y


def test_a_tilted_torso_ends_a_g1_episode(g1):
    """mjlab's fell_over: the torso's up axis more than 70 degrees from vertical ends the episode."""
    q = g1.reward_quantities()
    q["torso_up_w"] = torch.tensor([[0.0, 0.0, 1.0], [math.sin(1.3), 0.0, math.cos(1.3)],
                                    [math.sin(1.1), 0.0, math.cos(1.1)], [0.0, 1.0, 0.0]])
    g1.sim.sensordata.zero_()  # no contacts
    assert g1.terminations(q).tolist() == [False, True, False, True]


def test_unmatched_joint_pattern_is_one_line():
    from isaacgym_envs.tasks.go1 import match_joints
    from isaacgym_envs.utils.errors import ConfigError

    assert match_joints({".*_calf_joint": 2.0, ".*": 1.0}, ["FR_calf_joint", "FR_hip_joint"], "k") == [2.0, 1.0]
    with pytest.raises(ConfigError, match=r"k: no pattern of \['.\*_calf_joint'\] matches joints \['FR_hip_joint'\]"):
        match_joints({".*_calf_joint": 2.0}, ["FR_calf_joint", "FR_hip_joint"], "k")


@pytest.mark.parametrize("name", ["Go1", "G1"])
def test_warp_engine_and_randomization_step(name):
    """MuJoCo Warp (CPU device) with randomize on: finite states and rewards over a few steps."""
    task = make_task(name, 2, "physics=warp", "randomize=True")
    try:
        task.reset()
        for _ in range(5):
            _, reward, _, _ = task.step(torch.zeros(task.num_envs, task.num_actions))
        assert torch.isfinite(reward).all() and torch.isfinite(task.robot.root_pos_w).all()
        assert task.robot.root_pos_w[:, 2].min() > 0.1
    finally:
        task.close()


# G1's run is slow (-m slow), so that CI stays under 30 minutes: Go1's covers the same train, playback, export and
# sim2sim path, and G1's per-joint gains and sensors have their own tests above.
@pytest.mark.parametrize("name", ["Go1", pytest.param("G1", marks=pytest.mark.slow)])
def test_train_playback_export_and_sim2sim(name, tmp_path):
    """2 epochs of PPO at 8 worlds; playback prints the tracking errors; the export's JSON has per-joint gains and
    sim2sim plays its ONNX actor on MuJoCo C."""
    proc = run_train(f"task={name}", "num_envs=8", "max_iterations=2", f"hydra.run.dir={tmp_path / 'run'}")
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-3000:]
    checkpoint = next((tmp_path / "run" / "nn").glob("last_*.pth"))
    play = run_train(f"task={name}", "num_envs=4", "test=True", f"checkpoint={checkpoint}", "test_steps=10",
                     f"hydra.run.dir={tmp_path / 'play'}")
    assert play.returncode == 0, play.stdout[-2000:] + play.stderr[-3000:]
    line = next(line for line in play.stdout.splitlines() if line.startswith("playback:"))
    assert re.search(r"; tracking/lin_vel_error [\d.]+", line) and "; tracking/yaw_rate_error " in line, line
    proc = subprocess.run([sys.executable, "-m", "isaacgym_envs.export", f"checkpoint={checkpoint}",
                           f"export_dir={tmp_path / 'exported'}"], cwd=ROOT, capture_output=True, text=True,
                          timeout=600)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-3000:]
    onnx = tmp_path / "exported" / f"{checkpoint.stem}.onnx"
    import json

    deployment = json.loads(onnx.with_suffix(".json").read_text())["deployment"]
    assert len(deployment["pd"]["kp"]) == len(deployment["joint_names"]) == len(deployment["action_scale"])
    assert deployment["decimation"] == 4 and deployment["physics_dt_s"] == pytest.approx(0.005)
    proc = subprocess.run([sys.executable, "-m", "isaacgym_envs.sim2sim", str(onnx), "steps=20", "worlds=1",
                           "warmup_s=0.1", "commands=[[0.5,0.0,0.0]]", "max_ratio=1000"],
                          cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-3000:]
    assert f"sim2sim {name}: 1 commands x 1 worlds, 20 control steps" in proc.stdout


def test_g1_video_frame_through_its_camera(g1):
    from isaacgym_envs.render import FrameRenderer, available_gl_backend

    if available_gl_backend()[0] is None:
        pytest.skip("no offscreen OpenGL here")
    g1.reset()
    renderer = FrameRenderer(g1, camera="track")
    try:
        frame = renderer.render()
    finally:
        renderer.close()
    assert frame.ndim == 3 and frame.std() > 5  # the robot and the floor, not a blank image


def test_shipped_go1_policy_follows_resampled_commands():
    """assets/policies/Go1.pth (docs/tasks.md#go1: trained on MuJoCo Warp, 4096 envs on an H200, actions unclipped)
    over a 1000-step playback at 64 envs, each world's command drawn on its reset, on MuJoCo C: mean |v_xy -
    command_xy| < 0.2 m/s and |yaw rate - command| < 0.3 rad/s (measured 0.093 / 0.082, 3 falls). Fails if the model,
    the observation layout, the gains or the action clip drift from what it was trained on, or if the engines part."""
    figures, _ = play_shipped_policy("Go1", "num_envs=64", "test_steps=1000", "physics=mujoco")
    assert figures["tracking/lin_vel_error"] < 0.2 and figures["tracking/yaw_rate_error"] < 0.3, figures
